#pragma once
// Relation-based error of an estimated trajectory (Kuemmerle et al. 2009, "On measuring the accuracy of
// SLAM algorithms", Auton. Robots 27:397-407): for each ground-truth relation delta*_ij between the
// poses at t_i and t_j, the estimate's relation is delta_hat = x(t_i)^-1 * x(t_j) and the error is
// eps = delta_hat (-) delta* = delta*^-1 * delta_hat; translational |eps_t| [m] and rotational
// angle(eps_R) [deg] are averaged over all relations (Eq. 1-2), also as squared errors.
#include <cstddef>
#include <vector>

#include "rpk/core/trajectory.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/eval/trajectory_metrics.hpp"  // ErrorStatistics

namespace rpk {

/// One ground-truth relation: T_t1_t2, the pose at t2 in the body frame at t1.
struct PoseRelation {
  double t1 = 0.0;  ///< [s]
  double t2 = 0.0;  ///< [s]
  Isometry3d T_t1_t2 = Isometry3d::Identity();
};

struct RelationErrorSettings {
  double max_time_difference = 0.01;  ///< [s] a pose is found at t if one lies within this of t
  bool planar = false;                ///< project poses and relations to SE(2) (x, y, yaw) first
};

struct RelationErrorEntry {
  std::size_t relation = 0;        ///< index into the relation list
  double translation_error = 0.0;  ///< [m]
  double rotation_error = 0.0;     ///< [deg]
};

struct RelationErrorResult {
  std::size_t used = 0;     ///< relations with both poses found
  std::size_t missing = 0;  ///< relations where a pose at t1 or t2 was not found
  ErrorStatistics translation;          ///< [m]
  ErrorStatistics rotation;             ///< [deg]
  ErrorStatistics translation_squared;  ///< [m^2]
  ErrorStatistics rotation_squared;     ///< [deg^2]
  std::vector<RelationErrorEntry> entries;  ///< per used relation, in relation order
};

/// Relation errors of `estimate` against `relations`. Poses are looked up by nearest timestamp (an
/// unsorted trajectory is sorted first). Throws InvalidArgument on a negative tolerance.
RelationErrorResult relation_error(const Trajectory& estimate, const std::vector<PoseRelation>& relations,
                                   const RelationErrorSettings& settings = {});

}  // namespace rpk
