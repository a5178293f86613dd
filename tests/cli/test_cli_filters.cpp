// End-to-end tests of `rpk downsample` and `rpk normals`: outputs checked against ground truth
// (voxel counts, analytic plane normals), exit codes for usage errors (2) and failures (1).
#include <gtest/gtest.h>

#include <filesystem>

#include "cli_runner.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "testing/scenes.hpp"
#include "testing/shared_data.hpp"

namespace rpk {
namespace {

using test::run_rpk;

/// A 10 x 10 grid of points at z = 0.5 with spacing 0.1 (cell centres of 0.1 voxels), written as PLY.
std::filesystem::path grid_file(const std::filesystem::path& dir) {
  PointCloud c;
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x)
      for (int dup = 0; dup < 3; ++dup) c.positions.emplace_back(0.05f + 0.1f * float(x) + 0.01f * float(dup), 0.05f + 0.1f * float(y), 0.5f);
  const auto path = dir / "grid.ply";
  io::write_point_cloud(path, c);
  return path;
}

TEST(CliFilters, DownsampleVoxelRandomEvery) {
  const auto dir = test::scratch_dir("cli_filters_downsample");
  const auto in = grid_file(dir);
  const auto out = dir / "voxel.ply";
  auto r = run_rpk({"downsample", in.string(), "-o", out.string(), "--voxel", "0.1", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"output_points\": 100"), std::string::npos) << r.out;
  const PointCloud voxel = io::read_point_cloud(out);
  ASSERT_EQ(voxel.size(), 100u);  // one point per grid cell: the three duplicates merge
  EXPECT_NEAR(voxel.positions[0].x(), 0.06f, 1e-5f);  // centroid of 0.05, 0.06, 0.07

  r = run_rpk({"downsample", in.string(), "-o", (dir / "near.ply").string(), "--voxel", "0.1", "--mode", "nearest", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_NEAR(io::read_point_cloud(dir / "near.ply").positions[0].x(), 0.06f, 1e-6f);  // the middle duplicate is a real point

  r = run_rpk({"downsample", in.string(), "-o", (dir / "rand.ply").string(), "--random", "42"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(io::read_point_cloud(dir / "rand.ply").size(), 42u);
  r = run_rpk({"downsample", in.string(), "-o", (dir / "frac.ply").string(), "--fraction", "0.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(io::read_point_cloud(dir / "frac.ply").size(), 150u);
  r = run_rpk({"downsample", in.string(), "-o", (dir / "every.xyz").string(), "--every", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(io::read_point_cloud(dir / "every.xyz").size(), 100u);
}

TEST(CliFilters, DownsampleErrors) {
  const auto dir = test::scratch_dir("cli_filters_downsample_errors");
  const auto in = grid_file(dir);
  EXPECT_EQ(run_rpk({"downsample", in.string(), "-o", (dir / "x.ply").string()}).exit_code, 2);  // no method
  EXPECT_EQ(run_rpk({"downsample", in.string(), "-o", (dir / "x.ply").string(), "--voxel", "0.1", "--every", "2"}).exit_code, 2);
  EXPECT_EQ(run_rpk({"downsample", in.string(), "-o", (dir / "x.ply").string(), "--voxel", "-1"}).exit_code, 2);
  EXPECT_EQ(run_rpk({"downsample", in.string(), "--voxel", "0.1"}).exit_code, 2);  // no -o
  const auto missing = run_rpk({"downsample", (dir / "missing.ply").string(), "-o", (dir / "x.ply").string(), "--voxel", "0.1"});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("missing.ply"), std::string::npos) << missing.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.ply"));
  EXPECT_EQ(run_rpk({"downsample", in.string(), "-o", in.string(), "--voxel", "0.1"}).exit_code, 1);  // never overwrites the input
}

TEST(CliFilters, NormalsOnPlaneFaceTheViewpoint) {
  const auto dir = test::scratch_dir("cli_filters_normals");
  io::write_point_cloud(dir / "plane.ply", test::plane_cloud(2000, 1.0f));
  const auto out = dir / "plane_n.ply";
  auto r = run_rpk({"normals", (dir / "plane.ply").string(), "-o", out.string(), "--k", "15", "--viewpoint", "0,0,-2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"degenerate\": 0"), std::string::npos) << r.out;
  PointCloud c = io::read_point_cloud(out);
  ASSERT_TRUE(c.has_normals());
  ASSERT_TRUE(c.has_curvatures());
  for (const auto& n : c.normals) ASSERT_LT(n.z(), -0.9999f);  // toward the viewpoint below the plane

  r = run_rpk({"normals", (dir / "plane.ply").string(), "-o", out.string(), "--radius", "0.15", "--orient", "consistent"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  c = io::read_point_cloud(out);
  for (const auto& n : c.normals) ASSERT_GT(n.z(), 0.9999f);  // consistent: the top point is made +z
}

TEST(CliFilters, NormalsErrors) {
  const auto dir = test::scratch_dir("cli_filters_normals_errors");
  io::write_point_cloud(dir / "plane.ply", test::plane_cloud(100, 1.0f));
  const auto in = (dir / "plane.ply").string();
  const auto out = (dir / "o.ply").string();
  EXPECT_EQ(run_rpk({"normals", in, "-o", out, "--viewpoint", "1,2"}).exit_code, 2);
  EXPECT_EQ(run_rpk({"normals", in, "-o", out, "--k", "30", "--radius", "0.1"}).exit_code, 2);
  EXPECT_EQ(run_rpk({"normals", in, "-o", out, "--orient", "sideways"}).exit_code, 2);
  EXPECT_EQ(run_rpk({"normals", in, "-o", out, "--k", "2"}).exit_code, 2);
  const auto missing = run_rpk({"normals", (dir / "nope.ply").string(), "-o", out});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope.ply"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_EQ(run_rpk({"normals", "--help"}).exit_code, 0);
}

}  // namespace
}  // namespace rpk
