// Fast Global Registration (Zhou, Park & Koltun 2016); see fgr.hpp. The pose is updated by Gauss-Newton
// steps on the line-process objective, Eq. (6)-(8), linearized about the correspondences' centroid.
#include "rpk/registration/fgr.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "rpk/core/error.hpp"
#include "rpk/core/parallel.hpp"
#include "rpk/core/random.hpp"
#include "rpk/core/timer.hpp"
#include "registration/internal/global_result.hpp"

namespace rpk::registration {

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
    Rng rng(s.seed);
    std::vector<std::uint8_t> keep(corr_in.size(), 0);
    const std::int64_t m = std::int64_t(corr_in.size());
    int accepted = 0;
    const std::int64_t draws = std::int64_t(std::max(1, s.max_tuples)) * 100;
    auto sp = [&](std::int64_t i) { return source.positions[corr_in[std::size_t(i)].source]; };
    auto tp = [&](std::int64_t i) { return target.positions[corr_in[std::size_t(i)].target]; };
    for (std::int64_t d = 0; d < draws && accepted < s.max_tuples; ++d) {
      const std::int64_t a = rng.uniform_int(0, m - 1), b = rng.uniform_int(0, m - 1), c = rng.uniform_int(0, m - 1);
      if (a == b || b == c || a == c) continue;
      bool ok = true;
      const std::int64_t pairs[3][2] = {{a, b}, {b, c}, {c, a}};
      for (const auto& p : pairs) {
        const double ds = (sp(p[0]) - sp(p[1])).norm(), dt = (tp(p[0]) - tp(p[1])).norm();
        if (!(ds > 0.0 && dt > 0.0)) { ok = false; break; }
        const double r = ds / dt;
        if (r < s.tuple_scale || r > 1.0 / s.tuple_scale) { ok = false; break; }
      }
      if (!ok) continue;
      keep[std::size_t(a)] = keep[std::size_t(b)] = keep[std::size_t(c)] = 1;
      ++accepted;
    }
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
