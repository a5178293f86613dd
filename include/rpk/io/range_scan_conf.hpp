#pragma once
// Stanford 3D scanning repository alignment files (.conf, e.g. bunny/data/bun.conf): one line per scan,
// `bmesh FILE tx ty tz qx qy qz qw`, placing the scan in the model frame as p_model = R(q)^T p_scan + t
// (the repository's convention: the quaternion is the inverse rotation). `camera ...` lines are skipped.
#include <filesystem>
#include <map>
#include <string>

#include "rpk/core/transforms.hpp"

namespace rpk::io {

/// T_model_scan of every `bmesh` line, keyed by the scan's file name. Throws IoError for a missing file,
/// ParseError (file + line) for a `bmesh` line without eight numbers or with a zero quaternion.
std::map<std::string, Isometry3d> read_range_scan_conf(const std::filesystem::path& path);

/// T_model_scan of one scan; ParseError naming the file when the scan has no `bmesh` line.
Isometry3d range_scan_pose(const std::filesystem::path& conf, const std::string& scan_file);

}  // namespace rpk::io
