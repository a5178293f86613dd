// FPFH: hand-computed pair features, histogram normalization, invariance to rigid motion, determinism,
// descriptor matching of a moved copy, and bad input.
#include <cmath>

#include <gtest/gtest.h>

#include "registration/registration_scenes.hpp"
#include "rpk/core/error.hpp"
#include "rpk/features/fpfh.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "testing/scenes.hpp"

namespace {
constexpr float kPi = 3.14159265358979323846f;

rpk::PointCloud blob(std::size_t n = 3000) {
  return rpk::test::bumpy_blob_view(n, Eigen::Vector3d(1, 0, 0), 0.3, 0.0, 21);
}
}  // namespace

TEST(Fpfh, PairFeaturesMatchHandComputedValues) {
  Eigen::Vector4f f;
  ASSERT_TRUE(rpk::point_pair_features({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 0, 1}, f));
  EXPECT_NEAR(f[0], 0.0f, 1e-6f);  // theta
  EXPECT_NEAR(f[1], 0.0f, 1e-6f);  // alpha
  EXPECT_NEAR(f[2], 0.0f, 1e-6f);  // phi
  EXPECT_NEAR(f[3], 1.0f, 1e-6f);  // distance
  // Second normal tilted 45 deg toward the line: it becomes the source (smaller angle to the line).
  const float a = std::sqrt(0.5f);
  ASSERT_TRUE(rpk::point_pair_features({0, 0, 0}, {0, 0, 1}, {2, 0, 0}, {a, 0, a}, f));
  EXPECT_NEAR(f[0], kPi / 4, 1e-6f);
  EXPECT_NEAR(f[1], 0.0f, 1e-6f);
  EXPECT_NEAR(f[2], -a, 1e-6f);
  EXPECT_NEAR(f[3], 2.0f, 1e-6f);
  EXPECT_FALSE(rpk::point_pair_features({0, 0, 0}, {0, 0, 1}, {0, 0, 0}, {0, 0, 1}, f));  // coincident
}

TEST(Fpfh, BlocksAreNormalizedAndInvariantToRigidMotion) {
  const auto cloud = blob();
  rpk::FpfhSettings s;
  s.radius = 0.2f;
  s.max_neighbors = 400;  // no truncation, so neighbourhoods are exactly the radius balls
  const auto a = rpk::compute_fpfh(cloud, s);
  ASSERT_EQ(a.descriptors.size(), cloud.size());
  EXPECT_EQ(a.num_empty, 0u);
  for (int block = 0; block < 3; ++block) {
    double sum = 0.0;
    for (int c = 0; c < 11; ++c) sum += a.descriptors[7][std::size_t(block * 11 + c)];
    EXPECT_NEAR(sum, 200.0, 1e-3);
  }
  const auto T = rpk::test::random_transform(2.5, 3.0, 17);
  const auto b = rpk::compute_fpfh(rpk::transformed(cloud, T), s);
  std::size_t close = 0;
  double worst_median = 0.0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    double l1 = 0.0;
    for (std::size_t c = 0; c < 33; ++c) l1 += std::abs(a.descriptors[i][c] - b.descriptors[i][c]);
    if (l1 < 0.5) ++close;  // of a total mass of 600
    worst_median = std::max(worst_median, l1);
  }
  // Points exactly on a radius boundary may flip in or out under float rounding; nearly all are identical.
  EXPECT_GT(double(close) / double(cloud.size()), 0.99) << "worst L1 " << worst_median;
}

TEST(Fpfh, DeterministicForAnyThreadCount) {
  const auto cloud = blob(1500);
  rpk::FpfhSettings s;
  s.radius = 0.25f;
  s.num_threads = 1;
  const auto a = rpk::compute_fpfh(cloud, s);
  s.num_threads = 2;
  const auto b = rpk::compute_fpfh(cloud, s);
  EXPECT_EQ(a.descriptors, b.descriptors);
}

TEST(Fpfh, DistinguishesDifferentLocalShapes) {
  // A flat patch and a sphere of radius 0.3 give clearly different theta histograms.
  auto plane = rpk::test::plane_cloud(2000, 1.0f, 3);
  auto sphere = rpk::test::sphere_cloud(2000, 0.3f, 4);
  rpk::FpfhSettings s;
  s.radius = 0.15f;
  const auto fp = rpk::compute_fpfh(plane, s).descriptors[0];
  const auto fs = rpk::compute_fpfh(sphere, s).descriptors[0];
  double l1 = 0.0;
  for (std::size_t c = 0; c < 33; ++c) l1 += std::abs(fp[c] - fs[c]);
  EXPECT_GT(l1, 50.0);
  // On a plane every pair has alpha = phi = theta = 0: all mass in the middle bins of each block.
  EXPECT_NEAR(fp[5], 200.0f, 1e-3f);
  EXPECT_NEAR(fp[11 + 5], 200.0f, 1e-3f);
  EXPECT_NEAR(fp[22 + 5], 200.0f, 1e-3f);
}

TEST(Fpfh, BadInputThrows) {
  rpk::PointCloud empty;
  EXPECT_THROW(rpk::compute_fpfh(empty), rpk::InvalidArgument);
  rpk::PointCloud bare(blob(100).positions);
  try {
    rpk::compute_fpfh(bare);
    ADD_FAILURE() << "expected InvalidArgument";
  } catch (const rpk::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("normals"), std::string::npos);
  }
  rpk::FpfhSettings bad;
  bad.radius = 0.0f;
  EXPECT_THROW(rpk::compute_fpfh(blob(100), bad), rpk::InvalidArgument);
}
