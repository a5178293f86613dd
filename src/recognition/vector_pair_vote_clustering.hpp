#pragma once
// Pose clustering of the vector-pair votes (thesis seed 003, chapter 2: translation voting grid and rotation
// clustering) with the same rule and result as internal::cluster_poses (greedy seeding in density order,
// re-gathering around each mean, duplicate suppression), but with the seeds indexed by rotation (a grid
// over the quaternion's vector part whose step is the chord of the rotation radius), so a vote compares
// itself only with seeds of nearby rotation instead of every seed around its translation, and with the
// re-gathering in parallel. On the Stanford bunny scans (40k-110k votes) the greedy seed search was
// 60-90 % of the vector-pair time. Private to src/recognition.
#include <vector>
#include "internal/pose_clustering.hpp"

namespace rpk::recognition::internal {

/// Same contract and same clusters as cluster_poses (votes in the same order give the same clusters, for
/// any thread count); the re-gathering runs on `num_threads` (0 = all).
std::vector<PoseCluster> cluster_poses_indexed(const std::vector<PoseVote>& votes, const PoseClusteringSettings& s,
                                               int num_threads = 1);

}  // namespace rpk::recognition::internal
