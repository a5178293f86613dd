// VoxelHashMap: keys, per-voxel caps, 27-neighbourhood, nearest within a radius vs brute force,
// removal by distance, deterministic iteration, bad settings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/search/voxel_hash_map.hpp"

namespace rpk {
namespace {

std::vector<Eigen::Vector3f> random_points(std::size_t n, std::uint64_t seed, float half) {
  Rng rng(seed);
  std::vector<Eigen::Vector3f> pts(n);
  for (auto& p : pts) p = Eigen::Vector3f(float(rng.uniform(-half, half)), float(rng.uniform(-half, half)), float(rng.uniform(-half, half)));
  return pts;
}

TEST(VoxelHashMap, KeysUseFloorDivision) {
  VoxelHashMap map({.voxel_size = 0.5f});
  EXPECT_EQ(map.key_of({0.1f, 0.6f, -0.1f}), VoxelKey(0, 1, -1));
  EXPECT_EQ(map.key_of({-0.5f, 1.0f, 2.49f}), VoxelKey(-1, 2, 4));
}

TEST(VoxelHashMap, CapsPointsPerVoxelAndCounts) {
  VoxelHashMap map({.voxel_size = 1.0f, .max_points_per_voxel = 3});
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 5; ++i) pts.emplace_back(0.1f * float(i), 0.5f, 0.5f);  // all in voxel (0,0,0)
  pts.emplace_back(1.5f, 0.5f, 0.5f);
  pts.emplace_back(std::nanf(""), 0.0f, 0.0f);
  EXPECT_EQ(map.insert(pts), 4u);
  EXPECT_EQ(map.num_voxels(), 2u);
  EXPECT_EQ(map.num_points(), 4u);
  const auto v = map.voxel_points(VoxelKey(0, 0, 0));
  ASSERT_EQ(v.size(), 3u);
  EXPECT_FLOAT_EQ(v[2].x(), 0.2f);  // insertion order, the first three kept
  EXPECT_TRUE(map.voxel_points(VoxelKey(5, 5, 5)).empty());
}

TEST(VoxelHashMap, NearestMatchesBruteForce) {
  const auto pts = random_points(3000, 7, 2.0f);
  VoxelHashMap map({.voxel_size = 0.3f, .max_points_per_voxel = 1000});
  ASSERT_EQ(map.insert(pts), pts.size());
  const auto queries = random_points(200, 8, 2.2f);
  for (const auto& q : queries) {
    for (float r : {0.1f, 0.3f, 0.7f}) {
      float best = r * r;
      bool found = false;
      for (const auto& p : pts) {
        const float d = (p - q).squaredNorm();
        if (d <= best) {
          best = d;
          found = true;
        }
      }
      const auto got = map.nearest(q, r);
      ASSERT_EQ(got.found, found) << r;
      if (found) {
        EXPECT_FLOAT_EQ(got.squared_distance, best);
      }
    }
  }
}

TEST(VoxelHashMap, Neighborhood27HoldsEveryPointWithinOneVoxel) {
  const auto pts = random_points(2000, 9, 1.0f);
  VoxelHashMap map({.voxel_size = 0.25f, .max_points_per_voxel = 1000});
  map.insert(pts);
  const Eigen::Vector3f q(0.1f, -0.2f, 0.3f);
  const auto hood = map.neighborhood27(q);
  std::size_t within = 0;
  for (const auto& p : pts) within += (p - q).cwiseAbs().maxCoeff() < 0.25f ? 1 : 0;
  std::size_t hood_within = 0;
  for (const auto& p : hood) hood_within += (p - q).cwiseAbs().maxCoeff() < 0.25f ? 1 : 0;
  EXPECT_EQ(hood_within, within);
  EXPECT_GE(hood.size(), within);
  EXPECT_LT(hood.size(), pts.size() / 4);
}

TEST(VoxelHashMap, RemoveFarFromDropsDistantVoxels) {
  VoxelHashMap map({.voxel_size = 1.0f, .max_points_per_voxel = 5});
  map.insert({{0.5f, 0.5f, 0.5f}, {10.5f, 0.5f, 0.5f}, {0.5f, 3.5f, 0.5f}, {10.2f, 0.2f, 0.2f}});
  EXPECT_EQ(map.remove_far_from(Eigen::Vector3f::Zero(), 5.0f), 1u);
  EXPECT_EQ(map.num_voxels(), 2u);
  EXPECT_EQ(map.num_points(), 2u);
  EXPECT_FALSE(map.nearest({10.5f, 0.5f, 0.5f}, 1.0f).found);
}

TEST(VoxelHashMap, IterationIsSortedAndDeterministic) {
  const auto pts = random_points(500, 10, 3.0f);
  VoxelHashMap a({.voxel_size = 0.7f});
  VoxelHashMap b({.voxel_size = 0.7f});
  a.insert(pts);
  b.insert(pts);
  const auto ka = a.keys();
  EXPECT_EQ(ka.size(), a.num_voxels());
  for (std::size_t i = 1; i < ka.size(); ++i)
    EXPECT_TRUE(std::lexicographical_compare(ka[i - 1].data(), ka[i - 1].data() + 3, ka[i].data(), ka[i].data() + 3));
  EXPECT_EQ(a.points(), b.points());
  std::size_t visited = 0;
  a.for_each_voxel([&](const VoxelKey& k, const std::vector<Eigen::Vector3f>& v) {
    EXPECT_EQ(k, ka[visited]);
    for (const auto& p : v) EXPECT_EQ(a.key_of(p), k);
    ++visited;
  });
  EXPECT_EQ(visited, ka.size());
  VoxelHashMap c = a;
  c.clear();
  EXPECT_TRUE(c.empty());
  EXPECT_EQ(a.num_points(), pts.size());  // the copy was cleared, not the original
}

TEST(VoxelHashMap, HugeRadiusAndFarCoordinatesAreSafe) {
  VoxelHashMap map({.voxel_size = 0.01f});
  map.insert({{0.0f, 0.0f, 0.0f}, {3.0f, 4.0f, 0.0f}, {1e30f, 0.0f, 0.0f}});
  EXPECT_EQ(map.num_voxels(), 3u);
  const auto near = map.nearest({3.0f, 4.1f, 0.0f}, 1e6f);  // far more cells than voxels: scans the voxels
  ASSERT_TRUE(near.found);
  EXPECT_NEAR(near.squared_distance, 0.01f, 1e-5f);
  EXPECT_FALSE(map.nearest({100.0f, 0.0f, 0.0f}, 1.0f).found);
}

TEST(VoxelHashMap, RejectsBadSettings) {
  EXPECT_THROW(VoxelHashMap({.voxel_size = 0.0f}), InvalidArgument);
  EXPECT_THROW(VoxelHashMap({.voxel_size = -1.0f}), InvalidArgument);
  EXPECT_THROW(VoxelHashMap({.voxel_size = 1.0f, .max_points_per_voxel = 0}), InvalidArgument);
}

}  // namespace
}  // namespace rpk
