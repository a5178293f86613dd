#include "rpk/core/trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace rpk {

std::optional<std::size_t> closest_pose_index(const Trajectory& traj, double t, double max_dt) {
  if (traj.empty()) return std::nullopt;
  auto it = std::lower_bound(traj.begin(), traj.end(), t, [](const StampedPose& p, double v) { return p.timestamp < v; });
  std::size_t best = traj.size();
  double best_dt = max_dt;
  auto consider = [&](std::size_t i) {
    const double dt = std::abs(traj[i].timestamp - t);
    if (dt <= best_dt) {
      best_dt = dt;
      best = i;
    }
  };
  const auto idx = std::size_t(it - traj.begin());
  if (idx < traj.size()) consider(idx);
  if (idx > 0) consider(idx - 1);
  if (best == traj.size()) return std::nullopt;
  return best;
}

std::vector<std::pair<std::size_t, std::size_t>> associate_by_time(const Trajectory& a, const Trajectory& b, double max_dt) {
  struct Candidate {
    double dt;
    std::size_t i, j;
  };
  std::vector<Candidate> candidates;
  // For each pose in a, the poses of b within max_dt (two-pointer sweep over sorted times).
  std::size_t start = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    while (start < b.size() && b[start].timestamp < a[i].timestamp - max_dt) ++start;
    for (std::size_t j = start; j < b.size() && b[j].timestamp <= a[i].timestamp + max_dt; ++j)
      candidates.push_back({std::abs(a[i].timestamp - b[j].timestamp), i, j});
  }
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) { return x.dt < y.dt; });
  std::vector<char> used_a(a.size(), 0), used_b(b.size(), 0);
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (const auto& c : candidates) {
    if (used_a[c.i] || used_b[c.j]) continue;
    used_a[c.i] = used_b[c.j] = 1;
    out.emplace_back(c.i, c.j);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace rpk
