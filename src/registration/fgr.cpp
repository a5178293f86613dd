// Fast Global Registration (Zhou, Park & Koltun 2016); see fgr.hpp. The pose is updated by Gauss-Newton
// steps on the line-process objective, Eq. (6)-(8), linearized about the correspondences' centroid.
#include "rpk/registration/fgr.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Cholesky>

#include "rpk/core/error.hpp"
#include "rpk/core/parallel.hpp"
#include "rpk/core/timer.hpp"
#include "registration/internal/global_result.hpp"

namespace rpk::registration {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Index k of draw d in [0, m), from splitmix64(seed, d, k): a counter-based stream without generator
/// state, so draws can be made in any order and in parallel, and an index is only hashed when needed.
std::uint64_t draw_index(std::uint64_t key, std::uint64_t k, std::uint64_t m) {
  return ((splitmix64(key + k * 0xA0761D6478BD642Full) >> 32) * m) >> 32;  // multiply-shift, m < 2^32
}

/// The key of draw d; seed_key = splitmix64(seed).
std::uint64_t draw_key(std::uint64_t seed_key, std::uint64_t d) { return seed_key ^ (d * 0xD1B54A32D192ED03ull); }

/// Tuple test of Zhou et al. 2016, Sec. 3.1: draw random triples of correspondences and keep the
/// members of those whose three edge lengths agree between the clouds within tuple_scale
/// (tau < |p_i - p_j| / |q_i - q_j| < 1 / tau), until max_tuples pass or max_tuples x 100 draws. Edges
/// are compared squared (tau^2 |q|^2 < |p|^2 < |q|^2 / tau^2: the same test without square roots).
/// Draws are tested in parallel in fixed chunks and accepted in draw order, so the kept set is the one
/// of the sequential loop for any thread count.
std::vector<std::uint8_t> tuple_test(const PointCloud& source, const PointCloud& target, const std::vector<Correspondence>& corr,
                                     const FgrSettings& s) {
  const std::size_t m = corr.size();
  std::vector<Eigen::Vector3f> ps(m), pt(m);
  for (std::size_t i = 0; i < m; ++i) {
    ps[i] = source.positions[corr[i].source];
    pt[i] = target.positions[corr[i].target];
  }
  const float lo = float(s.tuple_scale * s.tuple_scale), hi = float(1.0 / (s.tuple_scale * s.tuple_scale));
  auto edge_agrees = [&](std::uint64_t a, std::uint64_t b) {
    const float ds = (ps[a] - ps[b]).squaredNorm(), dt = (pt[a] - pt[b]).squaredNorm();
    return ds > 0.0f && dt > 0.0f && ds >= lo * dt && ds <= hi * dt;
  };
  using Triple = std::array<std::uint32_t, 3>;
  const std::size_t max_tuples = std::size_t(std::max(1, s.max_tuples));
  const std::uint64_t draws = std::uint64_t(max_tuples) * 100;
  const std::uint64_t seed_key = splitmix64(s.seed);
  constexpr std::uint64_t kChunk = 4096, kChunksPerRound = 8;
  std::vector<std::uint8_t> keep(m, 0);
  std::size_t accepted = 0;
  std::vector<std::vector<Triple>> passed(kChunksPerRound);
  for (std::uint64_t round_begin = 0; round_begin < draws && accepted < max_tuples; round_begin += kChunk * kChunksPerRound) {
    parallel_for(
        kChunksPerRound,
        [&](std::size_t cb, std::size_t ce) {
          for (std::size_t c = cb; c < ce; ++c) {
            passed[c].clear();
            const std::uint64_t b = std::min(draws, round_begin + c * kChunk), e = std::min(draws, b + kChunk);
            for (std::uint64_t d = b; d < e; ++d) {
              // The first edge rejects most draws, so the third index is only drawn after it passes.
              const std::uint64_t key = draw_key(seed_key, d);
              const std::uint64_t i0 = draw_index(key, 0, m), i1 = draw_index(key, 1, m);
              if (i0 == i1 || !edge_agrees(i0, i1)) continue;
              const std::uint64_t i2 = draw_index(key, 2, m);
              if (i2 == i0 || i2 == i1 || !edge_agrees(i1, i2) || !edge_agrees(i2, i0)) continue;
              passed[c].push_back({std::uint32_t(i0), std::uint32_t(i1), std::uint32_t(i2)});
            }
          }
        },
        {s.num_threads, 1});
    for (std::size_t c = 0; c < kChunksPerRound && accepted < max_tuples; ++c)
      for (std::size_t k = 0; k < passed[c].size() && accepted < max_tuples; ++k, ++accepted)
        for (std::uint32_t i : passed[c][k]) keep[i] = 1;
  }
  return keep;
}

}  // namespace

