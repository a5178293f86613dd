#pragma once
// Pose clustering of voted rigid transforms, shared by the vector-pair detector (thesis seed 003,
// chapter 2: translation voting grid + rotation clustering), GRF and the PPF baseline (Drost et al. 2010,
// pose clustering): votes whose translations and rotations are close are grouped, each group averaged.
#include <vector>
#include "rpk/core/transforms.hpp"

namespace rpk::recognition::internal {

struct PoseVote {
  Isometry3d T_scene_model;
  float weight = 1.0f;
};

struct PoseCluster {
  Isometry3d T_scene_model;
  double weight = 0.0;
  int votes = 0;
};

/// How the seeds and votes are found near a vote (the clusters are the same either way, only the time differs).
enum class SeedIndex {
  automatic,          ///< the one with fewer vote pairs in neighbouring buckets
  translation_cells,  ///< the 27 voting cells around: votes spread over a scene with few rotations
  rotations,          ///< a grid over the quaternion's vector part: votes piled on few cells, many rotations
};

struct PoseClusteringSettings {
  double translation_cell = 0.0;  ///< [scene unit] voting cell / translation radius for merging
  double rotation_radius = 0.35;  ///< [rad]
  int max_clusters = 25;
  SeedIndex index = SeedIndex::automatic;
};

/// Groups votes whose translations and rotations are close; returns clusters by weight (desc),
/// each pose the weighted average of its members. Greedy seeding in order of translation-cell density,
/// with the seeds kept per cell and each cell's 27 neighbours looked up once (not once per vote); the
/// re-gathering around each mean runs on `num_threads` (0 = all). Deterministic: the same clusters for any thread count (tested against
/// the plain greedy loop in tests/recognition/pose_clustering_reference.cpp).
/// Throws InvalidArgument when translation_cell <= 0 or rotation_radius <= 0.
std::vector<PoseCluster> cluster_poses(const std::vector<PoseVote>& votes, const PoseClusteringSettings& s,
                                       int num_threads = 1);

}  // namespace rpk::recognition::internal
