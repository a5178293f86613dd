// Filters: voxel grid against a brute-force implementation, subsampling, crop box (axis-aligned and
// posed), statistical and radius outlier removal finding planted outliers, bad settings, NaN and empty input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <set>

#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/features/crop.hpp"
#include "rpk/features/outlier_removal.hpp"
#include "rpk/features/subsample.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "testing/scenes.hpp"

namespace rpk {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

PointCloud attributed_cloud(std::size_t n, std::uint64_t seed) {
  PointCloud c = test::random_cloud(n, 1.0f, seed);
  Rng rng(seed + 1);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f nrm(float(rng.normal()), float(rng.normal()), float(rng.normal()) + 3.0f);
    c.normals.push_back(nrm.normalized());
    c.colors.emplace_back(float(rng.uniform()), float(rng.uniform()), float(rng.uniform()));
    c.labels.push_back(std::int32_t(rng.uniform_int(0, 2)));
    c.intensities.push_back(float(rng.uniform(0, 100)));
  }
  c.scalar_fields["confidence"].resize(n);
  for (auto& v : c.scalar_fields["confidence"]) v = float(rng.uniform());
  return c;
}

using Key = std::array<std::int64_t, 3>;

std::map<Key, std::vector<std::size_t>> brute_force_voxels(const PointCloud& c, float voxel) {
  std::map<Key, std::vector<std::size_t>> voxels;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto& p = c.positions[i];
    if (!p.allFinite()) continue;
    voxels[{std::int64_t(std::floor(double(p.x()) / voxel)), std::int64_t(std::floor(double(p.y()) / voxel)),
            std::int64_t(std::floor(double(p.z()) / voxel))}]
        .push_back(i);
  }
  return voxels;
}

TEST(VoxelDownsample, CentroidMatchesBruteForce) {
  PointCloud c = attributed_cloud(20000, 3);
  c.positions[5] = Eigen::Vector3f(kNaN, 0, 0);
  const float voxel = 0.2f;
  const auto want = brute_force_voxels(c, voxel);
  const auto got = voxel_downsample(c, {.voxel_size = voxel, .num_threads = 2});
  EXPECT_EQ(got.num_input, c.size());
  EXPECT_EQ(got.num_non_finite, 1u);
  ASSERT_EQ(got.num_voxels, want.size());
  ASSERT_EQ(got.cloud.size(), want.size());
  ASSERT_TRUE(got.cloud.has_normals() && got.cloud.has_colors() && got.cloud.has_labels() && got.cloud.has_intensities());
  ASSERT_TRUE(got.cloud.has_scalar_field("confidence"));
  EXPECT_TRUE(got.kept_indices.empty());
  std::size_t r = 0;
  for (const auto& [key, idx] : want) {  // std::map order = ascending (x, y, z), the documented output order
    Eigen::Vector3d pos = Eigen::Vector3d::Zero(), nrm = Eigen::Vector3d::Zero(), col = Eigen::Vector3d::Zero();
    double conf = 0;
    std::map<std::int32_t, int> votes;
    for (std::size_t i : idx) {
      pos += c.positions[i].cast<double>();
      nrm += c.normals[i].cast<double>();
      col += c.colors[i].cast<double>();
      conf += c.scalar_fields.at("confidence")[i];
      ++votes[c.labels[i]];
    }
    pos /= double(idx.size());
    col /= double(idx.size());
    nrm.normalize();
    std::int32_t majority = votes.begin()->first;
    for (const auto& [label, count] : votes)
      if (count > votes[majority]) majority = label;
    EXPECT_LT((got.cloud.positions[r].cast<double>() - pos).norm(), 1e-6) << r;
    EXPECT_LT((got.cloud.normals[r].cast<double>() - nrm).norm(), 1e-5) << r;
    EXPECT_LT((got.cloud.colors[r].cast<double>() - col).norm(), 1e-6) << r;
    EXPECT_NEAR(got.cloud.scalar_fields.at("confidence")[r], conf / double(idx.size()), 1e-6);
    EXPECT_EQ(got.cloud.labels[r], majority) << r;
    ++r;
  }
}

