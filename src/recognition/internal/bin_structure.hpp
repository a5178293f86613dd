#pragma once
// Bin structure removal shared by the vector-pair detector (thesis seed 003, chapter 2) and the PPF
// baseline: up to max_planes RANSAC planes, each split into connected inlier regions; regions larger
// than min_extent (floor, walls, rims) are removed, smaller ones (a part's planar face, or several
// coplanar parts side by side) are kept.
#include <cstddef>
#include <cstdint>
#include <vector>
#include "rpk/core/point_cloud.hpp"

namespace rpk::recognition::internal {

struct BinStructureSettings {
  float plane_distance = 0.001f;  ///< [scene unit] plane inlier gate
  double min_fraction = 0.02;     ///< a best plane with fewer inliers (share of the scene) ends the search
  double min_extent = 0.1;        ///< [scene unit] regions whose bounding-box diagonal exceeds this are removed
  float connect_gap = 0.003f;     ///< [scene unit] inliers closer than this belong to one region
  int max_planes = 8;             ///< RANSAC planes examined
  int ransac_iterations = 200;    ///< plane hypotheses per plane
  std::uint64_t seed = 1;
};

struct BinStructureResult {
  std::vector<std::size_t> keep;  ///< indices of the points off the bin structure, ascending
  std::size_t removed = 0;        ///< points removed
};

/// Scenes with fewer than 10 points are returned whole.
BinStructureResult remove_bin_structure(const PointCloud& scene, const BinStructureSettings& settings);

}  // namespace rpk::recognition::internal
