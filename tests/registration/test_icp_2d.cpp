// 2D ICP tests: known rigid transforms of synthetic point sets, trimming of outliers, degenerate input.
#include <gtest/gtest.h>

#include <cmath>

#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/registration/icp_2d.hpp"

using namespace rpk;
using namespace rpk::registration;

namespace {
/// Points along the outline of an asymmetric polygon (an L with a notch), 2 cm spacing.
std::vector<Eigen::Vector2d> outline() {
  const std::vector<Eigen::Vector2d> c{{0, 0}, {4, 0}, {4, 1.5}, {2.5, 1.5}, {2.5, 3}, {1.2, 3.4}, {0, 3}};
  std::vector<Eigen::Vector2d> pts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector2d a = c[i], b = c[(i + 1) % c.size()];
    const int n = int((b - a).norm() / 0.02);
    for (int k = 0; k < n; ++k) pts.push_back(a + (b - a) * (double(k) / n));
  }
  return pts;
}
}  // namespace

TEST(RigidTransform2d, ExactForNoiseFreePairs) {
  const SE2 T{1.0, -2.0, 0.7};
  std::vector<Eigen::Vector2d> a{{0, 0}, {1, 0}, {0, 2}, {3, 1}}, b;
  for (const auto& p : a) b.push_back(T * p);
  SE2 est;
  ASSERT_TRUE(rigid_transform_2d(a, b, est));
  EXPECT_NEAR(est.x, T.x, 1e-12);
  EXPECT_NEAR(est.y, T.y, 1e-12);
  EXPECT_NEAR(est.theta, T.theta, 1e-12);
  EXPECT_FALSE(rigid_transform_2d({{1, 1}, {1, 1}}, {{0, 0}, {0, 0}}, est));
  EXPECT_THROW(rigid_transform_2d(a, {{0, 0}}, est), InvalidArgument);
}

class Icp2dMetrics : public ::testing::TestWithParam<Icp2dMetric> {};

TEST_P(Icp2dMetrics, RecoversKnownTransformWithNoiseAndOutliers) {
  const auto target = outline();
  const SE2 T_target_source{0.15, -0.1, 0.08};
  Rng rng(9);
  std::vector<Eigen::Vector2d> source;
  const SE2 inv = T_target_source.inverse();
  for (std::size_t i = 0; i < target.size(); i += 2)
    source.push_back(inv * (target[i] + Eigen::Vector2d(rng.normal(0, 0.003), rng.normal(0, 0.003))));
  for (int i = 0; i < 20; ++i) source.push_back({rng.uniform(-1, 5), rng.uniform(-1, 4)});  // clutter
  Icp2dSettings s;
  s.metric = GetParam();
  const auto r = icp_2d(source, target, SE2{}, s);
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_NEAR(r.T_target_source.x, T_target_source.x, 3e-3);
  EXPECT_NEAR(r.T_target_source.y, T_target_source.y, 3e-3);
  EXPECT_NEAR(r.T_target_source.theta, T_target_source.theta, 1e-3);
  EXPECT_LT(r.rmse, 0.01);
  EXPECT_GT(r.inliers, source.size() / 2);
  EXPECT_GT(r.translation_conditioning, 0.1);
  EXPECT_GT(r.information.determinant(), 0.0);
  EXPECT_GT(r.covariance(0, 0), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Metrics, Icp2dMetrics, ::testing::Values(Icp2dMetric::point_to_point, Icp2dMetric::point_to_line));

TEST(Icp2d, PointToLineConvergesInFewerIterations) {
  const auto target = outline();
  const SE2 T{0.1, 0.1, 0.05};
  std::vector<Eigen::Vector2d> source;
  for (std::size_t i = 1; i < target.size(); i += 3) source.push_back(T.inverse() * target[i]);
  Icp2dSettings s;
  s.translation_tolerance = 1e-6;
  s.rotation_tolerance = 1e-6;
  const auto p2p = icp_2d(source, target, SE2{}, s);
  s.metric = Icp2dMetric::point_to_line;
  const auto p2l = icp_2d(source, target, SE2{}, s);
  ASSERT_TRUE(p2l.converged) << p2l.failure;
  EXPECT_LT(p2l.iterations, p2p.iterations);
  EXPECT_NEAR(p2l.T_target_source.x, T.x, 1e-4);
  EXPECT_NEAR(p2l.T_target_source.theta, T.theta, 1e-4);
}

TEST(Icp2d, ReportsTooFewCorrespondencesAndParallelWallDegeneracy) {
  std::vector<Eigen::Vector2d> walls;
  for (int i = 0; i < 200; ++i) {
    walls.emplace_back(-5.0 + 0.05 * i, -1.0);
    walls.emplace_back(-5.0 + 0.05 * i, 1.0);
  }
  Icp2dSettings s;
  s.metric = Icp2dMetric::point_to_line;
  const auto far = icp_2d(walls, walls, SE2{0, 50, 0}, s);
  EXPECT_FALSE(far.converged);
  EXPECT_NE(far.failure.find("too few correspondences"), std::string::npos);
  const auto r = icp_2d(walls, walls, SE2{0.0, 0.05, 0.0}, s);
  EXPECT_LT(r.translation_conditioning, 1e-3);
  EXPECT_NEAR(std::abs(r.weakest_direction.x()), 1.0, 1e-3);  // unobservable along the walls
  EXPECT_NEAR(r.T_target_source.y, 0.0, 1e-3);
  EXPECT_THROW(icp_2d(walls, walls, SE2{}, {.trim_fraction = 1.5}), InvalidArgument);
  EXPECT_FALSE(icp_2d({}, walls).converged);
}
