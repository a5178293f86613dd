// Pose clustering of voted rigid transforms (thesis seed 003, chapter 2: translation voting grid and
// rotation clustering; Drost et al. 2010, pose clustering), shared by the vector-pair, PPF and GRF detectors.
// The rule: votes binned by translation into cells of `translation_cell`; in
// order of cell weight (then vote weight, then input order) each vote joins the lowest-numbered seed within
// translation_cell and rotation_radius among the 27 cells around it, else seeds a new cluster; the heaviest
// 4 x max_clusters clusters are re-gathered once around their means; near-duplicates of heavier clusters are
// dropped. Rotations are averaged as sign-aligned weighted quaternion sums.
#include "recognition/internal/pose_clustering.hpp"

#include <algorithm>
#include <array>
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

// One cluster seed: its translation in float first, so a scan of a bucket reads 16 bytes per seed that
// is too far away (most of them) and only the near ones' exact pose.
struct Seed {
  float x, y, z;
  std::uint32_t index;
};

// Poses of the members of one bucket, contiguous, with their vote indices ascending; the float copy of
// the translations screens them (see FloatScreen).
struct CellMembers {
  std::vector<std::uint32_t> index;
  std::vector<float> x, y, z;
};

// A float test that keeps every vote within `radius` of t (exact test in double after it): rounding
// moves a float distance by ~1e-7 of the coordinates, far less than the pad.
struct FloatScreen {
  float x, y, z, r2;
  FloatScreen(const Eigen::Vector3d& t, double radius) : x(float(t.x())), y(float(t.y())), z(float(t.z())) {
    const float r = float(radius) + 1e-5f * float(radius + t.cwiseAbs().maxCoeff());
    r2 = r * r;
  }
  bool near(float px, float py, float pz) const {
    const float dx = px - x, dy = py - y, dz = pz - z;
    return dx * dx + dy * dy + dz * dz <= r2;
  }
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
  std::vector<Eigen::Vector3d> t(n);  // contiguous: the passes below read votes out of input order
  std::vector<std::uint32_t> cell_id(n);
  std::unordered_map<VoteCell, std::uint32_t, VoteCellHash> id_of;
  std::vector<VoteCell> cells;
  std::vector<double> cell_weight;
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = Eigen::Quaterniond(votes[i].T_scene_model.linear()).normalized();
    t[i] = votes[i].T_scene_model.translation();
    const VoteCell c = cell_of(t[i], cell);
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
  std::vector<double> vote_cell_weight(n);
  for (std::size_t i = 0; i < n; ++i) vote_cell_weight[i] = cell_weight[cell_id[i]];
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const double ca = vote_cell_weight[a], cb = vote_cell_weight[b];
    if (ca != cb) return ca > cb;
    return votes[a].weight > votes[b].weight;
  });

  // Seeds and votes are indexed by buckets, either of two kinds; both give the same clusters.
  //  - Translation cells: a vote's seed lies within translation_cell, so in one of the 27 cells around
  //    the vote's cell (each cell's 27 neighbours are looked up once, not once per vote).
  //  - Rotation buckets: the vector part v of the quaternion made w >= 0, in a grid of step h >= c =
  //    sqrt(2 - 2 cos_half). Two rotations within the radius have |q_a -+ q_b| <= c, so |v_a - v_b| <= c
  //    (their buckets differ by at most one per axis), or |v_a + v_b| <= c with both w <= c (then the
  //    buckets around -v_a are searched too).
  // Votes spread over a table scene with few rotations are cheaper by cell; votes piled on one object's
  // few cells with many rotations, by rotation. The kind with fewer vote pairs in neighbouring buckets
  // is used.
  std::vector<std::array<std::int32_t, 27>> around(cells.size());
  auto cells_around = [&](const VoteCell& c, std::array<std::int32_t, 27>& ids) {
    int k = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = id_of.find({c.x + dx, c.y + dy, c.z + dz});
          ids[std::size_t(k++)] = it == id_of.end() ? -1 : std::int32_t(it->second);
        }
  };
  for (std::size_t c = 0; c < cells.size(); ++c) cells_around(cells[c], around[c]);
  const double chord = std::sqrt(std::max(0.0, 2.0 - 2.0 * cos_half));
  const int bins = std::clamp(int(std::floor(2.0 / std::max(chord, 1e-9))), 1, 32);
  const double step = 2.0 / double(bins);  // >= chord
  auto canonical = [](const Eigen::Quaterniond& x) { return x.w() < 0.0 ? Eigen::Vector4d(-x.coeffs()) : Eigen::Vector4d(x.coeffs()); };
  auto bin_of = [&](double v) { return std::clamp(int(std::floor((v + 1.0) / step)), 0, bins - 1); };
  auto bucket_index = [&](int x, int y, int z) { return (std::size_t(x) * std::size_t(bins) + std::size_t(y)) * std::size_t(bins) + std::size_t(z); };
  auto rotation_bucket = [&](const Eigen::Quaterniond& qq) {
    const Eigen::Vector4d v = canonical(qq);  // coeffs: x, y, z, w
    return bucket_index(bin_of(v.x()), bin_of(v.y()), bin_of(v.z()));
  };
  // The rotation buckets that may hold rotations within the radius of qq, each once: the second block
  // (around -v) skips the buckets the first block visited.
  auto rotation_buckets_around = [&](const Eigen::Quaterniond& qq, auto&& visit) {
    const Eigen::Vector4d v = canonical(qq);
    int first[3] = {0, 0, 0};
    for (const double sx : {1.0, -1.0}) {
      if (sx < 0.0 && v.w() > chord) break;
      const int bx = bin_of(sx * v.x()), by = bin_of(sx * v.y()), bz = bin_of(sx * v.z());
      if (sx > 0.0) first[0] = bx, first[1] = by, first[2] = bz;
      for (int x = std::max(bx - 1, 0); x <= std::min(bx + 1, bins - 1); ++x)
        for (int y = std::max(by - 1, 0); y <= std::min(by + 1, bins - 1); ++y)
          for (int z = std::max(bz - 1, 0); z <= std::min(bz + 1, bins - 1); ++z) {
            if (sx < 0.0 && std::abs(x - first[0]) <= 1 && std::abs(y - first[1]) <= 1 && std::abs(z - first[2]) <= 1) continue;
            visit(bucket_index(x, y, z));
          }
    }
  };
  // Vote pairs in neighbouring buckets, per kind: the work of the scans below, up to a factor.
  std::vector<double> in_cell(cells.size(), 0.0), in_bucket(std::size_t(bins) * std::size_t(bins) * std::size_t(bins), 0.0);
  std::vector<std::size_t> rot_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    in_cell[cell_id[i]] += 1.0;
    rot_of[i] = rotation_bucket(q[i]);
    in_bucket[rot_of[i]] += 1.0;
  }
  double pairs_by_cell = 0.0, pairs_by_rotation = 0.0;
  for (std::size_t c = 0; c < cells.size(); ++c)
    for (const std::int32_t k : around[c])
      if (k >= 0) pairs_by_cell += in_cell[c] * in_cell[std::size_t(k)];
  for (int x = 0; x < bins; ++x)
    for (int y = 0; y < bins; ++y)
      for (int z = 0; z < bins; ++z) {
        const double m = in_bucket[bucket_index(x, y, z)];
        if (m == 0.0) continue;
        for (int a = std::max(x - 1, 0); a <= std::min(x + 1, bins - 1); ++a)
          for (int b = std::max(y - 1, 0); b <= std::min(y + 1, bins - 1); ++b)
            for (int c = std::max(z - 1, 0); c <= std::min(z + 1, bins - 1); ++c) pairs_by_rotation += m * in_bucket[bucket_index(a, b, c)];
      }
  const bool by_cell = s.index == SeedIndex::automatic ? pairs_by_cell <= pairs_by_rotation : s.index == SeedIndex::translation_cells;
  auto own_bucket = [&](std::size_t i) { return by_cell ? std::size_t(cell_id[i]) : rot_of[i]; };
  auto buckets_near = [&](const VoteCell& c, const std::int32_t* cell_ids, const Eigen::Quaterniond& qq, auto&& visit) {
    if (!by_cell) return rotation_buckets_around(qq, visit);
    std::array<std::int32_t, 27> ids;
    if (!cell_ids) {
      cells_around(c, ids);
      cell_ids = ids.data();
    }
    for (int k = 0; k < 27; ++k)
      if (cell_ids[k] >= 0) visit(std::size_t(cell_ids[k]));
  };
  const std::size_t num_buckets = by_cell ? cells.size() : in_bucket.size();

  // Greedy pass. Each bucket holds its seeds in creation order, so a bucket's scan ends at its first close
  // seed or at the best found so far: the lowest-numbered close seed wins, as in the plain loop.
  std::vector<std::vector<Seed>> seeds(num_buckets);
  std::vector<ClusterSums> acc;
  for (std::uint32_t i : order) {
    const Eigen::Vector3d& ti = t[i];
    const Eigen::Quaterniond& qi = q[i];
    const FloatScreen screen(ti, cell);
    std::uint32_t best = std::uint32_t(-1);
    buckets_near(cells[cell_id[i]], around[cell_id[i]].data(), qi, [&](std::size_t b) {
      for (const Seed& seed : seeds[b]) {
        if (seed.index >= best) break;
        if (screen.near(seed.x, seed.y, seed.z) && close(ti, qi, acc[seed.index].t_seed, acc[seed.index].q_seed)) {
          best = seed.index;
          break;
        }
      }
    });
    if (best == std::uint32_t(-1)) {
      best = std::uint32_t(acc.size());
      ClusterSums a;
      a.q_seed = qi;
      a.t_seed = ti;
      acc.push_back(a);
      seeds[own_bucket(i)].push_back({float(ti.x()), float(ti.y()), float(ti.z()), best});
    }
    acc[best].add(qi, ti, double(votes[i].weight));
  }
  // Every vote by bucket too (index order), contiguous, for the re-gathering.
  std::vector<CellMembers> members(num_buckets);
  for (std::size_t i = 0; i < n; ++i) {
    CellMembers& m = members[own_bucket(i)];
    m.index.push_back(std::uint32_t(i));
    m.x.push_back(float(t[i].x()));
    m.y.push_back(float(t[i].y()));
    m.z.push_back(float(t[i].z()));
  }
  std::vector<PoseCluster> greedy;
  greedy.reserve(acc.size());
  for (const auto& a : acc) greedy.push_back(a.mean());
  std::stable_sort(greedy.begin(), greedy.end(), [](const PoseCluster& a, const PoseCluster& b) { return a.weight > b.weight; });
  greedy.resize(std::min<std::size_t>(greedy.size(), std::size_t(s.max_clusters) * 4));

  // Re-gather around each mean: every vote within the radii of the cluster mean counts, added in the plain
  // loop's order (the 27 translation cells around the mean in dx, dy, dz nesting, index order within a
  // cell), so the sums are the same. Clusters are independent here: in parallel, each result in its own slot.
  std::vector<PoseCluster> refined(greedy.size());
  parallel_for(
      greedy.size(),
      [&](std::size_t b, std::size_t e) {
        std::vector<std::uint64_t> found;  // (cell nesting position << 32) | vote index
        for (std::size_t k = b; k < e; ++k) {
          const PoseCluster& g = greedy[k];
          ClusterSums a;
          a.q_seed = Eigen::Quaterniond(g.T_scene_model.linear()).normalized();
          a.t_seed = g.T_scene_model.translation();
          const VoteCell c0 = cell_of(a.t_seed, cell);
          found.clear();
          const FloatScreen screen(a.t_seed, cell);
          buckets_near(c0, nullptr, a.q_seed, [&](std::size_t bucket) {
            const CellMembers& m = members[bucket];
            for (std::size_t j = 0; j < m.index.size(); ++j) {
              if (!screen.near(m.x[j], m.y[j], m.z[j])) continue;
              const std::uint32_t i = m.index[j];
              if (!close(t[i], q[i], a.t_seed, a.q_seed)) continue;
              const VoteCell& c = cells[cell_id[i]];  // within one cell of c0: the distance is < cell
              const std::uint64_t pos = std::uint64_t((c.x - c0.x + 1) * 9 + (c.y - c0.y + 1) * 3 + (c.z - c0.z + 1));
              found.push_back((pos << 32) | i);
            }
          });
          std::sort(found.begin(), found.end());
          for (const std::uint64_t key : found) {
            const std::uint32_t i = std::uint32_t(key & 0xffffffffu);
            a.add(q[i], t[i], double(votes[i].weight));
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
