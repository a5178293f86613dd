#pragma once
// A trajectory: time-stamped poses T_world_body, sorted by time. Used by every system that moves
// (RGB-D odometry, 2D laser odometry, SLAM) and by rpk::eval.
#include <optional>
#include <vector>

#include "rpk/core/transforms.hpp"

namespace rpk {

struct StampedPose {
  double timestamp = 0.0;  ///< [s]
  Isometry3d pose = Isometry3d::Identity();  ///< T_world_body
};

using Trajectory = std::vector<StampedPose>;

/// Index of the pose whose timestamp is closest to t, if it lies within max_dt [s]. Binary search;
/// the trajectory must be sorted by time.
std::optional<std::size_t> closest_pose_index(const Trajectory& trajectory, double t, double max_dt);

/// Pairs (i, j) of poses of a and b matched by nearest timestamp within max_dt (as TUM's associate.py,
/// greedily by increasing time difference, each pose used at most once), sorted by a's time.
std::vector<std::pair<std::size_t, std::size_t>> associate_by_time(const Trajectory& a, const Trajectory& b,
                                                                   double max_dt = 0.02);

}  // namespace rpk
