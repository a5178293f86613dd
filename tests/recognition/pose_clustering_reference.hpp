#pragma once
// The plain greedy pose clustering (see pose_clustering_reference.cpp): the reference that
// internal::cluster_poses must reproduce exactly.
#include <vector>

#include "recognition/internal/pose_clustering.hpp"

namespace rpk::recognition::internal {

std::vector<PoseCluster> reference_cluster_poses(const std::vector<PoseVote>& votes, const PoseClusteringSettings& s);

}  // namespace rpk::recognition::internal