TEST(VoxelDownsample, NearestToCentroidKeepsRealPoints) {
  const PointCloud c = attributed_cloud(5000, 4);
  const float voxel = 0.3f;
  const auto want = brute_force_voxels(c, voxel);
  const auto got = voxel_downsample(c, {.voxel_size = voxel, .mode = VoxelDownsampleMode::nearest_to_centroid});
  ASSERT_EQ(got.kept_indices.size(), want.size());
  std::size_t r = 0;
  for (const auto& [key, idx] : want) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (std::size_t i : idx) centroid += c.positions[i].cast<double>();
    centroid /= double(idx.size());
    std::size_t best = idx[0];
    for (std::size_t i : idx)
      if ((c.positions[i].cast<double>() - centroid).squaredNorm() < (c.positions[best].cast<double>() - centroid).squaredNorm()) best = i;
    EXPECT_EQ(got.kept_indices[r], best);
    EXPECT_EQ(got.cloud.positions[r], c.positions[best]);
    EXPECT_EQ(got.cloud.colors[r], c.colors[best]);
    EXPECT_EQ(got.cloud.labels[r], c.labels[best]);
    ++r;
  }
}

TEST(VoxelDownsample, DeterministicAcrossThreadCountsAndHandlesEdgeCases) {
  const PointCloud c = attributed_cloud(30000, 5);
  const auto a = voxel_downsample(c, {.voxel_size = 0.05f, .num_threads = 1});
  const auto b = voxel_downsample(c, {.voxel_size = 0.05f, .num_threads = 2});
  EXPECT_EQ(a.cloud.positions, b.cloud.positions);
  EXPECT_EQ(a.cloud.labels, b.cloud.labels);
  EXPECT_EQ(voxel_downsample(PointCloud{}, {}).cloud.size(), 0u);
  PointCloud all_nan({Eigen::Vector3f::Constant(kNaN), Eigen::Vector3f::Constant(kNaN)});
  const auto r = voxel_downsample(all_nan, {});
  EXPECT_EQ(r.num_non_finite, 2u);
  EXPECT_EQ(r.cloud.size(), 0u);
  // The grid is anchored at the origin: a large voxel splits [-1, 1]^3 into its 8 octants.
  EXPECT_EQ(voxel_downsample(c, {.voxel_size = 10.0f}).num_voxels, 8u);
  EXPECT_THROW(voxel_downsample(c, {.voxel_size = 0.0f}), InvalidArgument);
  EXPECT_THROW(voxel_downsample(c, {.voxel_size = -0.1f}), InvalidArgument);
  EXPECT_THROW(voxel_downsample(c, {.voxel_size = 1e-7f}), InvalidArgument);  // 2 m / 1e-7 m > 2^21 voxels
}

// Both ways of grouping points into voxels (a direct table for buckets with a small key range, hashing
// for sparse clouds with wide keys), with and without attributes, against the brute-force grouping.
TEST(VoxelDownsample, DenseAndSparseKeyRangesMatchBruteForce) {
  for (const float voxel : {0.1f, 2e-5f}) {  // 20 voxels per axis (direct table) / 1e5 per axis (hashing)
    PointCloud c = attributed_cloud(6000, 8);
    for (std::size_t i = 0; i < 2000; ++i) c.positions[i + 3000] = c.positions[i] + Eigen::Vector3f::Constant(voxel * 0.01f);
    const auto want = brute_force_voxels(c, voxel);
    const PointCloud bare(c.positions);
    for (const PointCloud* input : std::array<const PointCloud*, 2>{&c, &bare}) {
      const auto got = voxel_downsample(*input, {.voxel_size = voxel, .num_threads = 2});
      ASSERT_EQ(got.cloud.size(), want.size()) << voxel;
      EXPECT_EQ(got.cloud.has_normals(), input == &c);
      std::size_t r = 0;
      for (const auto& [key, idx] : want) {
        Eigen::Vector3d pos = Eigen::Vector3d::Zero();
        for (std::size_t i : idx) pos += c.positions[i].cast<double>();
        pos /= double(idx.size());
        ASSERT_LT((got.cloud.positions[r].cast<double>() - pos).norm(), 1e-6) << voxel << " voxel " << r;
        ++r;
      }
      const auto nearest = voxel_downsample(*input, {.voxel_size = voxel, .mode = VoxelDownsampleMode::nearest_to_centroid});
      ASSERT_EQ(nearest.kept_indices.size(), want.size());
      r = 0;
      for (const auto& [key, idx] : want) EXPECT_NE(std::find(idx.begin(), idx.end(), nearest.kept_indices[r++]), idx.end());
    }
  }
}

