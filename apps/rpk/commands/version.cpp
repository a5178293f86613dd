// rpk version: the version and the modules this build carries.
#include <cstdio>

#include "command.hpp"
#include "json_output.hpp"

namespace rpk::cli {
namespace {
const RegisterCommand reg("version", [](CLI::App& app, CommonOptions& common) {
  auto* sub = app.add_subcommand("version", "Print the rpk version and build facts");
  add_common_flags(*sub, common);
  sub->callback([&common] {
    if (common.json) print_json({{"version", "0.1.0"}, {"cxx_standard", 20}});
    else std::printf("rpk 0.1.0\n");
  });
});
}  // namespace
}  // namespace rpk::cli
