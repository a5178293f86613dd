// Stanford range-scan alignment files: the R(q)^T convention on a hand-made file, errors with line
// numbers, and the public bun.conf (bun000 is the model frame).
#include <gtest/gtest.h>

#include <fstream>

#include "rpk/core/error.hpp"
#include "rpk/io/range_scan_conf.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;

TEST(RangeScanConf, ParsesPosesWithTheTransposedQuaternion) {
  const auto dir = test::scratch_dir("range_scan_conf");
  // qz = sin(45 deg), qw = cos(45 deg): a 90 deg turn about z, applied inverted.
  std::ofstream(dir / "a.conf") << "camera 0 0 0 0 0 0 1\nbmesh a.ply 1 2 3 0 0 0 1\nbmesh b.ply 0 0 0.5 0 0 0.7071067811865476 0.7071067811865476\n";
  const auto poses = io::read_range_scan_conf(dir / "a.conf");
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_TRUE(poses.at("a.ply").isApprox(Isometry3d(Eigen::Translation3d(1, 2, 3)), 1e-12));
  const Eigen::Vector3d p = io::range_scan_pose(dir / "a.conf", "b.ply") * Eigen::Vector3d(1, 0, 0);
  EXPECT_NEAR(p.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.y(), -1.0, 1e-12);  // R^T of +90 deg about z maps x to -y
  EXPECT_NEAR(p.z(), 0.5, 1e-12);
}

TEST(RangeScanConf, BadLinesAndMissingScansNameTheFile) {
  const auto dir = test::scratch_dir("range_scan_conf_bad");
  std::ofstream(dir / "bad.conf") << "bmesh a.ply 0 0 0 0 0 0 1\nbmesh b.ply 1 2 three 0 0 0 1\n";
  try {
    io::read_range_scan_conf(dir / "bad.conf");
    FAIL() << "expected a ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_NE(std::string(e.what()).find("bad.conf"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "zero.conf") << "bmesh a.ply 0 0 0 0 0 0 0\n";
  EXPECT_THROW(io::read_range_scan_conf(dir / "zero.conf"), ParseError);
  std::ofstream(dir / "ok.conf") << "bmesh a.ply 0 0 0 0 0 0 1\n";
  EXPECT_THROW(io::range_scan_pose(dir / "ok.conf", "c.ply"), ParseError);
  EXPECT_THROW(io::read_range_scan_conf(dir / "missing.conf"), IoError);
}

TEST(RangeScanConf, ReadsThePublicBunConf) {
  RPK_REQUIRE_SHARED_DATA(dir, "stanford_bunny_scans/data");
  const auto poses = io::read_range_scan_conf(dir / "bun.conf");
  EXPECT_EQ(poses.size(), 10u);
  ASSERT_TRUE(poses.count("bun000.ply"));
  EXPECT_TRUE(poses.at("bun000.ply").isApprox(Isometry3d::Identity(), 1e-9));
}
