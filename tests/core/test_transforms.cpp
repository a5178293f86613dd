#include <gtest/gtest.h>

#include <cmath>

#include "rpk/core/error.hpp"
#include "rpk/core/transforms.hpp"
#include "testing/scenes.hpp"

using namespace rpk;

TEST(Transforms, Se3ExpLogRoundTrip) {
  for (int seed = 0; seed < 20; ++seed) {
    const Isometry3d T = test::random_transform(3.0, 5.0, seed);
    const Isometry3d back = se3_exp(se3_log(T));
    EXPECT_LT((back.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-9) << seed;
  }
  Vector6d small = Vector6d::Zero();
  small(5) = 1e-12;
  EXPECT_LT((se3_exp(small).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-9);
}

TEST(Transforms, So3LogNearPi) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI - 1e-9, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  EXPECT_NEAR(so3_log(R).norm(), M_PI, 1e-6);
  EXPECT_LT((so3_exp(so3_log(R)) - R).norm(), 1e-6);
}

TEST(Transforms, RotationAngleAndMatrixChecks) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_NEAR(rotation_angle(T), 0.3, 1e-12);
  Eigen::Matrix4d bad = Eigen::Matrix4d::Identity();
  bad(0, 0) = 2.0;
  EXPECT_THROW(isometry_from_matrix(bad), InvalidArgument);
  bad = Eigen::Matrix4d::Identity();
  bad(1, 1) = std::nan("");
  EXPECT_THROW(isometry_from_matrix(bad), InvalidArgument);
  EXPECT_THROW(isometry_from_tq(Eigen::Vector3d::Zero(), Eigen::Quaterniond(0, 0, 0, 0)), InvalidArgument);
}

TEST(Transforms, Se2ComposeInverseAndLift) {
  const SE2 a{1.0, 2.0, 0.5}, b{-0.3, 0.7, 2.9};
  const SE2 ab = a * b;
  EXPECT_LT((ab.matrix() - a.matrix() * b.matrix()).norm(), 1e-12);
  const SE2 id = a * a.inverse();
  EXPECT_NEAR(id.x, 0, 1e-12);
  EXPECT_NEAR(id.y, 0, 1e-12);
  EXPECT_NEAR(id.theta, 0, 1e-12);
  const SE2 back = SE2::from_isometry3d(ab.to_isometry3d());
  EXPECT_NEAR(back.theta, ab.theta, 1e-12);
  EXPECT_NEAR(normalize_angle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(normalize_angle(-M_PI), M_PI, 1e-12);
  const SE2 e = se2_exp(se2_log(ab));
  EXPECT_NEAR(e.x, ab.x, 1e-12);
  EXPECT_NEAR(e.y, ab.y, 1e-12);
}

#include "rpk/core/umeyama.hpp"

TEST(Umeyama, RecoversKnownSimilarityAndRejectsDegenerate) {
  const Isometry3d T = test::random_transform(2.0, 3.0, 21);
  std::vector<Eigen::Vector3d> src, dst;
  const auto cloud = test::random_cloud(50, 1.0f, 4);
  for (const auto& p : cloud.positions) {
    src.push_back(p.cast<double>());
    dst.push_back(2.5 * (T.linear() * p.cast<double>()) + T.translation());
  }
  auto rigid = umeyama(src, dst, true);
  ASSERT_TRUE(rigid);
  EXPECT_NEAR(rigid->scale, 2.5, 1e-9);
  EXPECT_LT((rigid->rotation - T.linear()).norm(), 1e-9);
  EXPECT_LT((rigid->translation - T.translation()).norm(), 1e-9);
  std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  EXPECT_FALSE(umeyama(line, line));
  std::vector<Eigen::Vector2d> a = {{0, 0}, {1, 0}, {0, 2}}, b;
  const SE2 P{0.4, -1.0, 0.8};
  for (auto& p : a) b.push_back(P * p);
  auto t2 = umeyama(a, b);
  ASSERT_TRUE(t2);
  EXPECT_NEAR(std::atan2(t2->rotation(1, 0), t2->rotation(0, 0)), 0.8, 1e-9);
}