GlobalRegistrationResult fgr_registration(const PointCloud& source, const PointCloud& target,
                                          const std::vector<Correspondence>& corr_in, const FgrSettings& s) {
  Timer total;
  if (source.empty() || target.empty()) throw InvalidArgument("fgr_registration: a cloud is empty");
  if (!(s.max_correspondence_distance > 0.0)) throw InvalidArgument("fgr_registration: max_correspondence_distance must be > 0 [m]");
  if (!(s.division_factor > 1.0)) throw InvalidArgument("fgr_registration: division_factor must be > 1");
  if (!(s.tuple_scale > 0.0 && s.tuple_scale < 1.0)) throw InvalidArgument("fgr_registration: tuple_scale must be in (0, 1)");
  for (const auto& c : corr_in)
    if (c.source >= source.size() || c.target >= target.size())
      throw InvalidArgument("fgr_registration: correspondence index out of range");
  GlobalRegistrationResult res;

  // Tuple test (Sec. 3.1): keep correspondences that appear in a triple with consistent edge lengths.
  std::vector<Correspondence> corr;
  if (s.tuple_test && corr_in.size() >= 3) {
    const std::vector<std::uint8_t> keep = tuple_test(source, target, corr_in, s);
    for (std::size_t i = 0; i < corr_in.size(); ++i)
      if (keep[i]) corr.push_back(corr_in[i]);
  } else {
    corr = corr_in;
  }
  res.num_correspondences = corr.size();
  const std::size_t m = corr.size();
  if (m < std::size_t(std::max(3, s.min_correspondences))) {
    res.message = "too few correspondences after the tuple test (" + std::to_string(m) + ")";
    res.timings.solve = res.timings.total = total.seconds();
    return res;
  }
  std::vector<Eigen::Vector3d> sp(m), tp(m);
  Eigen::Vector3d cs = Eigen::Vector3d::Zero(), ct = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < m; ++i) {
    sp[i] = source.positions[corr[i].source].cast<double>();
    tp[i] = target.positions[corr[i].target].cast<double>();
    cs += sp[i];
    ct += tp[i];
  }
  cs /= double(m);
  ct /= double(m);
  double diameter = 0.0;
  for (std::size_t i = 0; i < m; ++i) diameter = std::max({diameter, (sp[i] - cs).norm(), (tp[i] - ct).norm()});
  // Start with the source centroid on the target centroid; mu starts at the squared scene scale.
  Isometry3d T = Isometry3d::Identity();
  T.translation() = ct - cs;
  double mu = std::max(diameter * diameter, s.max_correspondence_distance * s.max_correspondence_distance);
  const double mu_min = s.max_correspondence_distance * s.max_correspondence_distance;

  struct Acc {
    Matrix6d H = Matrix6d::Zero();
    Vector6d b = Vector6d::Zero();
  };
  int it = 0;
  for (; it < s.max_iterations; ++it) {
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    const Eigen::Vector3d c = R * cs + t;
    const Acc acc = parallel_reduce(
        m, Acc{},
        [&](std::size_t b, std::size_t e) {
          Acc a;
          for (std::size_t i = b; i < e; ++i) {
            const Eigen::Vector3d q = R * sp[i] + t;
            const Eigen::Vector3d r = q - tp[i];
            const double l = mu / (mu + r.squaredNorm());
            const double w = l * l;  // Eq. (6): optimal line process of the scaled Geman-McClure penalty
            const Eigen::Vector3d qc = q - c;
            const Eigen::Matrix3d K = skew(qc);
            a.H.topLeftCorner<3, 3>() += w * Eigen::Matrix3d::Identity();
            a.H.topRightCorner<3, 3>() -= w * K;
            a.H.bottomLeftCorner<3, 3>() += w * K;
            a.H.bottomRightCorner<3, 3>() -= w * K * K;
            a.b.head<3>() += w * r;
            a.b.tail<3>() += w * qc.cross(r);
          }
          return a;
        },
        [](Acc x, const Acc& y) {
          x.H += y.H;
          x.b += y.b;
          return x;
        },
        {s.num_threads, 256});
    Eigen::LDLT<Matrix6d> ldlt(acc.H);
    const Vector6d xi = ldlt.solve(-acc.b);
    if (ldlt.info() != Eigen::Success || !xi.allFinite()) break;
    Isometry3d Tc = Isometry3d::Identity();
    Tc.translation() = c;
    T = Tc * se3_exp(xi) * Tc.inverse() * T;
    if (it % 4 == 3 && mu > mu_min) mu = std::max(mu_min, mu / s.division_factor);  // graduated non-convexity
  }
  res.iterations = it;
  const std::size_t inl = registration_internal::fill_global_result(res, source, target, sp, tp, T, s.max_correspondence_distance,
                                                                    s.num_threads);
  res.success = inl >= std::size_t(std::max(3, s.min_correspondences));
  res.message = res.success ? "ok" : "too few correspondences agree with the result (" + std::to_string(inl) + ")";
  res.timings.solve = res.timings.total = total.seconds();
  return res;
}

}  // namespace rpk::registration
