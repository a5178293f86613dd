#pragma once
// Runs the rpk CLI binary as a user would and captures exit code, stdout and stderr.
#include <string>
#include <vector>

namespace rpk::test {

struct CliRun {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Runs `rpk args...` (args are shell-quoted here) and waits for it.
CliRun run_rpk(const std::vector<std::string>& args);

}  // namespace rpk::test
