// ATE / RPE: hand-computed cases, alignment cases with known transforms, and the published TUM
// benchmark number for fr2/desk (evo's doc/performance.md, quoted in ../shared/data SOURCE.md).
#include <gtest/gtest.h>

#include <cmath>

#include "rpk/core/error.hpp"
#include "rpk/eval/trajectory_metrics.hpp"
#include "rpk/io/trajectory_io.hpp"
#include "testing/scenes.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;

namespace {
/// A wavy 3D path with changing orientation, one pose every 0.1 s.
Trajectory wavy_trajectory(std::size_t n, double t0 = 100.0) {
  Trajectory t;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = double(i) * 0.1;
    Isometry3d T = Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(std::cos(s), std::sin(1.3 * s), 0.3 * s);
    T.linear() = so3_exp(Eigen::Vector3d(0.1 * s, 0.2 * std::sin(s), 0.05 * s));
    t.push_back({t0 + s, T});
  }
  return t;
}
Trajectory transformed(const Trajectory& t, const Isometry3d& T_a_b, double scale = 1.0, double dt = 0.0) {
  Trajectory out = t;
  for (auto& p : out) {
    Isometry3d P = p.pose;
    P.translation() *= scale;
    p.pose = T_a_b * P;
    p.timestamp += dt;
  }
  return out;
}
}  // namespace

TEST(ErrorStatistics, HandComputed) {
  const auto s = error_statistics({3.0, 1.0, 4.0, 2.0});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(30.0 / 4.0));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // population std
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(error_statistics({5.0, 1.0, 2.0}).median, 2.0);
  EXPECT_EQ(error_statistics({}).count, 0u);
}

