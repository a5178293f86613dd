// Correspondence RANSAC with prerejection checkers (see global_ransac.hpp). Hypothesis k draws its sample
// from splitmix64(seed, k, draw), so batches can be scored in parallel and reduced in a fixed order.
// Scoring counts the correspondences within the gate in float lanes over a padded structure of arrays,
// block by block, and abandons a hypothesis once it can no longer reach the best count of the earlier
// batches (it could not be chosen; the result is that of the full count).
#include "rpk/registration/global_ransac.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rpk/core/error.hpp"
#include "rpk/core/parallel.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/core/umeyama.hpp"
#include "registration/internal/global_result.hpp"

namespace rpk::registration {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Least-squares rigid transform t ~ R s + p of n pairs (rpk::umeyama without scale); false when degenerate.
bool kabsch(const Eigen::Vector3d* s, const Eigen::Vector3d* t, std::size_t n, Isometry3d& T) {
  const auto S = umeyama(std::span<const Eigen::Vector3d>(s, n), std::span<const Eigen::Vector3d>(t, n));
  if (!S) return false;
  T = S->rigid();
  return T.matrix().allFinite();
}

struct Hypothesis {
  std::size_t inliers = 0;
  double error = std::numeric_limits<double>::infinity();
  std::int64_t iteration = -1;
  Isometry3d T = Isometry3d::Identity();
  bool better_than(const Hypothesis& o) const {
    if (iteration < 0) return false;
    if (o.iteration < 0) return true;
    if (inliers != o.inliers) return inliers > o.inliers;
    if (error != o.error) return error < o.error;
    return iteration < o.iteration;
  }
};

}  // namespace

