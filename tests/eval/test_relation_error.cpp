// Relation error (Kuemmerle et al. 2009) on hand-computed cases.
#include <gtest/gtest.h>

#include <cmath>

#include "rpk/core/error.hpp"
#include "rpk/eval/relation_error.hpp"

using namespace rpk;

namespace {
StampedPose pose2d(double t, double x, double y, double yaw) { return {t, SE2{x, y, yaw}.to_isometry3d()}; }
}  // namespace

TEST(RelationError, HandComputedTranslationAndRotation) {
  // Estimate: at t=0 the origin; at t=1 (1, 0) facing +90 deg; at t=2 (1, 1).
  const Trajectory est{pose2d(0, 0, 0, 0), pose2d(1, 1, 0, M_PI / 2), pose2d(2, 1, 1, M_PI / 2)};
  std::vector<PoseRelation> rels;
  // Exact relation 0->1: zero error.
  rels.push_back({0, 1, SE2{1, 0, M_PI / 2}.to_isometry3d()});
  // 1->2: estimated relation is (1, 0, 0) in the frame at t=1; ground truth says (1, 0.3, 0): error 0.3 m.
  rels.push_back({1, 2, SE2{1, 0.3, 0}.to_isometry3d()});
  // 0->2: estimate (1, 1, 90 deg); ground truth (1, 1, 80 deg): error 10 deg, translation 0.
  rels.push_back({0, 2, SE2{1, 1, 80 * M_PI / 180}.to_isometry3d()});
  // t = 5 is not in the estimate.
  rels.push_back({0, 5, SE2{}.to_isometry3d()});
  const auto r = relation_error(est, rels);
  EXPECT_EQ(r.used, 3u);
  EXPECT_EQ(r.missing, 1u);
  ASSERT_EQ(r.entries.size(), 3u);
  EXPECT_NEAR(r.entries[0].translation_error, 0.0, 1e-12);
  EXPECT_NEAR(r.entries[1].translation_error, 0.3, 1e-12);
  EXPECT_NEAR(r.entries[2].translation_error, 0.0, 1e-12);
  EXPECT_NEAR(r.entries[2].rotation_error, 10.0, 1e-9);
  EXPECT_NEAR(r.translation.mean, 0.1, 1e-12);
  EXPECT_NEAR(r.translation.max, 0.3, 1e-12);
  EXPECT_NEAR(r.translation.std, std::sqrt((0.01 + 0.04 + 0.01) / 3.0), 1e-12);
  EXPECT_NEAR(r.rotation.mean, 10.0 / 3.0, 1e-9);
  EXPECT_NEAR(r.translation_squared.mean, 0.09 / 3.0, 1e-12);
  EXPECT_NEAR(r.rotation_squared.mean, 100.0 / 3.0, 1e-7);
}

TEST(RelationError, NearestTimestampWithinToleranceAndUnsortedInput) {
  const Trajectory est{pose2d(1.004, 2, 0, 0), pose2d(0.0, 0, 0, 0)};  // unsorted on purpose
  const std::vector<PoseRelation> rels{{0.0, 1.0, SE2{2, 0, 0}.to_isometry3d()}};
  EXPECT_EQ(relation_error(est, rels, {.max_time_difference = 0.01}).used, 1u);
  EXPECT_EQ(relation_error(est, rels, {.max_time_difference = 0.001}).missing, 1u);
  EXPECT_THROW(relation_error(est, rels, {.max_time_difference = -1}), InvalidArgument);
}

TEST(RelationError, PlanarProjectionIgnoresRollPitchAndZ) {
  Isometry3d a = Isometry3d::Identity(), b = Isometry3d::Identity();
  b.translation() = Eigen::Vector3d(1, 0, 0.5);
  b.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Trajectory est{{0, a}, {1, b}};
  const std::vector<PoseRelation> rels{{0, 1, SE2{1, 0, 0}.to_isometry3d()}};
  EXPECT_NEAR(relation_error(est, rels, {.planar = true}).translation.mean, 0.0, 1e-12);
  EXPECT_NEAR(relation_error(est, rels).translation.mean, 0.5, 1e-12);
}