TEST(Subsample, RandomIsSeededWithoutReplacementAndSkipsNaN) {
  PointCloud c = test::random_cloud(1000, 1.0f, 6);
  c.positions[10] = Eigen::Vector3f::Constant(kNaN);
  const auto a = random_subsample(c, {.count = 100, .seed = 1});
  const auto b = random_subsample(c, {.count = 100, .seed = 1});
  const auto d = random_subsample(c, {.count = 100, .seed = 2});
  EXPECT_EQ(a.kept_indices, b.kept_indices);
  EXPECT_NE(a.kept_indices, d.kept_indices);
  ASSERT_EQ(a.cloud.size(), 100u);
  EXPECT_EQ(a.num_non_finite, 1u);
  const std::set<std::size_t> unique(a.kept_indices.begin(), a.kept_indices.end());
  EXPECT_EQ(unique.size(), 100u);
  EXPECT_FALSE(unique.count(10));
  EXPECT_TRUE(std::is_sorted(a.kept_indices.begin(), a.kept_indices.end()));
  for (std::size_t j = 0; j < a.cloud.size(); ++j) EXPECT_EQ(a.cloud.positions[j], c.positions[a.kept_indices[j]]);
  EXPECT_EQ(random_subsample(c, {.fraction = 0.25}).cloud.size(), 250u);  // round(0.25 * 999)
  EXPECT_EQ(random_subsample(c, {.count = 5000}).cloud.size(), 999u);
  EXPECT_THROW(random_subsample(c, {}), InvalidArgument);
  EXPECT_THROW(random_subsample(c, {.fraction = 1.5}), InvalidArgument);
}

TEST(Subsample, UniformKeepsEveryKth) {
  PointCloud c = test::random_cloud(10, 1.0f, 7);
  c.positions[1] = Eigen::Vector3f::Constant(kNaN);
  const auto r = uniform_subsample(c, {.every = 3});
  // Finite indices 0,2,3,...,9; every 3rd of them: 0, 4, 7.
  EXPECT_EQ(r.kept_indices, (std::vector<std::size_t>{0, 4, 7}));
  EXPECT_EQ(r.num_non_finite, 1u);
  EXPECT_EQ(uniform_subsample(c, {.every = 1}).cloud.size(), 9u);
  EXPECT_THROW(uniform_subsample(c, {.every = 0}), InvalidArgument);
}

TEST(CropBox, AxisAlignedAndPosedAgainstDirectTest) {
  PointCloud c = test::random_cloud(5000, 2.0f, 8);
  c.positions[0] = Eigen::Vector3f::Constant(kNaN);
  const auto r = crop_box(c, {.min = {-0.5f, -1.0f, 0.0f}, .max = {1.0f, 0.5f, 1.5f}});
  std::size_t expected = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto& p = c.positions[i];
    expected += p.allFinite() && p.x() >= -0.5f && p.x() <= 1.0f && p.y() >= -1.0f && p.y() <= 0.5f && p.z() >= 0.0f && p.z() <= 1.5f;
  }
  EXPECT_EQ(r.cloud.size(), expected);
  EXPECT_EQ(r.num_non_finite, 1u);
  const auto inv = crop_box(c, {.min = {-0.5f, -1.0f, 0.0f}, .max = {1.0f, 0.5f, 1.5f}, .invert = true});
  EXPECT_EQ(inv.cloud.size() + r.cloud.size(), c.size() - 1);

  // A box rotated 45 deg about z and moved: the unit cube in its own frame.
  Eigen::Isometry3d T_cloud_box = Eigen::Isometry3d::Identity();
  T_cloud_box.linear() = Eigen::AngleAxisd(std::numbers::pi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_cloud_box.translation() = Eigen::Vector3d(0.5, 0.2, -0.3);
  const auto posed = crop_box(c, {.min = Eigen::Vector3f::Constant(-0.5f), .max = Eigen::Vector3f::Constant(0.5f), .T_cloud_box = T_cloud_box});
  EXPECT_GT(posed.cloud.size(), 50u);
  std::set<std::size_t> kept(posed.kept_indices.begin(), posed.kept_indices.end());
  for (std::size_t i = 1; i < c.size(); ++i) {
    const Eigen::Vector3d q = T_cloud_box.inverse() * c.positions[i].cast<double>();
    const bool inside = q.cwiseAbs().maxCoeff() <= 0.5;
    if (std::abs(q.cwiseAbs().maxCoeff() - 0.5) > 1e-5) {
      EXPECT_EQ(kept.count(i) == 1, inside) << i;
    }
  }
  EXPECT_THROW(crop_box(c, {.min = {1, 0, 0}, .max = {0, 1, 1}}), InvalidArgument);
}

