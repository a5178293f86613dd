// rpk: the robot perception kit command-line tool. Exit codes: 0 ok, 1 failure (one-line error on
// stderr), 2 usage error.
#include <cstdio>
#include <exception>

#include "command.hpp"
#include "rpk/core/error.hpp"

namespace rpk::cli {

std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> entries;
  return entries;
}

void add_common_flags(CLI::App& sub, CommonOptions& common) {
  sub.add_flag("--json", common.json, "Print a machine-readable JSON summary on stdout");
  sub.add_flag("-q,--quiet", common.quiet, "No progress bar and no human-readable summary");
  sub.add_option("--threads", common.threads, "Worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
}

}  // namespace rpk::cli

int main(int argc, char** argv) {
  using namespace rpk::cli;
  CLI::App app{"rpk: the robot perception kit.\n"
               "Point clouds, registration, 2D scan matching, recognition, simulation and evaluation.\n"
               "Run 'rpk <command> --help' for the flags of one command."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "rpk 0.1.0");
  CommonOptions common;
  auto& registry = command_registry();
  std::sort(registry.begin(), registry.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (auto& entry : registry) entry.setup(app, common);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const rpk::Error& e) {
    std::fprintf(stderr, "rpk: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rpk: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
