// Statistical outlier removal (Rusu et al., RAS 2008: per-point mean k-NN distance against the global
// mean + std_ratio * std) and radius outlier removal (fewer than min_neighbors other points within radius).
#include "rpk/features/outlier_removal.hpp"

#include <cmath>
#include <string>

#include "rpk/core/error.hpp"
#include "rpk/core/parallel.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk {
namespace {

constexpr std::size_t kGrain = 2048;

/// Neighbour count in `nb` excluding the query point itself (index i).
std::size_t others(const Neighbor* nb, std::size_t count, std::size_t i) {
  std::size_t c = 0;
  for (std::size_t j = 0; j < count; ++j) c += nb[j].index != i ? 1 : 0;
  return c;
}

}  // namespace

OutlierRemovalResult remove_statistical_outliers(const PointCloud& cloud, const StatisticalOutlierSettings& s) {
  if (s.k < 1) throw InvalidArgument("StatisticalOutlierSettings.k must be >= 1, got " + std::to_string(s.k));
  if (!(s.std_ratio >= 0.0)) throw InvalidArgument("StatisticalOutlierSettings.std_ratio must be >= 0");
  cloud.check_consistent();
  OutlierRemovalResult result;
  const std::size_t n = cloud.size();
  result.num_input = n;
  if (n == 0) return result;
  const KdTree tree(cloud.positions, {.leaf_size = 16, .num_threads = s.num_threads});
  const std::size_t k = std::size_t(s.k);
  // Mean distance to the k nearest other points; NaN for non-finite points or when no neighbour exists.
  std::vector<double> mean_distance(n, std::nan(""));
  const std::vector<std::uint32_t> order = tree.spatial_order();  // finite points, cache-friendly order
  parallel_for(
      order.size(),
      [&](std::size_t b, std::size_t e) {
        std::vector<Neighbor> scratch(k + 1);
        for (std::size_t o = b; o < e; ++o) {
          const std::size_t i = order[o];
          const std::size_t count = tree.knn(cloud.positions[i], k + 1, scratch.data());
          double sum = 0.0;
          std::size_t used = 0;
          for (std::size_t j = 0; j < count && used < k; ++j) {
            if (scratch[j].index == i) continue;
            sum += std::sqrt(double(scratch[j].squared_distance));
            ++used;
          }
          if (used > 0) mean_distance[i] = sum / double(used);
        }
      },
      {s.num_threads, kGrain});
  // Global statistics in a fixed (index) order: identical for any thread count.
  double sum = 0.0, sum_sq = 0.0;
  std::size_t valid = 0;
  for (double d : mean_distance) {
    if (std::isnan(d)) continue;
    sum += d;
    ++valid;
  }
  const double mean = valid > 0 ? sum / double(valid) : 0.0;
  for (double d : mean_distance)
    if (!std::isnan(d)) sum_sq += (d - mean) * (d - mean);
  const double stddev = valid > 1 ? std::sqrt(sum_sq / double(valid - 1)) : 0.0;
  result.mean_distance = mean;
  result.std_distance = stddev;
  result.threshold = mean + s.std_ratio * stddev;
  for (std::size_t i = 0; i < n; ++i) {
    if (!cloud.positions[i].allFinite()) {
      ++result.num_non_finite;
      continue;
    }
    // A lone finite point (no neighbour at all) is an outlier.
    if (!std::isnan(mean_distance[i]) && mean_distance[i] <= result.threshold) result.kept_indices.push_back(i);
    else ++result.num_removed;
  }
  result.cloud = select(cloud, result.kept_indices);
  return result;
}

OutlierRemovalResult remove_radius_outliers(const PointCloud& cloud, const RadiusOutlierSettings& s) {
  if (!(s.radius > 0.0f) || !std::isfinite(s.radius))
    throw InvalidArgument("RadiusOutlierSettings.radius must be a positive number of metres, got " + std::to_string(s.radius));
  if (s.min_neighbors < 1) throw InvalidArgument("RadiusOutlierSettings.min_neighbors must be >= 1, got " + std::to_string(s.min_neighbors));
  cloud.check_consistent();
  OutlierRemovalResult result;
  const std::size_t n = cloud.size();
  result.num_input = n;
  result.threshold = s.radius;
  if (n == 0) return result;
  const KdTree tree(cloud.positions, {.leaf_size = 16, .num_threads = s.num_threads});
  // Only min_neighbors + 1 neighbours (the point itself may be one) are needed to decide.
  const std::size_t cap = std::size_t(s.min_neighbors) + 1;
  std::vector<char> keep(n, 0);
  const std::vector<std::uint32_t> order = tree.spatial_order();  // finite points, cache-friendly order
  parallel_for(
      order.size(),
      [&](std::size_t b, std::size_t e) {
        std::vector<Neighbor> scratch(cap);
        for (std::size_t o = b; o < e; ++o) {
          const std::size_t i = order[o];
          const std::size_t count = tree.hybrid(cloud.positions[i], s.radius, cap, scratch.data());
          keep[i] = others(scratch.data(), count, i) >= std::size_t(s.min_neighbors) ? 1 : 0;
        }
      },
      {s.num_threads, kGrain});
  for (std::size_t i = 0; i < n; ++i) {
    if (!cloud.positions[i].allFinite()) ++result.num_non_finite;
    else if (keep[i]) result.kept_indices.push_back(i);
    else ++result.num_removed;
  }
  result.cloud = select(cloud, result.kept_indices);
  return result;
}

}  // namespace rpk