/// A dense plane patch plus isolated points well above it.
PointCloud plane_with_outliers(std::vector<std::size_t>& outliers) {
  PointCloud c = test::plane_cloud(5000, 1.0f, 9);
  Rng rng(10);
  for (int i = 0; i < 20; ++i) {
    outliers.push_back(c.size());
    c.positions.emplace_back(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), 0.3f + 0.1f * float(i));
    c.normals.emplace_back(0.0f, 0.0f, 1.0f);
  }
  return c;
}

TEST(OutlierRemoval, StatisticalFindsPlantedOutliers) {
  std::vector<std::size_t> outliers;
  PointCloud c = plane_with_outliers(outliers);
  c.positions.push_back(Eigen::Vector3f::Constant(kNaN));
  c.normals.emplace_back(0.0f, 0.0f, 1.0f);
  const auto r = remove_statistical_outliers(c, {.k = 10, .std_ratio = 2.0, .num_threads = 2});
  const std::set<std::size_t> kept(r.kept_indices.begin(), r.kept_indices.end());
  for (std::size_t o : outliers) EXPECT_FALSE(kept.count(o)) << o;
  EXPECT_EQ(r.num_non_finite, 1u);
  EXPECT_GE(r.num_removed, outliers.size());
  EXPECT_LT(r.num_removed, outliers.size() + 50);  // at most 1% of the plane
  EXPECT_EQ(r.cloud.size() + r.num_removed + r.num_non_finite, c.size());
  EXPECT_GT(r.threshold, r.mean_distance);
  const auto one = remove_statistical_outliers(c, {.k = 10, .std_ratio = 2.0, .num_threads = 1});
  EXPECT_EQ(one.kept_indices, r.kept_indices);
  EXPECT_THROW(remove_statistical_outliers(c, {.k = 0}), InvalidArgument);
  EXPECT_EQ(remove_statistical_outliers(PointCloud{}, {}).cloud.size(), 0u);
}

TEST(OutlierRemoval, RadiusFindsPlantedOutliers) {
  std::vector<std::size_t> outliers;
  const PointCloud c = plane_with_outliers(outliers);
  const auto r = remove_radius_outliers(c, {.radius = 0.1f, .min_neighbors = 3});
  EXPECT_EQ(r.num_removed, outliers.size());
  const std::set<std::size_t> kept(r.kept_indices.begin(), r.kept_indices.end());
  for (std::size_t o : outliers) EXPECT_FALSE(kept.count(o));
  // Two points 0.05 apart keep each other at min_neighbors = 1 but not at 2.
  const PointCloud pair({{0, 0, 0}, {0.05f, 0, 0}});
  EXPECT_EQ(remove_radius_outliers(pair, {.radius = 0.1f, .min_neighbors = 1}).cloud.size(), 2u);
  EXPECT_EQ(remove_radius_outliers(pair, {.radius = 0.1f, .min_neighbors = 2}).cloud.size(), 0u);
  EXPECT_EQ(remove_radius_outliers(pair, {.radius = 0.04f, .min_neighbors = 1}).cloud.size(), 0u);
  EXPECT_THROW(remove_radius_outliers(c, {.radius = 0.0f}), InvalidArgument);
  EXPECT_THROW(remove_radius_outliers(c, {.radius = 0.1f, .min_neighbors = 0}), InvalidArgument);
}

}  // namespace
}  // namespace rpk
