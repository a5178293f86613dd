// Global registration from FPFH correspondences: RANSAC and FGR recover poses from any rotation on
// partial views of the synthetic blob and on two Stanford bunny scans (bun.conf ground truth), are
// deterministic for a fixed seed, and report failures instead of returning garbage.
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "registration/registration_scenes.hpp"
#include "rpk/io/range_scan_conf.hpp"
#include "rpk/core/error.hpp"
#include "rpk/features/fpfh.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/registration/fgr.hpp"
#include "rpk/registration/global_ransac.hpp"
#include "rpk/registration/icp.hpp"
#include "testing/scenes.hpp"
#include "testing/shared_data.hpp"

namespace reg = rpk::registration;
using rpk::Isometry3d;
using rpk::test::rotation_error_deg;
using rpk::test::translation_error;

namespace {

struct Prepared {
  rpk::PointCloud source, target;
  std::vector<reg::Correspondence> matches;
  Isometry3d T_gt;
};

Prepared prepare(const Isometry3d& T_gt, std::uint64_t seed) {
  auto pair = rpk::test::blob_pair(6000, 6000, 30.0, 0.002, T_gt, seed);
  Prepared p;
  p.source = rpk::voxel_downsample(pair.source, {0.05f}).cloud;
  p.target = rpk::voxel_downsample(pair.target, {0.05f}).cloud;
  rpk::FpfhSettings fs;
  fs.radius = 0.25f;
  const auto fa = rpk::compute_fpfh(p.source, fs);
  const auto fb = rpk::compute_fpfh(p.target, fs);
  p.matches = reg::match_features(fa.descriptors, fb.descriptors);
  p.T_gt = T_gt;
  return p;
}

Isometry3d refine(const Prepared& p, const Isometry3d& init) {
  reg::IcpSettings s;
  s.max_correspondence_distance = 0.1;
  s.initial_guess = init;
  return reg::icp(p.source, p.target, s).T_target_source;
}

}  // namespace

TEST(GlobalRegistration, RansacAndFgrRecoverLargeRotations) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Isometry3d T_gt = rpk::test::random_transform(3.0, 1.0, 100 + seed);  // up to ~170 deg
    const Prepared p = prepare(T_gt, seed);
    ASSERT_GT(p.matches.size(), 30u);
    reg::RansacSettings rs;
    rs.max_correspondence_distance = 0.075;
    const auto r = reg::ransac_registration(p.source, p.target, p.matches, rs);
    ASSERT_TRUE(r.success) << r.message;
    EXPECT_LT(rotation_error_deg(r.T_target_source, T_gt), 5.0) << "ransac seed " << seed;
    const Isometry3d refined = refine(p, r.T_target_source);
    EXPECT_LT(rotation_error_deg(refined, T_gt), 0.5) << "ransac+icp seed " << seed;
    EXPECT_LT(translation_error(refined, T_gt), 0.02) << "ransac+icp seed " << seed;

    reg::FgrSettings fg;
    fg.max_correspondence_distance = 0.05;
    const auto f = reg::fgr_registration(p.source, p.target, p.matches, fg);
    ASSERT_TRUE(f.success) << f.message;
    EXPECT_LT(rotation_error_deg(f.T_target_source, T_gt), 5.0) << "fgr seed " << seed;
    const Isometry3d frefined = refine(p, f.T_target_source);
    EXPECT_LT(rotation_error_deg(frefined, T_gt), 0.5) << "fgr+icp seed " << seed;
    EXPECT_LT(translation_error(frefined, T_gt), 0.02) << "fgr+icp seed " << seed;
  }
}

TEST(GlobalRegistration, MutualMatchesOfAMovedCopyAreCorrect) {
  const auto cloud = rpk::voxel_downsample(rpk::test::bumpy_blob_view(8000, {1, 0, 0}, 0.3, 0.0, 5), {0.05f}).cloud;
  const auto moved = rpk::transformed(cloud, rpk::test::random_transform(2.0, 1.0, 9));
  rpk::FpfhSettings fs;
  fs.radius = 0.25f;
  const auto m = reg::match_features(rpk::compute_fpfh(cloud, fs).descriptors, rpk::compute_fpfh(moved, fs).descriptors);
  ASSERT_GT(m.size(), cloud.size() / 2);
  std::size_t correct = 0;
  for (const auto& c : m) correct += c.source == c.target ? 1 : 0;
  EXPECT_GT(double(correct) / double(m.size()), 0.95);
}

