// Shared argument checks of the rpk verbs (see cli_arguments.hpp).
#include "cli_arguments.hpp"

#include <filesystem>
#include <sstream>

#include "rpk/core/error.hpp"

namespace rpk::cli {

Eigen::Vector3f parse_xyz(const std::string& text, const std::string& flag) {
  std::stringstream ss(text);
  Eigen::Vector3f v;
  char c1 = 0, c2 = 0;
  ss >> v.x() >> c1 >> v.y() >> c2 >> v.z();
  if (!ss || c1 != ',' || c2 != ',' || !(ss >> std::ws).eof() || !v.allFinite())
    throw CLI::ValidationError(flag, "expected three numbers x,y,z, got '" + text + "'");
  return v;
}

void refuse_to_overwrite_input(const std::string& input, const std::string& output, const std::string& verb) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool same = (fs::exists(output, ec) && fs::equivalent(input, output, ec)) ||
                    fs::weakly_canonical(input, ec) == fs::weakly_canonical(output, ec);
  if (same) throw InvalidArgument("output '" + output + "' is the input file; rpk " + verb + " never overwrites its input");
}

}  // namespace rpk::cli
