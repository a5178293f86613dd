// Directional endpoints, their matching under distance and angular constraints, and the robust
// closed-form pose from the matches (seed 004: laser scan matching based on directional endpoints).
#include "rpk/scan2d/endpoint_matching.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "rpk/core/random.hpp"
#include "rpk/registration/icp_2d.hpp"

namespace rpk::scan2d {

std::vector<DirectionalEndpoint> directional_endpoints(const std::vector<LineSegment2D>& segments) {
  std::vector<DirectionalEndpoint> out;
  out.reserve(2 * segments.size());
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const auto& s = segments[i];
    const Eigen::Vector2d d = (s.end - s.start).normalized();
    out.push_back({s.start, d, i});   // points into the segment from its start ...
    out.push_back({s.end, -d, i});    // ... and from its end
  }
  return out;
}

std::vector<EndpointMatch> match_endpoints(const std::vector<DirectionalEndpoint>& ref,
                                           const std::vector<DirectionalEndpoint>& cur, const SE2& guess,
                                           const EndpointMatchSettings& s) {
  const double max_d2 = s.distance_constraint * s.distance_constraint;
  const double cos_limit = std::cos(s.angular_constraint_deg * std::numbers::pi / 180.0);
  const Eigen::Matrix2d R = guess.rotation();
  std::vector<Eigen::Vector2d> pos(cur.size()), dir(cur.size());
  for (std::size_t i = 0; i < cur.size(); ++i) {
    pos[i] = guess * cur[i].position;
    dir[i] = R * cur[i].direction;
  }
  auto admissible = [&](std::size_t r, std::size_t c, double& d2) {
    d2 = (ref[r].position - pos[c]).squaredNorm();
    if (d2 > max_d2) return false;
    // Direction gate: the angle between the two directions must stay below the angular constraint.
    if (s.use_direction && ref[r].direction.dot(dir[c]) < cos_limit) return false;
    return true;
  };
  std::vector<long> best_for_cur(cur.size(), -1), best_for_ref(ref.size(), -1);
  std::vector<double> dist_cur(cur.size(), INFINITY), dist_ref(ref.size(), INFINITY);
  for (std::size_t c = 0; c < cur.size(); ++c)
    for (std::size_t r = 0; r < ref.size(); ++r) {
      double d2;
      if (!admissible(r, c, d2)) continue;
      if (d2 < dist_cur[c]) {
        dist_cur[c] = d2;
        best_for_cur[c] = long(r);
      }
      if (d2 < dist_ref[r]) {
        dist_ref[r] = d2;
        best_for_ref[r] = long(c);
      }
    }
  std::vector<EndpointMatch> out;
  for (std::size_t c = 0; c < cur.size(); ++c) {
    const long r = best_for_cur[c];
    if (r < 0) continue;
    if (s.mutual && best_for_ref[std::size_t(r)] != long(c)) continue;
    out.push_back({std::size_t(r), c, std::sqrt(dist_cur[c])});
  }
  return out;
}

PoseFromMatchesResult pose_from_endpoint_matches(const std::vector<DirectionalEndpoint>& ref,
                                                 const std::vector<DirectionalEndpoint>& cur,
                                                 const std::vector<EndpointMatch>& matches, const PoseFromMatchesSettings& s) {
  PoseFromMatchesResult res;
  const std::size_t n = matches.size();
  if (n < 2) return res;
  const double thr2 = s.inlier_threshold * s.inlier_threshold;
  auto count = [&](const SE2& T, std::vector<std::size_t>* inl) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto& m = matches[i];
      if ((T * cur[m.current].position - ref[m.reference].position).squaredNorm() <= thr2) {
        ++k;
        if (inl) inl->push_back(i);
      }
    }
    return k;
  };
  SE2 best;
  std::size_t best_count = 0;
  auto hypothesis = [&](std::size_t i, std::size_t j) {
    const auto& a = matches[i];
    const auto& b = matches[j];
    const Eigen::Vector2d ca = cur[a.current].position, cb = cur[b.current].position;
    const Eigen::Vector2d ra = ref[a.reference].position, rb = ref[b.reference].position;
    // A rigid motion preserves distances: skip pairs whose lengths disagree, and near-coincident pairs.
    const double lc = (ca - cb).norm(), lr = (ra - rb).norm();
    if (lc < 0.1 || std::abs(lc - lr) > 2.0 * s.inlier_threshold) return;
    SE2 T;
    if (!registration::rigid_transform_2d({ca, cb}, {ra, rb}, T)) return;
    const std::size_t k = count(T, nullptr);
    if (k > best_count) {
      best_count = k;
      best = T;
    }
  };
  const std::size_t pairs = n * (n - 1) / 2;
  if (pairs <= std::size_t(std::max(1, s.ransac_iterations))) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) hypothesis(i, j);
  } else {
    Rng rng(s.seed);
    for (int it = 0; it < s.ransac_iterations; ++it) {
      const auto idx = rng.sample_indices(n, 2);
      hypothesis(idx[0], idx[1]);
    }
  }
  if (best_count < 2) return res;
  // Least squares on all inliers, then once more on the inliers of the refit.
  for (int round = 0; round < 2; ++round) {
    std::vector<std::size_t> inl;
    count(best, &inl);
    if (inl.size() < 2) break;
    std::vector<Eigen::Vector2d> a, b;
    for (std::size_t i : inl) {
      a.push_back(cur[matches[i].current].position);
      b.push_back(ref[matches[i].reference].position);
    }
    SE2 T;
    if (!registration::rigid_transform_2d(a, b, T)) break;
    best = T;
  }
  std::vector<std::size_t> inl;
  res.inliers = count(best, &inl);
  double ss = 0.0;
  for (std::size_t i : inl) ss += (best * cur[matches[i].current].position - ref[matches[i].reference].position).squaredNorm();
  res.rmse = inl.empty() ? 0.0 : std::sqrt(ss / double(inl.size()));
  res.T_ref_cur = best;
  res.success = res.inliers >= std::max<std::size_t>(2, s.min_inliers);
  return res;
}

}  // namespace rpk::scan2d
