#pragma once
// Outlier removal. Statistical: drop points whose mean distance to their k nearest neighbours exceeds
// mean + std_ratio * std over the cloud (Rusu et al., "Towards 3D point cloud based object maps for
// household environments", RAS 2008). Radius: drop points with fewer than min_neighbors others within radius.
#include <cstddef>
#include <vector>

#include "rpk/core/point_cloud.hpp"

namespace rpk {

struct OutlierRemovalResult {
  PointCloud cloud;                       ///< the inliers
  std::vector<std::size_t> kept_indices;  ///< input index of each inlier, ascending
  std::size_t num_input = 0;
  std::size_t num_removed = 0;     ///< outliers (finite points that failed the test)
  std::size_t num_non_finite = 0;  ///< NaN / Inf input points, dropped too
  double mean_distance = 0.0;      ///< statistical: mean of the per-point mean k-NN distances [m]
  double std_distance = 0.0;       ///< statistical: their standard deviation [m]
  double threshold = 0.0;          ///< statistical: mean + std_ratio * std [m]; radius: the radius
};

struct StatisticalOutlierSettings {
  int k = 20;              ///< neighbours (not counting the point itself), >= 1
  double std_ratio = 2.0;  ///< threshold in standard deviations, >= 0
  int num_threads = 0;     ///< 0 = all
};

OutlierRemovalResult remove_statistical_outliers(const PointCloud& cloud, const StatisticalOutlierSettings& settings = {});

struct RadiusOutlierSettings {
  float radius = 0.05f;   ///< [m], > 0
  int min_neighbors = 4;  ///< other points required within radius, >= 1
  int num_threads = 0;    ///< 0 = all
};

OutlierRemovalResult remove_radius_outliers(const PointCloud& cloud, const RadiusOutlierSettings& settings = {});

}  // namespace rpk
