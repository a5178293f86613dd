#pragma once
// Indices of the finite points of a registration input. Organized clouds (depth images) may hold NaN
// for missing pixels; an unorganized cloud with a non-finite point is a caller error, named here.
#include <string>
#include <vector>

#include "rpk/core/error.hpp"
#include "rpk/core/point_cloud.hpp"

namespace rpk::registration_internal {

/// `what` names the input in messages, e.g. "icp: the source cloud" / "registration target: the target cloud".
inline std::vector<std::size_t> finite_point_indices(const PointCloud& cloud, const std::string& what) {
  if (cloud.empty()) throw InvalidArgument(what + " is empty");
  cloud.check_consistent();
  const bool organized = cloud.is_organized();
  std::vector<std::size_t> keep;
  keep.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.positions[i].allFinite()) keep.push_back(i);
    else if (!organized)
      throw InvalidArgument(what + ": point " + std::to_string(i) +
                            " has a non-finite position (unorganized clouds must be finite; use remove_non_finite())");
  }
  if (keep.empty()) throw InvalidArgument(what + " has no finite point");
  return keep;
}

}  // namespace rpk::registration_internal
