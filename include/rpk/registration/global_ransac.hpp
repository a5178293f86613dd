#pragma once
// RANSAC over putative feature correspondences (Fischler & Bolles 1981) with cheap pre-checks on each
// minimal sample before scoring, as in Buch et al. 2013 ("Pose estimation using local structure-specific
// shape and appearance context", prerejective RANSAC): similar edge lengths, distances after alignment,
// normal agreement. Hypotheses are drawn from a counter-based generator, so the result is the same for a
// fixed seed on any thread count; the loop stops early at the standard confidence bound
// k = log(1 - p) / log(1 - w^n).
#include <cstdint>

#include "rpk/registration/correspondences.hpp"

namespace rpk::registration {

struct RansacSettings {
  double max_correspondence_distance = 0.075;  ///< [m] inlier gate (~1.5 x voxel size)
  int sample_size = 3;               ///< correspondences per hypothesis (>= 3)
  double edge_length_ratio = 0.9;    ///< checker: sampled edge lengths agree within this ratio (0 = off)
  bool check_distance = true;        ///< checker: every sampled pair within max_correspondence_distance after alignment
  double max_normal_angle = 180.0;   ///< [deg] checker on sampled pairs' normals (needs normals; 180 = off)
  int max_iterations = 100000;       ///< hypotheses at most
  double confidence = 0.999;         ///< stop when this probability of a clean sample is reached
  int min_inliers = 6;               ///< fewer inlier correspondences: failure
  int refine_iterations = 3;         ///< least-squares refits on the inlier correspondences
  std::uint64_t seed = 42;
  int num_threads = 0;               ///< 0 = all
};

/// Estimates T_target_source from putative correspondences. Throws InvalidArgument on empty clouds,
/// out-of-range indices or bad settings; too few correspondences or no passing hypothesis -> success = false.
GlobalRegistrationResult ransac_registration(const PointCloud& source, const PointCloud& target,
                                             const std::vector<Correspondence>& correspondences,
                                             const RansacSettings& settings = {});

}  // namespace rpk::registration
