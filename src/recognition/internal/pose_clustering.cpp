// Pose clustering of voted rigid transforms (thesis seed 003, chapter 2: translation voting grid and
// rotation clustering; Drost et al. 2010, pose clustering), shared by the vector-pair, PPF and GRF detectors.
// The rule: votes binned by translation into cells of `translation_cell`; in
// order of cell weight (then vote weight, then input order) each vote joins the lowest-numbered seed within
// translation_cell and rotation_radius among the 27 cells around it, else seeds a new cluster; the heaviest
// 4 x max_clusters clusters are re-gathered once around their means; near-duplicates of heavier clusters are
// dropped. Rotations are averaged as sign-aligned weighted quaternion sums.
#include "recognition/internal/pose_clustering.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <numeric>
#include <string>
#include <unordered_map>
#include "rpk/core/error.hpp"
#include "rpk/core/parallel.hpp"
#include "recognition/internal/pose_cluster_parts.hpp"

namespace rpk::recognition::internal {
namespace {

// Poses of the members of one cell, contiguous, with their vote indices ascending.
struct CellMembers {
  std::vector<std::uint32_t> index;
  std::vector<Eigen::Vector3d> t;
  std::vector<Eigen::Quaterniond> q;
};

}  // namespace

std::vector<PoseCluster> cluster_poses(const std::vector<PoseVote>& votes, const PoseClusteringSettings& s, int num_threads) {
  if (!(s.translation_cell > 0.0))
    throw InvalidArgument("cluster_poses: translation_cell must be > 0 (got " + std::to_string(s.translation_cell) + ")");
  if (!(s.rotation_radius > 0.0))
    throw InvalidArgument("cluster_poses: rotation_radius must be > 0 (got " + std::to_string(s.rotation_radius) + ")");
  if (votes.empty() || s.max_clusters <= 0) return {};
  const double cell = s.translation_cell;
  const double r2 = cell * cell;
  const double cos_half = std::cos(0.5 * std::min(s.rotation_radius, std::numbers::pi));  // |q1 . q2| >= cos(angle / 2)
  auto close = [&](const Eigen::Vector3d& ta, const Eigen::Quaterniond& qa, const Eigen::Vector3d& tb,
                   const Eigen::Quaterniond& qb) { return (ta - tb).squaredNorm() < r2 && std::abs(qa.dot(qb)) >= cos_half; };

  // Cells numbered in order of first appearance; each vote's cell id; cell weights summed in vote order.
  const std::size_t n = votes.size();
  std::vector<Eigen::Quaterniond> q(n);
  std::vector<std::uint32_t> cell_id(n);
  std::unordered_map<VoteCell, std::uint32_t, VoteCellHash> id_of;
  std::vector<VoteCell> cells;
  std::vector<double> cell_weight;
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = Eigen::Quaterniond(votes[i].T_scene_model.linear()).normalized();
    const VoteCell c = cell_of(votes[i].T_scene_model.translation(), cell);
    const auto [it, added] = id_of.try_emplace(c, std::uint32_t(cells.size()));
    if (added) {
      cells.push_back(c);
      cell_weight.push_back(0.0);
    }
    const std::uint32_t id = it->second;
    cell_id[i] = id;
    cell_weight[id] += double(votes[i].weight);
  }
  // Densest cells first, so cluster seeds come from the modes; ties by vote weight, then input order.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const double ca = cell_weight[cell_id[a]], cb = cell_weight[cell_id[b]];
    if (ca != cb) return ca > cb;
    return votes[a].weight > votes[b].weight;
  });

  // Greedy pass. Seeds are indexed by rotation: the vector part v of the quaternion made w >= 0, in a grid
  // of step h >= c = sqrt(2 - 2 cos_half). Two rotations within the radius have |q_a -+ q_b| <= c, so
  // |v_a - v_b| <= c (their grid cells differ by at most one per axis), or |v_a + v_b| <= c with both w <= c
  // (then the cells around -v_a are searched too). Each bucket holds its seeds in creation order, so the
  // first close seed of a bucket is its lowest-numbered one and a bucket's scan ends at the best found so far.
  const double chord = std::sqrt(std::max(0.0, 2.0 - 2.0 * cos_half));
  const int bins = std::clamp(int(std::floor(2.0 / std::max(chord, 1e-9))), 1, 32);
  const double step = 2.0 / double(bins);  // >= chord
  auto canonical = [](const Eigen::Quaterniond& x) { return x.w() < 0.0 ? Eigen::Vector4d(-x.coeffs()) : Eigen::Vector4d(x.coeffs()); };
  auto bin_of = [&](double v) { return std::clamp(int(std::floor((v + 1.0) / step)), 0, bins - 1); };
  std::vector<CellMembers> buckets(std::size_t(bins) * std::size_t(bins) * std::size_t(bins));
  auto bucket_index = [&](int x, int y, int z) { return (std::size_t(x) * std::size_t(bins) + std::size_t(y)) * std::size_t(bins) + std::size_t(z); };
  // Every vote by rotation bucket too (index order), for the re-gathering.
  std::vector<CellMembers> members(buckets.size());
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector4d v = canonical(q[i]);
    CellMembers& m = members[bucket_index(bin_of(v.x()), bin_of(v.y()), bin_of(v.z()))];
    m.index.push_back(std::uint32_t(i));
    m.t.push_back(votes[i].T_scene_model.translation());
    m.q.push_back(q[i]);
  }
  // Visits the buckets that may hold rotations within the radius of q (see above), each once.
  auto for_buckets_around = [&](const Eigen::Quaterniond& qq, auto&& visit) {
    const Eigen::Vector4d v = canonical(qq);
    std::size_t seen[54];
    int nseen = 0;
    for (const double sx : {1.0, -1.0}) {
      if (sx < 0.0 && v.w() > chord) break;
      const int bx = bin_of(sx * v.x()), by = bin_of(sx * v.y()), bz = bin_of(sx * v.z());
      for (int x = std::max(bx - 1, 0); x <= std::min(bx + 1, bins - 1); ++x)
        for (int y = std::max(by - 1, 0); y <= std::min(by + 1, bins - 1); ++y)
          for (int z = std::max(bz - 1, 0); z <= std::min(bz + 1, bins - 1); ++z) {
            const std::size_t b = bucket_index(x, y, z);
            if (std::find(seen, seen + nseen, b) != seen + nseen) continue;
            seen[nseen++] = b;
            visit(b);
          }
    }
  };
  std::vector<ClusterSums> acc;
  for (std::uint32_t i : order) {
    const Eigen::Vector3d& t = votes[i].T_scene_model.translation();
    std::uint32_t best = std::uint32_t(-1);
    for_buckets_around(q[i], [&](std::size_t b) {
      const CellMembers& sb = buckets[b];
      for (std::size_t j = 0; j < sb.index.size() && sb.index[j] < best; ++j)
        if (close(t, q[i], sb.t[j], sb.q[j])) {
          best = sb.index[j];
          break;
        }
    });
    if (best == std::uint32_t(-1)) {
      best = std::uint32_t(acc.size());
      ClusterSums a;
      a.q_seed = q[i];
      a.t_seed = t;
      acc.push_back(a);
      const Eigen::Vector4d v = canonical(q[i]);  // coeffs: x, y, z, w
      CellMembers& sb = buckets[bucket_index(bin_of(v.x()), bin_of(v.y()), bin_of(v.z()))];
      sb.index.push_back(best);
      sb.t.push_back(t);
      sb.q.push_back(q[i]);
    }
    acc[best].add(q[i], t, double(votes[i].weight));
  }
  std::vector<PoseCluster> greedy;
  greedy.reserve(acc.size());
  for (const auto& a : acc) greedy.push_back(a.mean());
  std::stable_sort(greedy.begin(), greedy.end(), [](const PoseCluster& a, const PoseCluster& b) { return a.weight > b.weight; });
  greedy.resize(std::min<std::size_t>(greedy.size(), std::size_t(s.max_clusters) * 4));

  // Re-gather around each mean: every vote within the radii of the cluster mean counts. The members are
  // found through the rotation buckets and added in cluster_poses' order (the 27 translation cells around
  // the mean in dx, dy, dz nesting, index order within a cell), so the sums are the same. Clusters are
  // independent here: in parallel, each result in its own slot.
  std::vector<PoseCluster> refined(greedy.size());
  parallel_for(
      greedy.size(),
      [&](std::size_t b, std::size_t e) {
        std::vector<std::pair<std::uint64_t, std::uint32_t>> found;  // (cell nesting position, vote index), vote
        for (std::size_t k = b; k < e; ++k) {
          const PoseCluster& g = greedy[k];
          ClusterSums a;
          a.q_seed = Eigen::Quaterniond(g.T_scene_model.linear()).normalized();
          a.t_seed = g.T_scene_model.translation();
          const VoteCell c0 = cell_of(a.t_seed, cell);
          found.clear();
          for_buckets_around(a.q_seed, [&](std::size_t bucket) {
            const CellMembers& m = members[bucket];
            for (std::size_t j = 0; j < m.index.size(); ++j) {
              if (!close(m.t[j], m.q[j], a.t_seed, a.q_seed)) continue;
              const VoteCell& c = cells[cell_id[m.index[j]]];  // within one cell of c0: the distance is < cell
              const std::uint64_t pos = std::uint64_t((c.x - c0.x + 1) * 9 + (c.y - c0.y + 1) * 3 + (c.z - c0.z + 1));
              found.push_back({(pos << 32) | m.index[j], std::uint32_t(j)});
            }
          });
          std::sort(found.begin(), found.end());
          for (const auto& [key, j] : found) {
            const std::uint32_t i = std::uint32_t(key & 0xffffffffu);
            a.add(q[i], votes[i].T_scene_model.translation(), double(votes[i].weight));
          }
          refined[k] = a.votes > 0 ? a.mean() : g;
        }
      },
      ParallelSettings{num_threads, 4});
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
