#pragma once
// Putative correspondences for global registration: nearest neighbours in descriptor space (FPFH),
// optionally kept only when mutual (the reciprocity test of Zhou, Park & Koltun 2016, Sec. 3.1), and
// the alignment score shared by the global solvers (fitness / rmse against the full target).
#include <cstdint>
#include <string>
#include <vector>

#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/features/fpfh.hpp"

namespace rpk::registration {

struct Correspondence {
  std::uint32_t source = 0;  ///< index into the source cloud
  std::uint32_t target = 0;  ///< index into the target cloud
  float feature_distance = 0.0f;  ///< L2 distance of the descriptors
};

struct FeatureMatchSettings {
  bool mutual = true;    ///< keep a pair only if each is the other's nearest neighbour
  int num_threads = 0;   ///< 0 = all
};

/// Nearest target descriptor of every source descriptor (all-zero descriptors are skipped), in source
/// order. Throws InvalidArgument when either side is empty.
std::vector<Correspondence> match_features(const std::vector<FpfhDescriptor>& source, const std::vector<FpfhDescriptor>& target,
                                           const FeatureMatchSettings& settings = {});

struct AlignmentScore {
  std::size_t num_inliers = 0;  ///< source points with a target point within max_distance
  double fitness = 0.0;         ///< num_inliers / source size
  double rmse = 0.0;            ///< [m] over the inliers
};

/// Scores T_target_source: nearest target point of each moved source point, gated at max_distance.
AlignmentScore evaluate_alignment(const PointCloud& source, const PointCloud& target, const Isometry3d& T_target_source,
                                  double max_distance, int num_threads = 0);

struct GlobalRegistrationTimings {
  double features = 0.0;      ///< [s] descriptors and matching (when done by the caller's pipeline)
  double solve = 0.0;         ///< [s] RANSAC / FGR
  double total = 0.0;         ///< [s]
};

struct GlobalRegistrationResult {
  Isometry3d T_target_source = Isometry3d::Identity();
  bool success = false;             ///< a hypothesis passed the checks with >= min inliers
  std::size_t num_correspondences = 0;  ///< putative pairs used
  std::size_t num_inlier_correspondences = 0;  ///< pairs consistent with the result
  std::size_t num_inliers = 0;      ///< source points within max_correspondence_distance of the target
  double fitness = 0.0;             ///< num_inliers / source size
  double rmse = 0.0;                ///< [m]
  int iterations = 0;               ///< RANSAC hypotheses drawn / FGR iterations
  std::string message;
  GlobalRegistrationTimings timings;
};

}  // namespace rpk::registration
