#pragma once
// Access to ../shared/data (public datasets) and a scratch folder for test outputs.
// Tests that need shared data call RPK_REQUIRE_SHARED_DATA, which skips with a clear message when absent.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace rpk::test {

/// The shared data folder (env RPK_SHARED_DATA, else <source>/../shared/data); empty path if absent.
std::filesystem::path shared_data_dir();
/// shared_data_dir() / relative, or an empty path if that file or folder does not exist.
std::filesystem::path shared_data(const std::string& relative);
/// A fresh, empty scratch folder for this test (under the build tree or /tmp), never inside ../shared.
std::filesystem::path scratch_dir(const std::string& name);
/// The rpk CLI binary in the build tree.
std::filesystem::path rpk_binary();

}  // namespace rpk::test

#define RPK_REQUIRE_SHARED_DATA(var, relative)                                                          \
  const std::filesystem::path var = ::rpk::test::shared_data(relative);                                \
  if (var.empty()) GTEST_SKIP() << "shared dataset '" << (relative) << "' not found under ../shared/data " \
                                << "(set RPK_SHARED_DATA); skipping"
