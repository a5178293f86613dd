// rpk register end to end: known transforms on synthetic partial views, the written matrix and moved
// cloud, --json, --init, global methods from a large rotation, and bad input with exit code 1.
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "registration/registration_scenes.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "testing/scenes.hpp"
#include "testing/shared_data.hpp"

using rpk::test::run_rpk;

namespace {

Eigen::Matrix4d read_matrix(const std::filesystem::path& p) {
  std::ifstream in(p);
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) in >> M(i / 4, i % 4);
  EXPECT_TRUE(bool(in)) << p;
  return M;
}

rpk::Isometry3d to_iso(const Eigen::Matrix4d& M) {
  rpk::Isometry3d T = rpk::Isometry3d::Identity();
  T.matrix() = M;
  return T;
}

struct Files {
  std::filesystem::path dir, source, target;
  rpk::Isometry3d T_gt;
};

Files make_files(const std::string& name, const rpk::Isometry3d& T_gt, bool keep_normals = true) {
  Files f;
  f.dir = rpk::test::scratch_dir(name);
  auto pair = rpk::test::blob_pair(3000, 8000, 30.0, 0.002, T_gt, 3);
  if (!keep_normals) {
    pair.source.normals.clear();
    pair.target.normals.clear();
  }
  f.source = f.dir / "source.ply";
  f.target = f.dir / "target.ply";
  rpk::io::write_point_cloud(f.source, pair.source);
  rpk::io::write_point_cloud(f.target, pair.target);
  f.T_gt = T_gt;
  return f;
}

rpk::Isometry3d small_motion() {
  rpk::Isometry3d T = rpk::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.12, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.05, -0.04, 0.03);
  return T;
}

}  // namespace

TEST(CliRegister, PointToPlaneWritesTheTransformAndMovedCloud) {
  const Files f = make_files("cli_register_plane", small_motion());
  const auto out = f.dir / "T.txt", moved = f.dir / "moved.ply";
  const auto r = run_rpk({"register", f.source.string(), f.target.string(), "--method", "plane", "--max-distance", "0.3",
                          "-o", out.string(), "--apply", moved.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("fitness"), std::string::npos);
  const auto T = to_iso(read_matrix(out));
  EXPECT_LT(rpk::test::rotation_error_deg(T, f.T_gt), 0.5);
  EXPECT_LT(rpk::test::translation_error(T, f.T_gt), 0.02);
  const auto cloud = rpk::io::read_point_cloud(moved);
  const auto src = rpk::io::read_point_cloud(f.source);
  ASSERT_EQ(cloud.size(), src.size());
  EXPECT_LT((cloud.positions[0].cast<double>() - T * src.positions[0].cast<double>()).norm(), 1e-5);
}

TEST(CliRegister, GicpJsonAndInitialGuess) {
  const Files f = make_files("cli_register_gicp", small_motion(), /*keep_normals=*/false);
  const auto out = f.dir / "T.txt", init = f.dir / "init.txt";
  {
    std::ofstream os(init);
    const Eigen::Matrix4d M = f.T_gt.matrix();
    for (int i = 0; i < 4; ++i) os << M(i, 0) << ' ' << M(i, 1) << ' ' << M(i, 2) << ' ' << M(i, 3) << '\n';
  }
  const auto r = run_rpk({"register", f.source.string(), f.target.string(), "--method", "gicp", "--max-distance", "0.1",
                          "--init", init.string(), "-o", out.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"T_target_source\""), std::string::npos);
  EXPECT_NE(r.out.find("\"converged\": true"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"degenerate\": false"), std::string::npos);
  EXPECT_LT(rpk::test::rotation_error_deg(to_iso(read_matrix(out)), f.T_gt), 0.5);
}

TEST(CliRegister, RansacPlusIcpFromALargeRotation) {
  const Files f = make_files("cli_register_global", rpk::test::random_transform(2.8, 1.0, 31), /*keep_normals=*/false);
  const auto out = f.dir / "T.txt";
  const auto r = run_rpk({"register", f.source.string(), f.target.string(), "--method", "ransac+icp", "--voxel", "0.05",
                          "--estimate-normals", "-o", out.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"global\""), std::string::npos);
  const auto T = to_iso(read_matrix(out));
  EXPECT_LT(rpk::test::rotation_error_deg(T, f.T_gt), 1.0);
  EXPECT_LT(rpk::test::translation_error(T, f.T_gt), 0.03);
  const auto fg = run_rpk({"register", f.source.string(), f.target.string(), "--method", "fgr+icp", "--voxel", "0.05",
                           "--estimate-normals", "-o", out.string()});
  ASSERT_EQ(fg.exit_code, 0) << fg.err;
  EXPECT_LT(rpk::test::rotation_error_deg(to_iso(read_matrix(out)), f.T_gt), 1.0);
}

TEST(CliRegister, BadInputExitsOneWithAClearMessage) {
  const Files f = make_files("cli_register_bad", small_motion(), /*keep_normals=*/false);
  const auto out = f.dir / "T.txt";
  // Missing normals for point-to-plane, without --estimate-normals.
  auto r = run_rpk({"register", f.source.string(), f.target.string(), "--method", "plane", "-o", out.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("normals"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  // Empty cloud.
  const auto empty = f.dir / "empty.xyz";
  { std::ofstream os(empty); }
  r = run_rpk({"register", empty.string(), f.target.string(), "--method", "icp", "-o", out.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_FALSE(r.err.empty());
  // NaN point.
  const auto nan_file = f.dir / "nan.xyz";
  {
    std::ofstream os(nan_file);
    os << "0 0 0\n1 nan 0\n0 1 0\n";
  }
  r = run_rpk({"register", nan_file.string(), f.target.string(), "--method", "icp", "-o", out.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_FALSE(r.err.empty());
  // Non-finite and malformed initial transforms.
  const auto init = f.dir / "init.txt";
  {
    std::ofstream os(init);
    os << "1 0 0 inf\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
  }
  r = run_rpk({"register", f.source.string(), f.target.string(), "--method", "icp", "--init", init.string(), "-o", out.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("init.txt"), std::string::npos) << r.err;
  {
    std::ofstream os(init);
    os << "1 0 0\n";
  }
  r = run_rpk({"register", f.source.string(), f.target.string(), "--method", "icp", "--init", init.string(), "-o", out.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("16"), std::string::npos) << r.err;
  // Global method without a scale.
  r = run_rpk({"register", f.source.string(), f.target.string(), "--method", "ransac", "--estimate-normals", "-o", out.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("voxel"), std::string::npos) << r.err;
  // Unknown method and missing output are usage errors.
  EXPECT_EQ(run_rpk({"register", f.source.string(), f.target.string(), "--method", "bogus", "-o", out.string()}).exit_code, 1);
  EXPECT_EQ(run_rpk({"register", f.source.string(), f.target.string()}).exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(out));
}
