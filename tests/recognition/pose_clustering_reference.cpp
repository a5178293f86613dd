// Test reference for internal::cluster_poses: the plain greedy loop (every vote against every seed of its
// 27 neighbouring cells), which the rotation-indexed library version must match bit for bit.
// Pose clustering of voted rigid transforms (thesis seed 003, chapter 2: translation voting grid and
// rotation clustering; Drost et al. 2010, pose clustering). Votes are binned by translation into a grid
// of `translation_cell`; in order of cell density, each vote joins the first cluster whose seed lies
// within translation_cell and rotation_radius, else it seeds a new one. The heaviest clusters are then
// re-gathered once around their mean (all votes within the radii, so a mode split across seeds is
// recovered) and near-duplicate clusters are suppressed. Rotations are averaged as sign-aligned,
// weighted quaternion sums (a good approximation of the chordal mean for tight clusters).
#include "pose_clustering_reference.hpp"

#include "recognition/internal/pose_cluster_parts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <numeric>
#include <string>
#include <unordered_map>
#include "rpk/core/error.hpp"

namespace rpk::recognition::internal {

std::vector<PoseCluster> reference_cluster_poses(const std::vector<PoseVote>& votes, const PoseClusteringSettings& s) {
  if (!(s.translation_cell > 0.0))
    throw InvalidArgument("cluster_poses: translation_cell must be > 0 (got " + std::to_string(s.translation_cell) + ")");
  if (!(s.rotation_radius > 0.0))
    throw InvalidArgument("cluster_poses: rotation_radius must be > 0 (got " + std::to_string(s.rotation_radius) + ")");
  if (votes.empty() || s.max_clusters <= 0) return {};
  const double cell = s.translation_cell;
  const double r2 = cell * cell;
  const double cos_half = std::cos(0.5 * std::min(s.rotation_radius, std::numbers::pi));  // |q1 . q2| >= cos(angle / 2)

  const std::size_t n = votes.size();
  std::vector<Eigen::Quaterniond> q(n);
  std::vector<VoteCell> vc(n);
  std::unordered_map<VoteCell, std::vector<std::uint32_t>, VoteCellHash> grid;  // translation voting grid
  std::unordered_map<VoteCell, double, VoteCellHash> cell_weight;
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = Eigen::Quaterniond(votes[i].T_scene_model.linear()).normalized();
    vc[i] = cell_of(votes[i].T_scene_model.translation(), cell);
    grid[vc[i]].push_back(std::uint32_t(i));
    cell_weight[vc[i]] += double(votes[i].weight);
  }
  // Densest cells first, so cluster seeds come from the modes; ties by vote weight, then input order.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const double ca = cell_weight[vc[a]], cb = cell_weight[vc[b]];
    if (ca != cb) return ca > cb;
    return votes[a].weight > votes[b].weight;
  });

  auto close = [&](const Eigen::Vector3d& ta, const Eigen::Quaterniond& qa, const Eigen::Vector3d& tb,
                   const Eigen::Quaterniond& qb) { return (ta - tb).squaredNorm() < r2 && std::abs(qa.dot(qb)) >= cos_half; };

  // Greedy pass: seeds indexed by their translation cell.
  std::vector<ClusterSums> acc;
  std::unordered_map<VoteCell, std::vector<std::uint32_t>, VoteCellHash> seeds;
  for (std::uint32_t i : order) {
    const Eigen::Vector3d& t = votes[i].T_scene_model.translation();
    const VoteCell c = vc[i];
    std::uint32_t best = std::uint32_t(-1);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = seeds.find({c.x + dx, c.y + dy, c.z + dz});
          if (it == seeds.end()) continue;
          for (std::uint32_t k : it->second)
            if (k < best && close(t, q[i], acc[k].t_seed, acc[k].q_seed)) best = k;  // first-created seed wins
        }
    if (best == std::uint32_t(-1)) {
      best = std::uint32_t(acc.size());
      ClusterSums a;
      a.q_seed = q[i];
      a.t_seed = t;
      acc.push_back(a);
      seeds[c].push_back(best);
    }
    acc[best].add(q[i], t, double(votes[i].weight));
  }
  std::vector<PoseCluster> greedy;
  greedy.reserve(acc.size());
  for (const auto& a : acc) greedy.push_back(a.mean());
  std::stable_sort(greedy.begin(), greedy.end(), [](const PoseCluster& a, const PoseCluster& b) { return a.weight > b.weight; });
  greedy.resize(std::min<std::size_t>(greedy.size(), std::size_t(s.max_clusters) * 4));

  // Re-gather around each mean: every vote within the radii of the cluster mean counts.
  std::vector<PoseCluster> refined;
  refined.reserve(greedy.size());
  for (const auto& g : greedy) {
    ClusterSums a;
    a.q_seed = Eigen::Quaterniond(g.T_scene_model.linear()).normalized();
    a.t_seed = g.T_scene_model.translation();
    const VoteCell c = cell_of(a.t_seed, cell);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find({c.x + dx, c.y + dy, c.z + dz});
          if (it == grid.end()) continue;
          for (std::uint32_t i : it->second)
            if (close(votes[i].T_scene_model.translation(), q[i], a.t_seed, a.q_seed)) a.add(q[i], votes[i].T_scene_model.translation(), double(votes[i].weight));
        }
    refined.push_back(a.votes > 0 ? a.mean() : g);
  }
  std::stable_sort(refined.begin(), refined.end(), [](const PoseCluster& a, const PoseCluster& b) { return a.weight > b.weight; });

  // Suppress clusters that duplicate a heavier one.
  std::vector<PoseCluster> out;
  std::vector<Eigen::Quaterniond> out_q;
  for (const auto& c : refined) {
    const Eigen::Quaterniond qc(c.T_scene_model.linear());
    bool dup = false;
    for (std::size_t k = 0; k < out.size() && !dup; ++k)
      dup = close(c.T_scene_model.translation(), qc, out[k].T_scene_model.translation(), out_q[k]);
    if (dup) continue;
    out.push_back(c);
    out_q.push_back(qc);
    if (out.size() >= std::size_t(s.max_clusters)) break;
  }
  return out;
}

}  // namespace rpk::recognition::internal
