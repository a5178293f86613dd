#pragma once
// The common tail of the global solvers (RANSAC, FGR): count the putative correspondences that agree
// with the final transform, score the alignment on the clouds, and fill the result.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/registration/correspondences.hpp"

namespace rpk::registration_internal {

/// Number of pairs (sp[i], tp[i]) with |T sp[i] - tp[i]| <= gate.
inline std::size_t count_inlier_pairs(const std::vector<Eigen::Vector3d>& sp, const std::vector<Eigen::Vector3d>& tp,
                                      const Isometry3d& T, double gate) {
  const double gate2 = gate * gate;
  std::size_t inl = 0;
  for (std::size_t i = 0; i < sp.size(); ++i) inl += (T * sp[i] - tp[i]).squaredNorm() <= gate2 ? 1 : 0;
  return inl;
}

/// Sets T, the inlier-pair count and the cloud-level score (inliers, fitness, rmse within `gate`) of `res`;
/// returns the inlier-pair count. success / message are left to the caller.
inline std::size_t fill_global_result(registration::GlobalRegistrationResult& res, const PointCloud& source,
                                      const PointCloud& target, const std::vector<Eigen::Vector3d>& sp,
                                      const std::vector<Eigen::Vector3d>& tp, const Isometry3d& T, double gate,
                                      int num_threads) {
  const std::size_t inl = count_inlier_pairs(sp, tp, T, gate);
  res.T_target_source = T;
  res.num_inlier_correspondences = inl;
  const registration::AlignmentScore score = registration::evaluate_alignment(source, target, T, gate, num_threads);
  res.num_inliers = score.num_inliers;
  res.fitness = score.fitness;
  res.rmse = score.rmse;
  return inl;
}

}  // namespace rpk::registration_internal
