#pragma once
// The CLI's command registry: each apps/rpk/commands/<verb>.cpp registers one subcommand at static
// initialization, so adding a verb touches only its own file and apps/rpk/CMakeLists.txt.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace rpk::cli {

/// Flags every command shares.
struct CommonOptions {
  bool json = false;    ///< machine-readable summary on stdout
  bool quiet = false;   ///< no progress or summary on stderr/stdout except errors
  int threads = 0;      ///< 0 = all hardware threads
};

/// Adds a subcommand to `app`; its callback does the work and throws rpk::Error on failure.
using CommandSetup = std::function<void(CLI::App& app, CommonOptions& common)>;

struct CommandEntry {
  std::string name;
  CommandSetup setup;
};

std::vector<CommandEntry>& command_registry();

struct RegisterCommand {
  RegisterCommand(std::string name, CommandSetup setup) { command_registry().push_back({std::move(name), std::move(setup)}); }
};

/// Adds --json, --quiet, --threads to a subcommand.
void add_common_flags(CLI::App& sub, CommonOptions& common);

}  // namespace rpk::cli