TEST(GlobalRegistration, DeterministicForFixedSeedAndAnyThreadCount) {
  const Prepared p = prepare(rpk::test::random_transform(2.0, 0.5, 55), 4);
  reg::RansacSettings rs;
  rs.num_threads = 1;
  const auto a = reg::ransac_registration(p.source, p.target, p.matches, rs);
  rs.num_threads = 2;
  const auto b = reg::ransac_registration(p.source, p.target, p.matches, rs);
  EXPECT_EQ(a.T_target_source.matrix(), b.T_target_source.matrix());
  EXPECT_EQ(a.iterations, b.iterations);
  reg::FgrSettings fg;
  fg.num_threads = 1;
  const auto c = reg::fgr_registration(p.source, p.target, p.matches, fg);
  fg.num_threads = 2;
  const auto d = reg::fgr_registration(p.source, p.target, p.matches, fg);
  EXPECT_EQ(c.T_target_source.matrix(), d.T_target_source.matrix());
  // The normal checker keeps the answer (exact normals agree after the true motion).
  reg::RansacSettings rn;
  rn.max_normal_angle = 30.0;
  const auto n = reg::ransac_registration(p.source, p.target, p.matches, rn);
  ASSERT_TRUE(n.success) << n.message;
  EXPECT_LT(rotation_error_deg(n.T_target_source, p.T_gt), 5.0);
}

TEST(GlobalRegistration, FailuresAreReportedAndBadInputThrows) {
  const Prepared p = prepare(Isometry3d::Identity(), 6);
  std::vector<reg::Correspondence> two(p.matches.begin(), p.matches.begin() + 2);
  const auto r = reg::ransac_registration(p.source, p.target, two);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("too few"), std::string::npos) << r.message;
  const auto f = reg::fgr_registration(p.source, p.target, two);
  EXPECT_FALSE(f.success);
  // Random correspondences: no consistent pose with enough inliers.
  std::vector<reg::Correspondence> junk;
  for (std::uint32_t i = 0; i < 200; ++i) junk.push_back({i % std::uint32_t(p.source.size()), (i * 7919u) % std::uint32_t(p.target.size()), 0.f});
  reg::RansacSettings rs;
  rs.min_inliers = 40;
  rs.max_iterations = 2000;
  EXPECT_FALSE(reg::ransac_registration(p.source, p.target, junk, rs).success);
  std::vector<reg::Correspondence> bad = {{0, 999999u, 0.f}};
  EXPECT_THROW(reg::ransac_registration(p.source, p.target, bad), rpk::InvalidArgument);
  EXPECT_THROW(reg::fgr_registration(p.source, p.target, bad), rpk::InvalidArgument);
  EXPECT_THROW(reg::match_features({}, {}), rpk::InvalidArgument);
}

TEST(GlobalRegistrationBunny, RansacThenIcpMatchesBunConf) {
  RPK_REQUIRE_SHARED_DATA(dir, "stanford_bunny_scans/data");
  const double voxel = 0.004;
  auto load = [&](const std::string& f) {
    auto c = rpk::voxel_downsample(rpk::remove_non_finite(rpk::io::read_point_cloud(dir / f)), {float(voxel)}).cloud;
    rpk::estimate_normals(c, {.k = 0, .radius = float(2 * voxel), .max_neighbors = 30});
    return c;
  };
  const auto target = load("bun000.ply");
  const auto source0 = load("bun045.ply");
  const Isometry3d T_gt0 = rpk::io::range_scan_pose(dir / "bun.conf", "bun000.ply").inverse() * rpk::io::range_scan_pose(dir / "bun.conf", "bun045.ply");
  // Move the source far away with a large rotation so the problem is global.
  const Isometry3d T_move = rpk::test::random_transform(2.5, 0.3, 77);
  const auto source = rpk::transformed(source0, T_move);
  const Isometry3d T_gt = T_gt0 * T_move.inverse();
  rpk::FpfhSettings fs;
  fs.radius = float(5 * voxel);
  const auto m = reg::match_features(rpk::compute_fpfh(source, fs).descriptors, rpk::compute_fpfh(target, fs).descriptors);
  reg::RansacSettings rs;
  rs.max_correspondence_distance = 1.5 * voxel;
  const auto r = reg::ransac_registration(source, target, m, rs);
  ASSERT_TRUE(r.success) << r.message;
  reg::IcpSettings is;
  is.max_correspondence_distance = 2 * voxel;
  is.initial_guess = r.T_target_source;
  const auto refined = reg::icp(source, target, is);
  EXPECT_LT(rotation_error_deg(refined.T_target_source, T_gt), 1.0);
  EXPECT_LT(translation_error(refined.T_target_source, T_gt), 0.003);
}