TEST(Ate, RigidOffsetIsRemovedByAlignmentAndKnownWithout) {
  const Trajectory gt = wavy_trajectory(60);
  const Isometry3d T = test::random_transform(1.0, 2.0, 11);
  const Trajectory est = transformed(gt, T.inverse(), 1.0, 0.004);  // est in another world frame, 4 ms clock skew
  const auto aligned = absolute_trajectory_error(gt, est);
  ASSERT_TRUE(aligned.valid) << aligned.failure;
  EXPECT_EQ(aligned.translation.count, 60u);
  EXPECT_LT(aligned.translation.rmse, 1e-9);
  EXPECT_LT((aligned.S_gt_est.rigid().matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-9);

  // Without alignment a pure translation offset d gives error |d| for every pose.
  Isometry3d shift = Isometry3d::Identity();
  shift.translation() = Eigen::Vector3d(0.3, -0.4, 0.0);  // |d| = 0.5
  const auto raw = absolute_trajectory_error(gt, transformed(gt, shift), {.alignment = TrajectoryAlignment::none});
  ASSERT_TRUE(raw.valid);
  EXPECT_NEAR(raw.translation.rmse, 0.5, 1e-12);
  EXPECT_NEAR(raw.translation.mean, 0.5, 1e-12);
  EXPECT_NEAR(raw.translation.std, 0.0, 1e-9);
  EXPECT_NEAR(raw.translation.max, 0.5, 1e-12);
}

TEST(Ate, Sim3RecoversMonocularScale) {
  const Trajectory gt = wavy_trajectory(50);
  const Isometry3d T = test::random_transform(0.7, 1.0, 12);
  const Trajectory est = transformed(gt, T, 0.37);  // monocular: scaled and moved
  const auto rigid = absolute_trajectory_error(gt, est, {.alignment = TrajectoryAlignment::rigid});
  const auto sim3 = absolute_trajectory_error(gt, est, {.alignment = TrajectoryAlignment::sim3});
  ASSERT_TRUE(rigid.valid && sim3.valid);
  EXPECT_GT(rigid.translation.rmse, 0.1);
  EXPECT_LT(sim3.translation.rmse, 1e-9);
  EXPECT_NEAR(sim3.S_gt_est.scale, 1.0 / 0.37, 1e-9);
}

TEST(Ate, HandComputedAlignedErrors) {
  // Four ground-truth corners of a square; the estimate moves two opposite corners outward by e along
  // the diagonal. The centroid and the optimal rotation stay unchanged by symmetry, so the aligned
  // errors are e, 0, e, 0: rmse = e / sqrt(2), mean = e / 2, median = e / 2, max = e.
  const double e = 0.1;
  Trajectory gt, est;
  const Eigen::Vector3d corners[4] = {{1, 1, 0}, {-1, 1, 0}, {-1, -1, 0}, {1, -1, 0}};
  for (int i = 0; i < 4; ++i) {
    Isometry3d P = Isometry3d::Identity();
    P.translation() = corners[i];
    gt.push_back({double(i), P});
    if (i % 2 == 0) P.translation() += e * corners[i].normalized();
    est.push_back({double(i), P});
  }
  const auto r = absolute_trajectory_error(gt, est);
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.translation.rmse, e / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(r.translation.mean, e / 2, 1e-12);
  EXPECT_NEAR(r.translation.median, e / 2, 1e-12);
  EXPECT_NEAR(r.translation.max, e, 1e-12);
  EXPECT_NEAR(r.translation.min, 0.0, 1e-12);
}

TEST(Ate, AssociationRespectsMaxDtAndFailuresAreReported) {
  const Trajectory gt = wavy_trajectory(20);
  const auto far = absolute_trajectory_error(gt, transformed(gt, Isometry3d::Identity(), 1.0, 0.05));
  EXPECT_FALSE(far.valid);
  EXPECT_NE(far.failure.find("max_dt"), std::string::npos);
  EXPECT_TRUE(absolute_trajectory_error(gt, transformed(gt, Isometry3d::Identity(), 1.0, 0.05), {.max_dt = 0.06}).valid);
  // Collinear positions: a rigid alignment is not determined; reported, never an identity in disguise.
  Trajectory line;
  for (int i = 0; i < 10; ++i) {
    Isometry3d P = Isometry3d::Identity();
    P.translation() = Eigen::Vector3d(0.1 * i, 0, 0);
    line.push_back({double(i), P});
  }
  const auto degenerate = absolute_trajectory_error(line, line);
  EXPECT_FALSE(degenerate.valid);
  EXPECT_TRUE(absolute_trajectory_error(line, line, {.alignment = TrajectoryAlignment::none}).valid);
  EXPECT_THROW(absolute_trajectory_error({}, line), InvalidArgument);
  EXPECT_THROW(absolute_trajectory_error(line, line, {.max_dt = -1}), InvalidArgument);
}

TEST(Rpe, ConstantRelativeErrorGivesKnownValues) {
  // Estimate: every step carries an extra body-frame motion D (2 cm along x, 1 degree about z), so
  // P_i^-1 P_{i+1} = (Q_i^-1 Q_{i+1}) D and, for straight gt motion along x with no rotation,
  // E = D exactly: translational RPE 0.02 m, rotational 1 degree, for every pair.
  const double deg = M_PI / 180.0;
  Isometry3d D = Isometry3d::Identity();
  D.linear() = Eigen::AngleAxisd(deg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  D.translation() = Eigen::Vector3d(0.02, 0, 0);
  Isometry3d step = Isometry3d::Identity();
  step.translation() = Eigen::Vector3d(0.1, 0, 0);
  Trajectory gt, est;
  Isometry3d Q = Isometry3d::Identity(), P = Isometry3d::Identity();
  for (int i = 0; i < 30; ++i) {
    gt.push_back({double(i) * 0.1, Q});
    est.push_back({double(i) * 0.1, P});
    Q = Q * step;
    P = P * step * D;
  }
  const auto r = relative_pose_error(gt, est);
  ASSERT_TRUE(r.valid) << r.failure;
  EXPECT_EQ(r.translation.count, 29u);
  EXPECT_NEAR(r.translation.rmse, 0.02, 1e-12);
  EXPECT_NEAR(r.translation.max, 0.02, 1e-12);
  EXPECT_NEAR(r.rotation.mean, deg, 1e-9);
  EXPECT_NEAR(r.rotation.median, deg, 1e-9);

  // Delta of 2 frames: E = (S^2)^-1 S D S D with S = step; hand-computed from the composition.
  const Isometry3d E2 = (step * step).inverse() * (step * D * step * D);
  const auto r2 = relative_pose_error(gt, est, {.delta = 2});
  ASSERT_TRUE(r2.valid);
  EXPECT_EQ(r2.translation.count, 28u);
  EXPECT_NEAR(r2.translation.rmse, E2.translation().norm(), 1e-12);
  EXPECT_NEAR(r2.rotation.rmse, 2 * deg, 1e-9);

  // Delta in metres along the ground truth: 0.3 m = 3 steps of 0.1 m.
  const auto r3 = relative_pose_error(gt, est, {.delta = 0.3, .unit = RpeDeltaUnit::metres});
  ASSERT_TRUE(r3.valid);
  EXPECT_EQ(r3.translation.count, 27u);
  EXPECT_EQ(r3.errors.front().second, 3u);
  EXPECT_NEAR(r3.rotation.max, 3 * deg, 1e-9);
}

TEST(Rpe, IsInvariantToTheEstimateWorldFrameAndRejectsBadDelta) {
  const Trajectory gt = wavy_trajectory(40);
  const auto r = relative_pose_error(gt, transformed(gt, test::random_transform(2.0, 3.0, 13)));
  ASSERT_TRUE(r.valid);
  EXPECT_LT(r.translation.max, 1e-9);
  EXPECT_LT(r.rotation.max, 1e-7);
  EXPECT_FALSE(relative_pose_error(gt, gt, {.delta = 100}).valid);
  EXPECT_THROW(relative_pose_error(gt, gt, {.delta = 1.5}), InvalidArgument);
  EXPECT_THROW(relative_pose_error(gt, gt, {.delta = 0}), InvalidArgument);
}

// Published reference (TUM evaluate_ate.py, max_dt 0.02 s, SE(3) alignment): fr2/desk ORB-SLAM,
// 2223 pairs, RMSE 0.008144, mean 0.007514, median 0.007432, std 0.003140, max 0.024329 [m].
// The reference prints 6 decimals, so agreement is required to 1e-6 m (half a unit in the last place
// plus rounding of the other implementation's float64 sums).
TEST(Ate, ReproducesPublishedTumNumberFr2DeskOrb) {
  RPK_REQUIRE_SHARED_DATA(dir, "tum_rgbd_trajectories");
  const auto gt = io::read_tum_trajectory(dir / "fr2_desk_groundtruth.txt");
  const auto est = io::read_tum_trajectory(dir / "fr2_desk_ORB.txt");
  const auto r = absolute_trajectory_error(gt, est, {.max_dt = 0.02, .alignment = TrajectoryAlignment::rigid});
  ASSERT_TRUE(r.valid) << r.failure;
  EXPECT_EQ(r.translation.count, 2223u);
  EXPECT_NEAR(r.translation.rmse, 0.008144, 1e-6);
  EXPECT_NEAR(r.translation.mean, 0.007514, 1e-6);
  EXPECT_NEAR(r.translation.median, 0.007432, 1e-6);
  EXPECT_NEAR(r.translation.std, 0.003140, 1e-6);
  EXPECT_NEAR(r.translation.max, 0.024329, 1e-6);
}

// No published numbers for the other estimates; check what must hold on real data: the rigid
// alignment of RGBD-SLAM on fr1/xyz gives a centimetre-level error, and Sim(3) is needed for the
// scale-ambiguous monocular keyframes (its error is far smaller than the rigid one).
TEST(Ate, RealEstimatesBehaveAsExpected) {
  RPK_REQUIRE_SHARED_DATA(dir, "tum_rgbd_trajectories");
  const auto gt = io::read_tum_trajectory(dir / "freiburg1_xyz-groundtruth.txt");
  const auto rgbdslam = absolute_trajectory_error(gt, io::read_tum_trajectory(dir / "freiburg1_xyz-rgbdslam.txt"));
  ASSERT_TRUE(rgbdslam.valid);
  EXPECT_GT(rgbdslam.translation.count, 700u);
  EXPECT_LT(rgbdslam.translation.rmse, 0.05);
  const auto mono = io::read_tum_trajectory(dir / "freiburg1_xyz-ORB_kf_mono.txt");
  const auto rigid = absolute_trajectory_error(gt, mono, {.alignment = TrajectoryAlignment::rigid});
  const auto sim3 = absolute_trajectory_error(gt, mono, {.alignment = TrajectoryAlignment::sim3});
  ASSERT_TRUE(rigid.valid && sim3.valid);
  EXPECT_LT(sim3.translation.rmse, rigid.translation.rmse);
  EXPECT_LT(sim3.translation.rmse, 0.02);
  const auto rpe = relative_pose_error(gt, io::read_tum_trajectory(dir / "freiburg1_xyz-rgbdslam.txt"),
                                       {.delta = 1.0, .unit = RpeDeltaUnit::seconds});
  ASSERT_TRUE(rpe.valid);
  EXPECT_LT(rpe.translation.rmse, 0.1);
}
