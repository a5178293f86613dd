#include "testing/shared_data.hpp"

#include <unistd.h>

#include <cstdlib>
#include <string>

namespace rpk::test {

std::filesystem::path shared_data_dir() {
  if (const char* env = std::getenv("RPK_SHARED_DATA")) {
    std::filesystem::path p(env);
    if (std::filesystem::is_directory(p)) return p;
  }
  std::filesystem::path fallback = RPK_DEFAULT_SHARED_DATA;
  if (std::filesystem::is_directory(fallback)) return fallback;
  return {};
}

std::filesystem::path shared_data(const std::string& relative) {
  const auto dir = shared_data_dir();
  if (dir.empty()) return {};
  auto p = dir / relative;
  return std::filesystem::exists(p) ? p : std::filesystem::path{};
}

std::filesystem::path scratch_dir(const std::string& name) {
  std::filesystem::path base;
  if (const char* env = std::getenv("RPK_BINARY_DIR")) base = std::filesystem::path(env) / "test-scratch";
  else base = std::filesystem::path(RPK_DEFAULT_BINARY_DIR) / "test-scratch";
  // The pid keeps folders apart when ctest runs the tests of one suite in parallel processes.
  auto dir = base / (name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path rpk_binary() {
  if (const char* env = std::getenv("RPK_BINARY_DIR")) return std::filesystem::path(env) / "apps" / "rpk" / "rpk";
  return std::filesystem::path(RPK_DEFAULT_BINARY_DIR) / "apps" / "rpk" / "rpk";
}

}  // namespace rpk::test
