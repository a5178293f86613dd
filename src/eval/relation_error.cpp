// Relation error of Kuemmerle et al. 2009 ("On measuring the accuracy of SLAM algorithms").
#include "rpk/eval/relation_error.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "rpk/core/error.hpp"

namespace rpk {
namespace {
Isometry3d planar(const Isometry3d& T) { return SE2::from_isometry3d(T).to_isometry3d(); }
}  // namespace

RelationErrorResult relation_error(const Trajectory& estimate, const std::vector<PoseRelation>& relations,
                                   const RelationErrorSettings& settings) {
  if (!(settings.max_time_difference >= 0.0))
    throw InvalidArgument("relation_error: max_time_difference must be >= 0, got " + std::to_string(settings.max_time_difference));
  // Logs can carry out-of-order timestamps (the Intel log does); poses are looked up by time, so sort a copy.
  const bool sorted = std::is_sorted(estimate.begin(), estimate.end(),
                                     [](const StampedPose& a, const StampedPose& b) { return a.timestamp < b.timestamp; });
  Trajectory sorted_copy;
  if (!sorted) {
    sorted_copy = estimate;
    std::stable_sort(sorted_copy.begin(), sorted_copy.end(),
                     [](const StampedPose& a, const StampedPose& b) { return a.timestamp < b.timestamp; });
  }
  const Trajectory& est = sorted ? estimate : sorted_copy;
  RelationErrorResult r;
  std::vector<double> te, re, te2, re2;
  for (std::size_t k = 0; k < relations.size(); ++k) {
    const auto& rel = relations[k];
    const auto i = closest_pose_index(est, rel.t1, settings.max_time_difference);
    const auto j = closest_pose_index(est, rel.t2, settings.max_time_difference);
    if (!i || !j) {
      ++r.missing;
      continue;
    }
    Isometry3d xi = est[*i].pose, xj = est[*j].pose, gt = rel.T_t1_t2;
    if (settings.planar) {
      xi = planar(xi);
      xj = planar(xj);
      gt = planar(gt);
    }
    const Isometry3d delta_hat = xi.inverse() * xj;
    const Isometry3d eps = gt.inverse() * delta_hat;  // delta_hat (-) delta*
    RelationErrorEntry e;
    e.relation = k;
    e.translation_error = eps.translation().norm();
    e.rotation_error = rotation_angle(eps) * 180.0 / std::numbers::pi;
    te.push_back(e.translation_error);
    re.push_back(e.rotation_error);
    te2.push_back(e.translation_error * e.translation_error);
    re2.push_back(e.rotation_error * e.rotation_error);
    r.entries.push_back(e);
  }
  r.used = r.entries.size();
  r.translation = error_statistics(te);
  r.rotation = error_statistics(re);
  r.translation_squared = error_statistics(te2);
  r.rotation_squared = error_statistics(re2);
  return r;
}

}  // namespace rpk
