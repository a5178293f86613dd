#pragma once
// Random (seeded) and uniform (every k-th point) subsampling. Both skip non-finite points and keep the
// surviving points in input order.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "rpk/core/point_cloud.hpp"

namespace rpk {

struct SubsampleResult {
  PointCloud cloud;
  std::vector<std::size_t> kept_indices;  ///< input index of each output point, ascending
  std::size_t num_input = 0;
  std::size_t num_non_finite = 0;  ///< NaN / Inf input points, skipped
};

struct RandomSubsampleSettings {
  std::size_t count = 0;   ///< points to keep; used when > 0 (all finite points if there are fewer)
  double fraction = 0.0;   ///< used when count == 0: share of the finite points to keep, in (0, 1]
  std::uint64_t seed = 42;
};

/// Uniformly random subset without replacement. Throws InvalidArgument if neither count nor a fraction in (0, 1] is given.
SubsampleResult random_subsample(const PointCloud& cloud, const RandomSubsampleSettings& settings);

struct UniformSubsampleSettings {
  std::size_t every = 2;  ///< keep finite points 0, every, 2 * every, ... (counted over finite points), >= 1
};

/// Every k-th finite point. Throws InvalidArgument if every == 0.
SubsampleResult uniform_subsample(const PointCloud& cloud, const UniformSubsampleSettings& settings = {});

}  // namespace rpk
