#pragma once
// Helpers shared by commands: JSON on stdout, human summaries, and common conversions.
#include <string>

#include <nlohmann/json.hpp>

#include "rpk/core/point_cloud.hpp"

namespace rpk::cli {

/// Print a JSON document on stdout (pretty, one trailing newline).
void print_json(const nlohmann::json& j);
/// JSON summary of a cloud: count, attributes, bounds.
nlohmann::json cloud_summary_json(const PointCloud& cloud);
/// Isometry as a 4x4 row-major nested array.
nlohmann::json matrix_json(const Eigen::Matrix4d& M);

}  // namespace rpk::cli
