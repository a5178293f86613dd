#pragma once
// Argument checks several verbs share: "x,y,z" vectors and the rule that no verb overwrites its input.
#include <string>

#include <CLI/CLI.hpp>
#include <Eigen/Core>

namespace rpk::cli {

/// Parses "x,y,z" (three finite numbers); a CLI::ValidationError naming `flag` otherwise.
Eigen::Vector3f parse_xyz(const std::string& text, const std::string& flag);

/// Throws InvalidArgument when `output` names the same file as `input` (also before it exists, by path).
void refuse_to_overwrite_input(const std::string& input, const std::string& output, const std::string& verb);

}  // namespace rpk::cli
