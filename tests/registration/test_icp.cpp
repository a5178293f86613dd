// ICP family against known transforms on synthetic partial views (the product cost x kernel x
// correspondence mode), the gates and the pyramid, target reuse, determinism, bad and degenerate input,
// and the Stanford bunny scans with bun.conf ground truth.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "registration/registration_scenes.hpp"
#include "rpk/io/range_scan_conf.hpp"
#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/registration/icp.hpp"
#include "testing/scenes.hpp"
#include "testing/shared_data.hpp"

namespace reg = rpk::registration;
using rpk::Isometry3d;
using rpk::test::rotation_error_deg;
using rpk::test::translation_error;

namespace {

constexpr double kPi = 3.14159265358979323846;

Isometry3d make_pose(double angle_deg, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle_deg * kPi / 180.0, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

const rpk::test::RegistrationPair& blob_easy() {
  static const auto pair = rpk::test::blob_pair(2000, 15000, 40.0, 0.002, make_pose(10.0, {1, 2, 3}, {0.08, -0.05, 0.04}));
  return pair;
}

rpk::PinholeCamera small_camera() {
  rpk::PinholeCamera cam;
  cam.width = 80;
  cam.height = 60;
  cam.fx = cam.fy = 70.0;
  cam.cx = 39.5;
  cam.cy = 29.5;
  return cam;
}

const rpk::test::RegistrationPair& depth_easy() {
  static const auto pair =
      rpk::test::depth_surface_pair(small_camera(), 1500, 0.002, make_pose(1.5, {0.3, 1, 0.2}, {0.02, -0.015, 0.02}));
  return pair;
}

void expect_recovered(const reg::RegistrationResult& r, const rpk::test::RegistrationPair& pair, const std::string& what) {
  const double rot = rotation_error_deg(r.T_target_source, pair.T_target_source);
  const double tr = translation_error(r.T_target_source, pair.T_target_source);
  EXPECT_LT(rot, 0.5) << what << " rotation error [deg]; " << r.message;
  EXPECT_LT(tr, 0.01 * pair.scene_size) << what << " translation error [m]; " << r.message;
  EXPECT_GT(r.fitness, 0.3) << what;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The product cost x kernel x correspondence mode.

using ProductParam = std::tuple<reg::IcpCost, reg::RobustKernel, reg::CorrespondenceMode>;
class IcpProduct : public ::testing::TestWithParam<ProductParam> {};

TEST_P(IcpProduct, RecoversKnownTransformOnPartialNoisyViews) {
  const auto [cost, kernel, mode] = GetParam();
  reg::IcpSettings s;
  s.cost = cost;
  s.kernel.kernel = kernel;
  s.kernel.adaptive_scale = true;
  s.max_iterations = 60;
  s.estimate_normals = true;
  const bool projective = mode == reg::CorrespondenceMode::projective;
  const auto& pair = projective ? depth_easy() : blob_easy();
  s.correspondence = mode;
  if (projective) s.target_camera = small_camera();
  s.max_correspondence_distance = projective ? 0.1 : 0.3;
  if (cost == reg::IcpCost::point_to_point || cost == reg::IcpCost::point_to_point_gauss_newton) {
    // Point-to-point is biased by the non-overlapping part under a wide gate: shrink it as it converges.
    s.distance_shrink_factor = 0.85;
    s.min_correspondence_distance = 0.04;
  }
  const auto r = reg::icp(pair.source, pair.target, s);
  std::ostringstream what;
  what << reg::to_string(cost) << " / " << reg::to_string(kernel) << " / " << (projective ? "projective" : "kd-tree");
  expect_recovered(r, pair, what.str());
  EXPECT_GT(r.iterations, 0);
  EXPECT_FALSE(r.degenerate) << what.str();
}

std::string product_name(const ::testing::TestParamInfo<ProductParam>& info) {
  return std::string(reg::to_string(std::get<0>(info.param))) + "_" + reg::to_string(std::get<1>(info.param)) + "_" +
         (std::get<2>(info.param) == reg::CorrespondenceMode::projective ? "projective" : "kdtree");
}

const auto kAllKernels = ::testing::Values(reg::RobustKernel::none, reg::RobustKernel::huber, reg::RobustKernel::tukey,
                                           reg::RobustKernel::cauchy, reg::RobustKernel::geman_mcclure);

INSTANTIATE_TEST_SUITE_P(KdTree, IcpProduct,
                         ::testing::Combine(::testing::Values(reg::IcpCost::point_to_point, reg::IcpCost::point_to_point_gauss_newton,
                                                              reg::IcpCost::point_to_plane, reg::IcpCost::symmetric_point_to_plane,
                                                              reg::IcpCost::generalized, reg::IcpCost::colored),
                                            kAllKernels, ::testing::Values(reg::CorrespondenceMode::nearest_neighbor)),
                         product_name);

// Projective association pairs points along the target's viewing rays, so lateral motion is only observable
// through surface normals: the plane-based costs are the ones that pair with it (as in KinectFusion).
INSTANTIATE_TEST_SUITE_P(Projective, IcpProduct,
                         ::testing::Combine(::testing::Values(reg::IcpCost::point_to_plane, reg::IcpCost::symmetric_point_to_plane,
                                                              reg::IcpCost::generalized, reg::IcpCost::colored),
                                            kAllKernels, ::testing::Values(reg::CorrespondenceMode::projective)),
                         product_name);

// ---------------------------------------------------------------------------------------------

TEST(RobustKernel, WeightsMatchTheirDefinitions) {
  EXPECT_DOUBLE_EQ(reg::robust_weight(reg::RobustKernel::none, 5.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(reg::robust_weight(reg::RobustKernel::huber, 0.5, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(reg::robust_weight(reg::RobustKernel::huber, 4.0, 1.0), 0.25);
  EXPECT_DOUBLE_EQ(reg::robust_weight(reg::RobustKernel::tukey, 1.5, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(reg::robust_weight(reg::RobustKernel::tukey, 0.5, 1.0), 0.75 * 0.75);
  EXPECT_DOUBLE_EQ(reg::robust_weight(reg::RobustKernel::cauchy, 2.0, 1.0), 0.2);
  EXPECT_DOUBLE_EQ(reg::robust_weight(reg::RobustKernel::geman_mcclure, 1.0, 1.0), 0.25);
  std::vector<double> r = {1, 1, 1, 100, 1, 1, 1};
  EXPECT_NEAR(reg::adaptive_kernel_scale(reg::RobustKernel::huber, r, 1e-6), 1.345 * 1.4826, 1e-12);
  EXPECT_THROW(reg::parse_robust_kernel("bogus"), rpk::InvalidArgument);
}

TEST(Icp, FixedScaleKernelsRejectOutliers) {
  auto pair = blob_easy();
  rpk::Rng rng(99);
  const std::size_t n_out = pair.source.size() / 3;  // 25 % of the source are gross outliers
  for (std::size_t i = 0; i < n_out; ++i) {
    pair.source.positions.emplace_back(float(rng.uniform(-1.2, 1.2)), float(rng.uniform(-1.2, 1.2)), float(rng.uniform(-1.2, 1.2)));
    pair.source.normals.emplace_back(0.f, 0.f, 1.f);
    pair.source.colors.emplace_back(0.5f, 0.5f, 0.5f);
  }
  for (auto k : {reg::RobustKernel::huber, reg::RobustKernel::tukey, reg::RobustKernel::cauchy, reg::RobustKernel::geman_mcclure}) {
    reg::IcpSettings s;
    s.kernel = {k, 0.02, false};
    s.max_correspondence_distance = 0.3;
    s.max_iterations = 60;
    const auto r = reg::icp(pair.source, pair.target, s);
    expect_recovered(r, pair, reg::to_string(k));
  }
}

TEST(Icp, GatesTrimmingMutualAndShrinkingGate) {
  const auto& pair = blob_easy();
  {
    reg::IcpSettings s;
    s.max_correspondence_distance = 0.3;
    s.distance_shrink_factor = 0.8;
    s.min_correspondence_distance = 0.05;
    s.max_iterations = 40;
    expect_recovered(reg::icp(pair.source, pair.target, s), pair, "shrinking gate");
  }
  {
    reg::IcpSettings s;
    s.max_correspondence_distance = 0.3;
    s.trim_fraction = 0.7;
    expect_recovered(reg::icp(pair.source, pair.target, s), pair, "trimmed");
  }
  {
    reg::IcpSettings s;
    s.cost = reg::IcpCost::point_to_point;
    s.max_correspondence_distance = 0.3;
    s.mutual = true;
    s.max_iterations = 80;
    expect_recovered(reg::icp(pair.source, pair.target, s), pair, "mutual");
  }
  {
    reg::IcpSettings s;
    s.max_correspondence_distance = 0.3;
    s.max_normal_angle = 30.0;
    expect_recovered(reg::icp(pair.source, pair.target, s), pair, "normal gate");
  }
}

TEST(Icp, VoxelPyramidFromLargerInitialError) {
  const auto pair = rpk::test::blob_pair(4000, 6000, 30.0, 0.002, make_pose(25.0, {0, 1, 1}, {0.2, 0.1, -0.1}));
  reg::IcpSettings s;
  s.cost = reg::IcpCost::point_to_plane;
  s.pyramid = {{0.12, 0.6, 20}, {0.06, 0.25, 20}, {0.0, 0.08, 30}};
  const auto r = reg::icp(pair.source, pair.target, s);
  expect_recovered(r, pair, "pyramid");
  EXPECT_TRUE(r.converged) << r.message;
}

TEST(Icp, ReusableTargetAndInitialGuess) {
  const auto& pair = blob_easy();
  reg::IcpSettings s;
  s.cost = reg::IcpCost::generalized;
  s.max_correspondence_distance = 0.3;
  const reg::RegistrationTarget target(pair.target, reg::target_settings_for(s));
  EXPECT_TRUE(target.has_covariances());
  const auto a = reg::icp(pair.source, target, s);
  expect_recovered(a, pair, "reused target, identity guess");
  s.initial_guess = a.T_target_source;
  const auto b = reg::icp(pair.source, target, s);
  expect_recovered(b, pair, "reused target, refined guess");
  EXPECT_LE(b.iterations, a.iterations);
  // The same call on the raw cloud gives the same answer.
  s.initial_guess = Isometry3d::Identity();
  const auto c = reg::icp(pair.source, pair.target, s);
  EXPECT_TRUE(c.T_target_source.isApprox(a.T_target_source, 1e-9));
  // Costs the target was not prepared for are refused with a clear message.
  reg::IcpSettings colored = s;
  colored.cost = reg::IcpCost::colored;
  EXPECT_THROW(reg::icp(pair.source, target, colored), rpk::InvalidArgument);
}

TEST(Icp, DeterministicForAnyThreadCount) {
  const auto& pair = blob_easy();
  for (auto cost : {reg::IcpCost::point_to_plane, reg::IcpCost::generalized}) {
    reg::IcpSettings s;
    s.cost = cost;
    s.max_correspondence_distance = 0.3;
    s.num_threads = 1;
    const auto a = reg::icp(pair.source, pair.target, s);
    s.num_threads = 2;
    const auto b = reg::icp(pair.source, pair.target, s);
    EXPECT_EQ(a.T_target_source.matrix(), b.T_target_source.matrix());
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.num_inliers, b.num_inliers);
  }
}

TEST(Icp, ResultStatisticsAreConsistent) {
  const auto& pair = blob_easy();
  reg::IcpSettings s;
  s.max_correspondence_distance = 0.3;
  const auto r = reg::icp(pair.source, pair.target, s);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.fitness, double(r.num_inliers) / double(pair.source.size()), 1e-12);
  EXPECT_LT(r.rmse, s.max_correspondence_distance);  // partial overlap: non-overlapping points still pair inside the gate
  EXPECT_TRUE(r.information.isApprox(r.information.transpose()));
  EXPECT_GT(r.information.determinant(), 0.0);
  EXPECT_GT(r.timings.total, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Degenerate and bad input.

TEST(Icp, PlaneOnlyCloudIsFlaggedDegenerate) {
  const auto target = rpk::test::plane_cloud(3000, 1.0f, 3);
  const Isometry3d T_gt = make_pose(0.0, {0, 0, 1}, {0.0, 0.0, 0.03});
  const auto source = rpk::transformed(rpk::test::plane_cloud(2000, 0.8f, 4), T_gt.inverse());
  reg::IcpSettings s;
  s.max_correspondence_distance = 0.2;
  const auto r = reg::icp(source, target, s);
  ASSERT_TRUE(r.degenerate);
  ASSERT_EQ(r.degenerate_directions.size(), 3u);  // x and y translation, rotation about z
  for (const auto& d : r.degenerate_directions) {
    EXPECT_NEAR(d[2], 0.0, 1e-3);  // z translation is constrained
    EXPECT_NEAR(d[3], 0.0, 1e-3);  // so are rotations about x and y
    EXPECT_NEAR(d[4], 0.0, 1e-3);
  }
  // The constrained part is solved, and nothing moves along the free directions.
  EXPECT_TRUE(r.T_target_source.matrix().allFinite());
  EXPECT_NEAR(r.T_target_source.translation().z(), 0.03, 1e-4);
  EXPECT_NEAR(r.T_target_source.translation().head<2>().norm(), 0.0, 1e-6);
  EXPECT_LT(rotation_error_deg(r.T_target_source, T_gt), 0.05);
}

TEST(Icp, BadInputThrowsClearErrors) {
  const auto& pair = blob_easy();
  const rpk::PointCloud empty;
  auto expect_message = [](auto&& f, const std::string& needle) {
    try {
      f();
      ADD_FAILURE() << "expected InvalidArgument mentioning '" << needle << "'";
    } catch (const rpk::InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_message([&] { reg::icp(empty, pair.target); }, "empty");
  expect_message([&] { reg::icp(pair.source, empty); }, "empty");
  auto with_nan = pair.source;
  with_nan.positions[5].x() = std::numeric_limits<float>::quiet_NaN();
  expect_message([&] { reg::icp(with_nan, pair.target); }, "non-finite");
  rpk::PointCloud bare(pair.target.positions);
  expect_message([&] { reg::icp(pair.source, bare); }, "normals");
  rpk::PointCloud bare_source(pair.source.positions);
  reg::IcpSettings sym;
  sym.cost = reg::IcpCost::symmetric_point_to_plane;
  expect_message([&] { reg::icp(bare_source, pair.target, sym); }, "normals");
  reg::IcpSettings bad_init;
  bad_init.initial_guess.translation().x() = std::numeric_limits<double>::infinity();
  expect_message([&] { reg::icp(pair.source, pair.target, bad_init); }, "initial_guess");
  reg::IcpSettings colored;
  colored.cost = reg::IcpCost::colored;
  rpk::PointCloud no_color = pair.target;
  no_color.colors.clear();
  expect_message([&] { reg::icp(pair.source, no_color, colored); }, "colour");
  reg::IcpSettings bad_gate;
  bad_gate.max_correspondence_distance = -1.0;
  expect_message([&] { reg::icp(pair.source, pair.target, bad_gate); }, "max_correspondence_distance");
}

TEST(Icp, SinglePointIsReportedNotConverged) {
  rpk::PointCloud one(std::vector<Eigen::Vector3f>{{0.f, 0.f, 0.f}});
  reg::IcpSettings s;
  s.cost = reg::IcpCost::point_to_point;
  const auto r = reg::icp(one, blob_easy().target, s);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("too few"), std::string::npos) << r.message;
  EXPECT_TRUE(r.degenerate);
  EXPECT_TRUE(r.T_target_source.isApprox(Isometry3d::Identity()));
}

TEST(Icp, OrganizedSourceWithInvalidPixelsIsAccepted) {
  // The organized target carries a band of NaN pixels; registering it onto itself works.
  const auto& pair = depth_easy();
  reg::IcpSettings s;
  s.estimate_normals = true;
  s.max_correspondence_distance = 0.1;
  const auto r = reg::icp(pair.target, pair.target, s);
  EXPECT_LT(rotation_error_deg(r.T_target_source, Isometry3d::Identity()), 1e-3);
  EXPECT_GT(r.fitness, 0.99);
}

// ---------------------------------------------------------------------------------------------
// Stanford bunny range scans with the bun.conf ground truth (p_world = R(q)^T p + t, see SOURCE.md).

TEST(IcpBunny, ScanPairsMatchBunConf) {
  RPK_REQUIRE_SHARED_DATA(dir, "stanford_bunny_scans/data");
  const auto load = [&](const std::string& f) {
    auto c = rpk::voxel_downsample(rpk::remove_non_finite(rpk::io::read_point_cloud(dir / f)), {0.003f}).cloud;
    rpk::estimate_normals(c, {.k = 20});
    return c;
  };
  const auto target = load("bun000.ply");
  const Isometry3d T_w0 = rpk::io::range_scan_pose(dir / "bun.conf", "bun000.ply");
  for (const std::string f : {"bun045.ply", "bun315.ply"}) {
    const auto source = load(f);
    const Isometry3d T_gt = T_w0.inverse() * rpk::io::range_scan_pose(dir / "bun.conf", f);
    for (auto cost : {reg::IcpCost::point_to_plane, reg::IcpCost::generalized}) {
      reg::IcpSettings s;
      s.cost = cost;
      s.max_correspondence_distance = 0.02;
      s.distance_shrink_factor = 0.9;
      s.min_correspondence_distance = 0.005;
      s.max_iterations = 50;
      s.initial_guess = make_pose(5.0, {1, -1, 2}, {0.005, -0.004, 0.003}) * T_gt;
      const auto r = reg::icp(source, target, s);
      // The bunny is ~0.15 m across: 1 % is 1.5 mm.
      EXPECT_LT(rotation_error_deg(r.T_target_source, T_gt), 0.5) << f << " " << reg::to_string(cost);
      EXPECT_LT(translation_error(r.T_target_source, T_gt), 0.0015) << f << " " << reg::to_string(cost);
    }
  }
}

TEST(Icp, ColoredIcpUsesTextureWhereGeometryIsFlat) {
  // A textured plane: geometry constrains only z, roll and pitch; the colour gradient fixes the rest.
  auto textured = [](std::size_t n, float half, std::uint64_t seed) {
    auto c = rpk::test::plane_cloud(n, half, seed);
    c.colors.clear();
    for (const auto& p : c.positions)
      c.colors.emplace_back(0.5f + 0.4f * std::sin(6.0f * p.x()) * std::cos(5.0f * p.y()), 0.5f + 0.3f * std::sin(4.0f * p.y()),
                            0.5f + 0.3f * std::cos(3.0f * p.x() + 2.0f * p.y()));
    return c;
  };
  const Isometry3d T_gt = make_pose(2.0, {0, 0, 1}, {0.03, -0.02, 0.01});
  const auto target = textured(20000, 1.0f, 3);
  const auto source = rpk::transformed(textured(4000, 0.7f, 4), T_gt.inverse());
  reg::IcpSettings s;
  s.cost = reg::IcpCost::colored;
  s.max_correspondence_distance = 0.1;
  s.max_iterations = 60;
  const auto r = reg::icp(source, target, s);
  EXPECT_LT(translation_error(r.T_target_source, T_gt), 0.005) << r.message;
  EXPECT_LT(rotation_error_deg(r.T_target_source, T_gt), 0.5);
  EXPECT_TRUE(r.degenerate);  // reported: the geometry alone does not constrain the in-plane motion
  s.cost = reg::IcpCost::point_to_plane;
  const auto g = reg::icp(source, target, s);
  EXPECT_GT(translation_error(g.T_target_source, T_gt), 0.02);  // geometry alone cannot see the shift
}
