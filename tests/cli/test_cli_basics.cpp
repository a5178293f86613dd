#include <gtest/gtest.h>

#include "cli_runner.hpp"

using rpk::test::run_rpk;

TEST(Cli, VersionAndUsageExitCodes) {
  auto r = run_rpk({"version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("rpk 0.1.0"), std::string::npos);
  EXPECT_EQ(run_rpk({}).exit_code, 2);
  EXPECT_EQ(run_rpk({"no-such-command"}).exit_code, 2);
  EXPECT_EQ(run_rpk({"--help"}).exit_code, 0);
  auto j = run_rpk({"version", "--json"});
  EXPECT_NE(j.out.find("\"version\""), std::string::npos);
}