GlobalRegistrationResult ransac_registration(const PointCloud& source, const PointCloud& target,
                                             const std::vector<Correspondence>& corr, const RansacSettings& s) {
  Timer total;
  if (source.empty() || target.empty()) throw InvalidArgument("ransac_registration: a cloud is empty");
  if (s.sample_size < 3) throw InvalidArgument("ransac_registration: sample_size must be >= 3");
  if (!(s.max_correspondence_distance > 0.0)) throw InvalidArgument("ransac_registration: max_correspondence_distance must be > 0 [m]");
  if (!(s.confidence > 0.0 && s.confidence < 1.0)) throw InvalidArgument("ransac_registration: confidence must be in (0, 1)");
  if (s.edge_length_ratio < 0.0 || s.edge_length_ratio >= 1.0) throw InvalidArgument("ransac_registration: edge_length_ratio must be in [0, 1)");
  const bool normal_check = s.max_normal_angle < 180.0;
  if (normal_check && (!source.has_normals() || !target.has_normals()))
    throw InvalidArgument("ransac_registration: the normal checker needs normals on both clouds");
  for (const auto& c : corr)
    if (c.source >= source.size() || c.target >= target.size())
      throw InvalidArgument("ransac_registration: correspondence index out of range (" + std::to_string(c.source) + ", " +
                            std::to_string(c.target) + ")");
  GlobalRegistrationResult res;
  res.num_correspondences = corr.size();
  const std::size_t m = corr.size();
  const std::size_t n = std::size_t(s.sample_size);
  if (m < std::max<std::size_t>(n, std::size_t(std::max(0, s.min_inliers)))) {
    res.message = "too few correspondences (" + std::to_string(m) + ")";
    res.timings.total = res.timings.solve = total.seconds();
    return res;
  }
  std::vector<Eigen::Vector3d> sp(m), tp(m);
  for (std::size_t i = 0; i < m; ++i) {
    sp[i] = source.positions[corr[i].source].cast<double>();
    tp[i] = target.positions[corr[i].target].cast<double>();
  }
  // Float structure-of-arrays copies for the inlier count, padded to whole blocks of kBlock with pairs
  // that are never inliers (target at 1e30: the squared distance overflows to +inf), so the count runs
  // in 8 independent lanes that vectorize without reassociating a sum.
  constexpr std::size_t kBlock = 64, kLanes = 8;
  const std::size_t m_padded = (m + kBlock - 1) / kBlock * kBlock;
  std::vector<float> sx(m_padded, 0.0f), sy(m_padded, 0.0f), sz(m_padded, 0.0f), tx(m_padded, 1e30f), ty(m_padded, 1e30f),
      tz(m_padded, 1e30f);
  for (std::size_t i = 0; i < m; ++i) {
    const Eigen::Vector3f& a = source.positions[corr[i].source];
    const Eigen::Vector3f& b = target.positions[corr[i].target];
    sx[i] = a.x(), sy[i] = a.y(), sz[i] = a.z();
    tx[i] = b.x(), ty[i] = b.y(), tz[i] = b.z();
  }
  const double gate2 = s.max_correspondence_distance * s.max_correspondence_distance;
  const float gate2f = float(gate2);
  const double cos_gate = std::cos(std::clamp(s.max_normal_angle, 0.0, 180.0) * kPi / 180.0);
  const double log_fail = std::log(1.0 - s.confidence);

  // Scores hypothesis `it`. `bound` = the best inlier count of the batches before this one: once a
  // hypothesis cannot reach it even if every remaining pair were an inlier, it cannot become the best
  // hypothesis, so its count stops there (exact: the chosen hypothesis and the stopping point are those
  // of the full count).
  auto evaluate = [&](std::int64_t it, std::size_t bound) {
    Hypothesis h;
    std::size_t idx[16];
    const std::size_t k = std::min<std::size_t>(n, 16);
    std::uint64_t state = splitmix64(s.seed ^ (std::uint64_t(it) * 0xD1B54A32D192ED03ull));
    for (std::size_t a = 0; a < k; ++a) {
      for (int tries = 0;; ++tries) {
        state = splitmix64(state);
        idx[a] = std::size_t(state % m);
        bool dup = false;
        for (std::size_t b = 0; b < a; ++b) dup = dup || idx[b] == idx[a];
        if (!dup) break;
        if (tries > 32) return h;
      }
    }
    // Edge-length checker: the sample's pairwise distances must agree in both clouds.
    if (s.edge_length_ratio > 0.0)
      for (std::size_t a = 0; a < k; ++a)
        for (std::size_t b = a + 1; b < k; ++b) {
          const double ds = (sp[idx[a]] - sp[idx[b]]).norm(), dt = (tp[idx[a]] - tp[idx[b]]).norm();
          if (ds < s.edge_length_ratio * dt || dt < s.edge_length_ratio * ds) return h;
        }
    Eigen::Vector3d ss[16], ts[16];
    for (std::size_t a = 0; a < k; ++a) {
      ss[a] = sp[idx[a]];
      ts[a] = tp[idx[a]];
    }
    Isometry3d T;
    if (!kabsch(ss, ts, k, T)) return h;
    if (s.check_distance)
      for (std::size_t a = 0; a < k; ++a)
        if ((T * ss[a] - ts[a]).squaredNorm() > gate2) return h;
    if (normal_check)
      for (std::size_t a = 0; a < k; ++a) {
        const Eigen::Vector3d ns = T.linear() * source.normals[corr[idx[a]].source].cast<double>();
        const Eigen::Vector3d nt = target.normals[corr[idx[a]].target].cast<double>();
        if (!(ns.dot(nt) >= cos_gate)) return h;
      }
    const Eigen::Matrix3f R = T.linear().cast<float>();
    const Eigen::Vector3f t = T.translation().cast<float>();
    std::size_t count = 0;
    float err = 0.0f;
    for (std::size_t b = 0; b < m_padded; b += kBlock) {
      std::int32_t lane_count[kLanes] = {};
      float lane_err[kLanes] = {};
      for (std::size_t i0 = b; i0 < b + kBlock; i0 += kLanes)
        for (std::size_t l = 0; l < kLanes; ++l) {
          const std::size_t i = i0 + l;
          const float dx = R(0, 0) * sx[i] + R(0, 1) * sy[i] + R(0, 2) * sz[i] + t.x() - tx[i];
          const float dy = R(1, 0) * sx[i] + R(1, 1) * sy[i] + R(1, 2) * sz[i] + t.y() - ty[i];
          const float dz = R(2, 0) * sx[i] + R(2, 1) * sy[i] + R(2, 2) * sz[i] + t.z() - tz[i];
          const float d2 = dx * dx + dy * dy + dz * dz;
          const bool inlier = d2 <= gate2f;
          lane_count[l] += inlier ? 1 : 0;
          lane_err[l] += inlier ? d2 : 0.0f;
        }
      for (std::size_t l = 0; l < kLanes; ++l) {
        count += std::size_t(lane_count[l]);
        err += lane_err[l];
      }
      const std::size_t seen = std::min(m, b + kBlock);
      if (count + (m - seen) < bound) return h;
    }
    h.inliers = count;
    h.error = double(err);
    h.iteration = it;
    h.T = T;
    return h;
  };

  Hypothesis best;
  std::int64_t done = 0;
  std::int64_t budget = s.max_iterations;
  const std::int64_t batch = 512;
  while (done < budget) {
    const std::int64_t this_batch = std::min(batch, budget - done);
    const Hypothesis hb = parallel_reduce(
        std::size_t(this_batch), Hypothesis{},
        [&, bound = best.inliers](std::size_t b, std::size_t e) {
          Hypothesis local;
          for (std::size_t i = b; i < e; ++i) {
            const Hypothesis h = evaluate(done + std::int64_t(i), bound);
            if (h.better_than(local)) local = h;
          }
          return local;
        },
        [](Hypothesis a, const Hypothesis& b) { return b.better_than(a) ? b : a; }, {s.num_threads, 32});
    done += this_batch;
    if (hb.better_than(best)) best = hb;
    if (best.iteration >= 0 && best.inliers >= n) {
      // k = log(1 - p) / log(1 - w^n)
      const double w = double(best.inliers) / double(m);
      const double pw = std::pow(w, double(n));
      if (pw >= 1.0) break;
      const double k = log_fail / std::log(1.0 - pw);
      if (std::isfinite(k) && double(done) >= k) break;
    }
  }
  res.iterations = int(done);
  if (best.iteration < 0 || best.inliers < std::size_t(std::max(0, s.min_inliers))) {
    res.message = best.iteration < 0 ? "no hypothesis passed the checkers" : "best hypothesis has too few inliers (" + std::to_string(best.inliers) + ")";
    res.timings.solve = res.timings.total = total.seconds();
    return res;
  }
  // Refit on all inlier correspondences.
  Isometry3d T = best.T;
  std::vector<Eigen::Vector3d> in_s, in_t;
  for (int r = 0; r < std::max(0, s.refine_iterations); ++r) {
    in_s.clear();
    in_t.clear();
    for (std::size_t i = 0; i < m; ++i)
      if ((T * sp[i] - tp[i]).squaredNorm() <= gate2) {
        in_s.push_back(sp[i]);
        in_t.push_back(tp[i]);
      }
    Isometry3d Tn;
    if (in_s.size() < 3 || !kabsch(in_s.data(), in_t.data(), in_s.size(), Tn)) break;
    T = Tn;
  }
  registration_internal::fill_global_result(res, source, target, sp, tp, T, s.max_correspondence_distance, s.num_threads);
  res.success = true;
  res.message = "ok";
  res.timings.solve = res.timings.total = total.seconds();
  return res;
}

}  // namespace rpk::registration
