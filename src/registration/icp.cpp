// The 3D ICP family (see icp.hpp for the papers). One iteration: move the source by T, associate
// (k-d tree or projective), gate (distance, normal angle, mutual, trimming), weight by the robust kernel,
// accumulate the normal equations in double with a deterministic parallel reduction, solve in the
// well-constrained subspace, and update T <- exp(xi) T with the rotation taken about the source centroid.
#include "rpk/registration/icp.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "rpk/core/error.hpp"
#include "rpk/core/parallel.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "registration/internal/cached_nearest.hpp"
#include "registration/internal/finite_points.hpp"
#include "registration/internal/morton_order.hpp"

namespace rpk::registration {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Row6 = Eigen::Matrix<double, 1, 6>;
using Mat36 = Eigen::Matrix<double, 3, 6>;

bool needs_target_normals(IcpCost c) {
  return c == IcpCost::point_to_plane || c == IcpCost::symmetric_point_to_plane || c == IcpCost::colored;
}
bool needs_source_normals(const IcpSettings& s) {
  return s.cost == IcpCost::symmetric_point_to_plane || s.max_normal_angle < 180.0;
}

/// Source-side data: finite points and the attributes the cost needs.
struct SourceData {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Matrix3f> covariances;
  std::vector<float> intensities;
  std::unique_ptr<KdTree> tree;  // for the mutual check and source covariances / normals
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double radius = 1.0;  // RMS distance to the centroid: the length that turns radians into metres
};

SourceData prepare_source(const PointCloud& cloud, const IcpSettings& s) {
  // The finite points in Z-order: consecutive correspondence searches then start near each other in the
  // target tree (about a third fewer cycles per search than in scan order). Results carry no per-point
  // data, so the order is invisible except for the summation order of the normal equations.
  const std::vector<std::size_t> keep =
      registration_internal::morton_order(cloud.positions, registration_internal::finite_point_indices(cloud, "icp: the source cloud"));
  SourceData src;
  PointCloud finite = select(cloud, keep);
  finite.width = finite.height = 0;

  const bool need_tree = s.mutual || s.cost == IcpCost::generalized ||
                         (needs_source_normals(s) && !finite.has_normals());
  if (need_tree) src.tree = std::make_unique<KdTree>(finite.positions, KdTreeSettings{16, s.num_threads});
  if (needs_source_normals(s) && !finite.has_normals()) {
    if (!s.estimate_normals)
      throw InvalidArgument(std::string("icp: ") + (s.cost == IcpCost::symmetric_point_to_plane ? "the symmetric cost" : "the normal-angle gate") +
                            " needs source normals but the cloud has none (set estimate_normals / pass --estimate-normals)");
    NormalSettings ns;
    ns.k = s.normal_neighbors;
    ns.compute_curvature = false;
    ns.num_threads = s.num_threads;
    estimate_normals(finite, *src.tree, ns);
  }
  if (s.cost == IcpCost::generalized)
    src.covariances = gicp_covariances(finite, *src.tree, s.covariance_neighbors, s.covariance_epsilon, s.num_threads);
  if (s.cost == IcpCost::colored) {
    if (!finite.has_colors()) throw InvalidArgument("icp: coloured ICP needs source colours, the cloud has none");
    src.intensities = color_intensities(finite);
  }
  for (const auto& p : finite.positions) src.centroid += p.cast<double>();
  src.centroid /= double(finite.size());
  double r2 = 0.0;
  for (const auto& p : finite.positions) r2 += (p.cast<double>() - src.centroid).squaredNorm();
  src.radius = std::max(1e-9, std::sqrt(r2 / double(finite.size())));
  if (finite.has_normals()) src.normals = std::move(finite.normals);
  src.points = std::move(finite.positions);
  return src;
}

struct Accumulator {
  Matrix6d H = Matrix6d::Zero();
  Vector6d b = Vector6d::Zero();
  double squared_distance_sum = 0.0;
  std::size_t count = 0;
  // Closed-form point-to-point: weighted sums of centred source / target points.
  double w_sum = 0.0;
  Eigen::Vector3d s_sum = Eigen::Vector3d::Zero(), t_sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ts_sum = Eigen::Matrix3d::Zero();

  Accumulator& operator+=(const Accumulator& o) {
    H += o.H;
    b += o.b;
    squared_distance_sum += o.squared_distance_sum;
    count += o.count;
    w_sum += o.w_sum;
    s_sum += o.s_sum;
    t_sum += o.t_sum;
    ts_sum += o.ts_sum;
    return *this;
  }
};

/// Per-call buffers, allocated once per level and reused every iteration.
struct Workspace {
  std::vector<Eigen::Vector3f> moved, moved_normals;
  std::vector<std::int32_t> match;  // target index or -1
  std::vector<float> squared_distance;
  std::vector<float> kernel_residual;
  std::vector<double> scratch;
  registration_internal::CachedNearest nearest;  // k-d tree answers reused while provably unchanged
  void resize(std::size_t n, bool normals) {
    nearest.reset(n);
    moved.resize(n);
    if (normals) moved_normals.resize(n);
    match.resize(n);
    squared_distance.resize(n);
    kernel_residual.resize(n);
    scratch.reserve(n);
  }
};

/// Rotations in metres at the source radius: S = diag(1, 1, 1, 1/L, 1/L, 1/L) so that S H S is balanced.
Vector6d scaling(double L) {
  Vector6d s;
  s << 1, 1, 1, 1.0 / L, 1.0 / L, 1.0 / L;
  return s;
}

/// Solves H xi = -b in the span of the well-constrained eigen-directions of the balanced Hessian.
Vector6d solve_constrained(const Matrix6d& H, const Vector6d& b, double L, double threshold) {
  const Vector6d s = scaling(L);
  const Matrix6d Hs = s.asDiagonal() * H * s.asDiagonal();
  const Vector6d bs = s.asDiagonal() * b;
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(Hs);
  const Vector6d lambda = es.eigenvalues();
  const double lmax = lambda.maxCoeff();
  Vector6d xs = Vector6d::Zero();
  if (!(lmax > 0.0)) return xs;
  for (int k = 0; k < 6; ++k) {
    if (lambda[k] <= threshold * lmax) continue;  // degenerate direction: leave it alone
    const Vector6d v = es.eigenvectors().col(k);
    xs -= v * (v.dot(bs) / lambda[k]);
  }
  return s.asDiagonal() * xs;
}

/// Degenerate directions (unit vectors in [rho; phi], rotation about the source centroid) of H.
std::vector<Vector6d> degenerate_directions(const Matrix6d& H, double L, double threshold) {
  std::vector<Vector6d> out;
  const Vector6d s = scaling(L);
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(s.asDiagonal() * H * s.asDiagonal());
  const double lmax = es.eigenvalues().maxCoeff();
  if (!(lmax > 0.0)) {
    for (int k = 0; k < 6; ++k) out.push_back(Vector6d::Unit(k));
    return out;
  }
  for (int k = 0; k < 6; ++k)
    if (es.eigenvalues()[k] <= threshold * lmax) {
      Vector6d v = s.asDiagonal() * es.eigenvectors().col(k);
      out.push_back(v.normalized());
    }
  return out;
}

Isometry3d about_point(const Vector6d& xi, const Eigen::Vector3d& c) {
  Isometry3d Tc = Isometry3d::Identity();
  Tc.translation() = c;
  return Tc * se3_exp(xi) * Tc.inverse();
}

class IcpRunner {
 public:
  IcpRunner(const SourceData& src, const RegistrationTarget& tgt, const IcpSettings& s) : src_(src), tgt_(tgt), s_(s) {
    par_ = ParallelSettings{s.num_threads, 512};
    ws_.resize(src.points.size(), !src.normals.empty());
    if (s.correspondence == CorrespondenceMode::projective && !tgt.has_pixel_grid())
      throw InvalidArgument("icp: projective association needs an organized target cloud and IcpSettings::target_camera");
    if (needs_target_normals(s.cost) && !tgt.has_normals()) throw InvalidArgument("icp: the cost needs target normals");
    if (s.cost == IcpCost::generalized && !tgt.has_covariances()) throw InvalidArgument("icp: GICP needs target covariances");
    if (s.cost == IcpCost::colored && !tgt.has_color_gradients()) throw InvalidArgument("icp: coloured ICP needs target colour gradients");
    if (s.max_normal_angle < 180.0 && !tgt.has_normals()) throw InvalidArgument("icp: the normal-angle gate needs target normals");
    cos_gate_ = std::cos(std::clamp(s.max_normal_angle, 0.0, 180.0) * kPi / 180.0);
  }

  /// Runs up to max_iterations from T; returns the number of iterations done.
  int run(Isometry3d& T, double max_distance, int max_iterations, RegistrationResult& res) {
    double gate = max_distance;
    double prev_fitness = -1.0, prev_rmse = -1.0;
    int it = 0;
    Isometry3d T_two_back = T, T_one_back = T;
    res.converged = false;
    res.message = "reached max_iterations";
    final_gate_ = gate;
    for (; it < max_iterations; ++it) {
      final_gate_ = gate;
      Timer tc;
      const std::size_t valid = associate(T, gate);
      res.timings.correspondences += tc.seconds();
      if (valid < std::size_t(std::max(1, s_.min_correspondences))) {
        res.message = "too few correspondences (" + std::to_string(valid) + ") within " + std::to_string(gate) + " m";
        return it;
      }
      Timer ts;
      const Accumulator acc = accumulate(T);
      const double fitness = double(acc.count) / double(src_.points.size());
      const double rmse = std::sqrt(acc.squared_distance_sum / double(std::max<std::size_t>(1, acc.count)));
      const Eigen::Vector3d c = T * src_.centroid;
      Isometry3d dT;
      Vector6d xi;
      if (s_.cost == IcpCost::point_to_point) {
        dT = closed_form(acc, c);
        xi = se3_log(dT);
      } else {
        xi = solve_constrained(acc.H, acc.b, src_.radius, s_.degeneracy_threshold);
        dT = about_point(xi, c);
      }
      if (xi.allFinite()) {
        T_two_back = T_one_back;
        T_one_back = T;
        T = dT * T;
      }
      res.timings.solve += ts.seconds();
      // A nearest neighbour flipping back and forth makes a 2-cycle: T_k+1 == T_k-1. That is converged too.
      const Isometry3d cycle = T * T_two_back.inverse();
      const bool two_cycle = it >= 2 && cycle.translation().norm() < s_.translation_tolerance &&
                             rotation_angle(cycle) < s_.rotation_tolerance;
      const bool small_step = dT.translation().norm() < s_.translation_tolerance && rotation_angle(dT) < s_.rotation_tolerance;
      const bool fitness_flat = prev_fitness >= 0.0 && std::abs(fitness - prev_fitness) <= s_.relative_fitness * std::max(fitness, 1e-12);
      const double rmse_change = std::abs(rmse - prev_rmse);
      const bool flat = fitness_flat && (rmse_change <= s_.relative_rmse * std::max(rmse, 1e-12) || rmse_change < s_.absolute_rmse);
      prev_fitness = fitness;
      prev_rmse = rmse;
      if (!xi.allFinite()) {
        res.message = "non-finite update";
        return it + 1;
      }
      if (small_step || flat || two_cycle) {
        res.converged = true;
        res.message = small_step ? "converged (pose change below tolerance)"
                      : flat     ? "converged (fitness and rmse stopped changing)"
                                 : "converged (correspondences alternate between two sets)";
        return it + 1;
      }
      gate = std::max(s_.min_correspondence_distance, gate * s_.distance_shrink_factor);
    }
    return it;
  }

  double final_gate() const { return final_gate_; }

  /// Final statistics, information matrix and degeneracy at T with gate `max_distance`.
  void evaluate(const Isometry3d& T, double max_distance, RegistrationResult& res) {
    const std::size_t valid = associate(T, max_distance, /*for_evaluation=*/true);
    const Eigen::Vector3d c = T * src_.centroid;
    struct Info {
      Matrix6d I = Matrix6d::Zero(), Ic = Matrix6d::Zero();
      double d2 = 0.0;
      Info& operator+=(const Info& o) { I += o.I; Ic += o.Ic; d2 += o.d2; return *this; }
    };
    const bool plane = tgt_.has_normals();
    const Info info = parallel_reduce(
        src_.points.size(), Info{},
        [&](std::size_t b, std::size_t e) {
          Info loc;
          for (std::size_t i = b; i < e; ++i) {
            const std::int32_t j = ws_.match[i];
            if (j < 0) continue;
            const Eigen::Vector3d q = ws_.moved[i].cast<double>();
            loc.d2 += ws_.squared_distance[i];
            const Eigen::Vector3f& nf = plane ? tgt_.cloud().normals[std::size_t(j)] : ws_.moved[i];
            if (plane && nf.allFinite()) {
              const Eigen::Vector3d n = nf.cast<double>();
              Row6 J, Jc;
              J << n.transpose(), q.cross(n).transpose();
              Jc << n.transpose(), (q - c).cross(n).transpose();
              loc.I.noalias() += J.transpose() * J;
              loc.Ic.noalias() += Jc.transpose() * Jc;
            } else {
              Mat36 J, Jc;
              J << Eigen::Matrix3d::Identity(), -skew(q);
              Jc << Eigen::Matrix3d::Identity(), -skew(q - c);
              loc.I.noalias() += J.transpose() * J;
              loc.Ic.noalias() += Jc.transpose() * Jc;
            }
          }
          return loc;
        },
        [](Info a, const Info& b) { return a += b; }, par_);
    res.num_inliers = valid;
    res.fitness = double(valid) / double(src_.points.size());
    res.rmse = valid ? std::sqrt(info.d2 / double(valid)) : 0.0;
    res.information = info.I;
    res.degenerate_directions = valid >= 3 ? degenerate_directions(info.Ic, src_.radius, s_.degeneracy_threshold)
                                           : std::vector<Vector6d>{Vector6d::Unit(0), Vector6d::Unit(1), Vector6d::Unit(2),
                                                                   Vector6d::Unit(3), Vector6d::Unit(4), Vector6d::Unit(5)};
    res.degenerate = !res.degenerate_directions.empty();
  }

 private:
  /// Moves the source, finds and gates correspondences; returns how many are valid.
  std::size_t associate(const Isometry3d& T, double gate, bool for_evaluation = false) {
    const Eigen::Matrix3f R = T.linear().cast<float>();
    const Eigen::Vector3f t = T.translation().cast<float>();
    const Isometry3d T_inv = T.inverse();
    const Eigen::Matrix3f Ri = T_inv.linear().cast<float>();
    const Eigen::Vector3f ti = T_inv.translation().cast<float>();
    const float gate2 = float(gate * gate);
    const bool use_normals = !src_.normals.empty();
    const bool need_tn = needs_target_normals(s_.cost);
    const bool normal_gate = s_.max_normal_angle < 180.0;
    const bool mutual = s_.mutual && !for_evaluation;
    const auto& tpts = tgt_.cloud().positions;
    const bool tgt_normals = tgt_.has_normals();
    const bool plane_residual = s_.cost == IcpCost::point_to_plane || s_.cost == IcpCost::symmetric_point_to_plane ||
                                s_.cost == IcpCost::colored;
    const std::size_t n = src_.points.size();
    const auto count = parallel_reduce(
        n, std::size_t(0),
        [&](std::size_t b, std::size_t e) {
          std::size_t local = 0;
          const float gate_f = float(gate);
          const bool nearest = s_.correspondence == CorrespondenceMode::nearest_neighbor;
          for (std::size_t i = b; i < e; ++i) {
            ws_.moved[i] = R * src_.points[i] + t;
            if (use_normals) ws_.moved_normals[i] = R * src_.normals[i];
          }
          // The whole chunk at once (consecutive Morton-ordered queries): the nearest target point or -1.
          if (nearest) ws_.nearest.find_all(tgt_.tree(), tpts, b, ws_.moved.data() + b, e - b, gate_f, ws_.match.data() + b);
          for (std::size_t i = b; i < e; ++i) {
            const Eigen::Vector3f q = ws_.moved[i];
            std::int32_t j = -1;
            if (nearest) {
              j = ws_.match[i];
              ws_.match[i] = -1;
              if (j < 0) continue;
            } else {
              ws_.match[i] = -1;
              const auto px = tgt_.camera()->project(q.cast<double>());
              if (!px) continue;
              const int u = int(std::lround((*px).x())), v = int(std::lround((*px).y()));
              if (u < 0 || v < 0 || u >= tgt_.camera()->width || v >= tgt_.camera()->height) continue;
              j = tgt_.pixel_to_index()[std::size_t(v) * std::size_t(tgt_.camera()->width) + std::size_t(u)];
              if (j < 0) continue;
            }
            const Eigen::Vector3f d = q - tpts[std::size_t(j)];
            const float d2 = d.squaredNorm();
            if (!(d2 <= gate2)) continue;
            if (need_tn || normal_gate) {
              const Eigen::Vector3f& nt = tgt_.cloud().normals[std::size_t(j)];
              if (!nt.allFinite()) continue;
              if (normal_gate) {
                const Eigen::Vector3f& ns = ws_.moved_normals[i];
                if (!ns.allFinite() || std::abs(double(ns.dot(nt))) < cos_gate_) continue;
              }
            }
            if (mutual) {
              Neighbor back{};
              if (!src_.tree->nearest(Ri * tpts[std::size_t(j)] + ti, back) || back.index != i) continue;
            }
            ws_.match[i] = j;
            ws_.squared_distance[i] = d2;
            ws_.kernel_residual[i] = plane_residual && tgt_normals ? std::abs(tgt_.cloud().normals[std::size_t(j)].dot(d))
                                                                   : std::sqrt(d2);
            ++local;
          }
          return local;
        },
        [](std::size_t a, std::size_t b) { return a + b; }, par_);
    if (for_evaluation) return count;
    std::size_t valid = count;
    // Trimmed ICP (Chetverikov et al. 2002): keep the trim_fraction closest pairs.
    if (s_.trim_fraction < 1.0 && valid > 0) {
      auto& sc = ws_.scratch;
      sc.clear();
      for (std::size_t i = 0; i < n; ++i)
        if (ws_.match[i] >= 0) sc.push_back(ws_.squared_distance[i]);
      const std::size_t keep = std::max<std::size_t>(1, std::size_t(std::floor(s_.trim_fraction * double(sc.size()))));
      std::nth_element(sc.begin(), sc.begin() + std::ptrdiff_t(keep - 1), sc.end());
      const float thr = float(sc[keep - 1]);
      valid = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (ws_.match[i] < 0) continue;
        if (ws_.squared_distance[i] > thr) ws_.match[i] = -1;
        else ++valid;
      }
    }
    kernel_scale_ = s_.kernel.scale;
    if (s_.kernel.kernel != RobustKernel::none && s_.kernel.adaptive_scale) {
      auto& sc = ws_.scratch;
      sc.clear();
      for (std::size_t i = 0; i < n; ++i)
        if (ws_.match[i] >= 0) sc.push_back(ws_.kernel_residual[i]);
      kernel_scale_ = adaptive_kernel_scale(s_.kernel.kernel, sc, s_.kernel.min_scale);
    }
    return valid;
  }

  Accumulator accumulate(const Isometry3d& T) {
    const Eigen::Vector3d c = T * src_.centroid;
    const Eigen::Matrix3d R = T.linear();
    const auto& tgt = tgt_.cloud();
    const double sqrt_geo = std::sqrt(std::clamp(s_.colored_lambda_geometric, 0.0, 1.0));
    const double sqrt_photo = std::sqrt(1.0 - std::clamp(s_.colored_lambda_geometric, 0.0, 1.0));
    return parallel_reduce(
        src_.points.size(), Accumulator{},
        [&](std::size_t b, std::size_t e) {
          Accumulator a;
          for (std::size_t i = b; i < e; ++i) {
            const std::int32_t jj = ws_.match[i];
            if (jj < 0) continue;
            const std::size_t j = std::size_t(jj);
            const Eigen::Vector3d q = ws_.moved[i].cast<double>();
            const Eigen::Vector3d p = tgt.positions[j].cast<double>();
            const Eigen::Vector3d d = q - p;
            const Eigen::Vector3d qc = q - c;
            const double w = robust_weight(s_.kernel.kernel, ws_.kernel_residual[i], kernel_scale_);
            a.squared_distance_sum += ws_.squared_distance[i];
            ++a.count;
            if (w <= 0.0) continue;
            switch (s_.cost) {
              case IcpCost::point_to_point: {
                const Eigen::Vector3d pc = p - c;
                a.w_sum += w;
                a.s_sum += w * qc;
                a.t_sum += w * pc;
                a.ts_sum.noalias() += w * pc * qc.transpose();
                [[fallthrough]];
              }
              case IcpCost::point_to_point_gauss_newton: {
                // r = q - p, J = [I, -[qc]x]; J^T J and J^T r written out.
                const Eigen::Matrix3d K = skew(qc);
                a.H.topLeftCorner<3, 3>() += w * Eigen::Matrix3d::Identity();
                a.H.topRightCorner<3, 3>().noalias() -= w * K;
                a.H.bottomLeftCorner<3, 3>().noalias() += w * K;  // (-K)^T = K
                a.H.bottomRightCorner<3, 3>().noalias() -= w * K * K;  // K^T K = -K K
                a.b.head<3>() += w * d;
                a.b.tail<3>() += w * qc.cross(d);  // (-K)^T d = K d = qc x d
                break;
              }
              case IcpCost::point_to_plane: {
                const Eigen::Vector3d nt = tgt.normals[j].cast<double>();
                Row6 J;
                J << nt.transpose(), qc.cross(nt).transpose();
                const double r = nt.dot(d);
                a.H.noalias() += w * J.transpose() * J;
                a.b.noalias() += w * r * J.transpose();
                break;
              }
              case IcpCost::symmetric_point_to_plane: {
                // r = (R n_s + n_t) . (q - p); derivative of both the point and the rotated normal.
                const Eigen::Vector3d nt = tgt.normals[j].cast<double>();
                Eigen::Vector3d an = ws_.moved_normals[i].cast<double>();
                if (!an.allFinite()) continue;
                if (an.dot(nt) < 0.0) an = -an;
                const Eigen::Vector3d m = an + nt;
                Row6 J;
                J << m.transpose(), (qc.cross(m) + an.cross(d)).transpose();
                const double r = m.dot(d);
                a.H.noalias() += w * J.transpose() * J;
                a.b.noalias() += w * r * J.transpose();
                break;
              }
              case IcpCost::generalized: {
                // Segal 2009 Eq. (2): d^T (C_t + R C_s R^T)^-1 d.
                const Eigen::Matrix3d C = tgt_.covariances()[j].cast<double>() + R * src_.covariances[i].cast<double>() * R.transpose();
                const Eigen::Matrix3d Om = C.inverse();
                Mat36 J;
                J << Eigen::Matrix3d::Identity(), -skew(qc);
                const Eigen::Matrix<double, 6, 3> JtO = J.transpose() * Om;
                a.H.noalias() += w * JtO * J;
                a.b.noalias() += w * JtO * d;
                break;
              }
              case IcpCost::colored: {
                // Park 2017 Eq. (16)-(19): geometric r_G = n.(q - p); photometric r_C = C_p(f(q)) - C(q) with
                // C_p(f(q)) = C(p) + g . (f(q) - p) and f the projection onto the tangent plane of p.
                const Eigen::Vector3d nt = tgt.normals[j].cast<double>();
                const Eigen::Vector3d g = tgt_.color_gradients()[j].cast<double>();
                const Eigen::Vector3d gt = g - g.dot(nt) * nt;
                Row6 Jg, Jc;
                Jg << nt.transpose(), qc.cross(nt).transpose();
                Jc << gt.transpose(), qc.cross(gt).transpose();
                Jg *= sqrt_geo;
                Jc *= sqrt_photo;
                const double rg = sqrt_geo * nt.dot(d);
                const double rc = sqrt_photo * (double(tgt_.intensities()[j]) + gt.dot(d) - double(src_.intensities[i]));
                a.H.noalias() += w * (Jg.transpose() * Jg + Jc.transpose() * Jc);
                a.b.noalias() += w * (rg * Jg.transpose() + rc * Jc.transpose());
                break;
              }
            }
          }
          return a;
        },
        [](Accumulator x, const Accumulator& y) { return x += y; }, par_);
  }

  /// Weighted Kabsch / Umeyama step on the centred sums; returns the increment dT (about the origin).
  Isometry3d closed_form(const Accumulator& a, const Eigen::Vector3d& c) const {
    Isometry3d dT = Isometry3d::Identity();
    if (!(a.w_sum > 0.0)) return dT;
    const Eigen::Vector3d ms = a.s_sum / a.w_sum, mt = a.t_sum / a.w_sum;
    const Eigen::Matrix3d Sigma = a.ts_sum / a.w_sum - mt * ms.transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(Sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
    const Eigen::Matrix3d Rk = svd.matrixU() * D * svd.matrixV().transpose();
    // In centred coordinates x' = Rk x + (mt - Rk ms); shift back by c.
    dT.linear() = Rk;
    dT.translation() = (mt - Rk * ms) + c - Rk * c;
    return dT;
  }

  const SourceData& src_;
  const RegistrationTarget& tgt_;
  const IcpSettings& s_;
  ParallelSettings par_;
  Workspace ws_;
  double cos_gate_ = -1.0;
  double kernel_scale_ = 0.01;
  double final_gate_ = 0.0;
};

void validate(const IcpSettings& s) {
  if (!is_finite(s.initial_guess)) throw InvalidArgument("icp: initial_guess is not finite");
  const Eigen::Matrix3d RtR = s.initial_guess.linear().transpose() * s.initial_guess.linear();
  if (!RtR.isIdentity(1e-4) || s.initial_guess.linear().determinant() < 0.0)
    throw InvalidArgument("icp: initial_guess rotation block is not a proper rotation");
  if (!(s.max_correspondence_distance > 0.0) || !std::isfinite(s.max_correspondence_distance))
    throw InvalidArgument("icp: max_correspondence_distance must be a positive length [m]");
  if (s.max_iterations < 0) throw InvalidArgument("icp: max_iterations must be >= 0");
  if (!(s.absolute_rmse >= 0.0)) throw InvalidArgument("icp: absolute_rmse must be >= 0 [m]");
  if (!(s.trim_fraction > 0.0 && s.trim_fraction <= 1.0)) throw InvalidArgument("icp: trim_fraction must be in (0, 1]");
  if (!(s.distance_shrink_factor > 0.0 && s.distance_shrink_factor <= 1.0))
    throw InvalidArgument("icp: distance_shrink_factor must be in (0, 1]");
  if (s.kernel.kernel != RobustKernel::none && !s.kernel.adaptive_scale && !(s.kernel.scale > 0.0))
    throw InvalidArgument("icp: kernel.scale must be > 0 [m]");
  if (s.cost == IcpCost::colored && !(s.colored_lambda_geometric >= 0.0 && s.colored_lambda_geometric <= 1.0))
    throw InvalidArgument("icp: colored_lambda_geometric must be in [0, 1]");
  if (s.correspondence == CorrespondenceMode::projective && !s.target_camera)
    throw InvalidArgument("icp: projective correspondences need IcpSettings::target_camera");
}

RegistrationResult run_levels(const PointCloud* source_cloud, const SourceData* source_ready, const RegistrationTarget* target_ready,
                              const PointCloud* target_cloud, const IcpSettings& s) {
  Timer total;
  validate(s);
  RegistrationResult res;
  Isometry3d T = s.initial_guess;
  std::vector<IcpLevel> levels = s.pyramid;
  if (levels.empty()) levels.push_back({});
  int iterations = 0;
  for (std::size_t l = 0; l < levels.size(); ++l) {
    const IcpLevel& L = levels[l];
    const double gate = L.max_correspondence_distance > 0.0 ? L.max_correspondence_distance : s.max_correspondence_distance;
    const int max_it = L.max_iterations > 0 ? L.max_iterations : s.max_iterations;
    Timer tp;
    std::unique_ptr<SourceData> src_owned;
    std::unique_ptr<RegistrationTarget> tgt_owned;
    const SourceData* src = source_ready;
    const RegistrationTarget* tgt = target_ready;
    if (!src || L.voxel_size > 0.0) {
      if (L.voxel_size > 0.0 && s.correspondence == CorrespondenceMode::projective)
        throw InvalidArgument("icp: voxel pyramid levels cannot be combined with projective association");
      PointCloud down = L.voxel_size > 0.0 ? voxel_downsample(*source_cloud, {float(L.voxel_size), VoxelDownsampleMode::centroid, s.num_threads}).cloud : PointCloud{};
      src_owned = std::make_unique<SourceData>(prepare_source(L.voxel_size > 0.0 ? down : *source_cloud, s));
      src = src_owned.get();
    }
    if (!tgt || L.voxel_size > 0.0) {
      RegistrationTargetSettings ts = target_settings_for(s);
      if (L.voxel_size > 0.0) {
        ts.camera.reset();
        tgt_owned = std::make_unique<RegistrationTarget>(voxel_downsample(*target_cloud, {float(L.voxel_size), VoxelDownsampleMode::centroid, s.num_threads}).cloud, ts);
      } else {
        tgt_owned = std::make_unique<RegistrationTarget>(*target_cloud, ts);
      }
      tgt = tgt_owned.get();
    }
    res.timings.preprocessing += tp.seconds();
    IcpRunner runner(*src, *tgt, s);
    iterations += runner.run(T, gate, max_it, res);
    if (l + 1 == levels.size()) runner.evaluate(T, runner.final_gate(), res);
  }
  res.T_target_source = T;
  res.iterations = iterations;
  res.timings.total = total.seconds();
  return res;
}

}  // namespace

RegistrationTargetSettings target_settings_for(const IcpSettings& s) {
  RegistrationTargetSettings t;
  t.need_normals = needs_target_normals(s.cost) || s.max_normal_angle < 180.0;
  t.need_covariances = s.cost == IcpCost::generalized;
  t.need_color_gradients = s.cost == IcpCost::colored;
  t.estimate_normals = s.estimate_normals;
  t.normal_neighbors = s.normal_neighbors;
  t.covariance_neighbors = s.covariance_neighbors;
  t.covariance_epsilon = s.covariance_epsilon;
  t.camera = s.target_camera;
  t.num_threads = s.num_threads;
  return t;
}

RegistrationResult icp(const PointCloud& source, const PointCloud& target, const IcpSettings& settings) {
  if (target.empty()) throw InvalidArgument("icp: the target cloud is empty");
  if (source.empty()) throw InvalidArgument("icp: the source cloud is empty");
  return run_levels(&source, nullptr, nullptr, &target, settings);
}

RegistrationResult icp(const PointCloud& source, const RegistrationTarget& target, const IcpSettings& settings) {
  if (!settings.pyramid.empty())
    throw InvalidArgument("icp: a voxel pyramid needs the raw target cloud; pass the PointCloud instead of a RegistrationTarget");
  Timer tp;
  validate(settings);
  SourceData src = prepare_source(source, settings);
  const double prep = tp.seconds();
  RegistrationResult r = run_levels(&source, &src, &target, nullptr, settings);
  r.timings.preprocessing += prep;
  r.timings.total += prep;
  return r;
}

IcpCost parse_icp_cost(const std::string& name) {
  if (name == "point_to_point" || name == "icp") return IcpCost::point_to_point;
  if (name == "point_to_point_gn") return IcpCost::point_to_point_gauss_newton;
  if (name == "point_to_plane" || name == "plane") return IcpCost::point_to_plane;
  if (name == "symmetric" || name == "symmetric_point_to_plane") return IcpCost::symmetric_point_to_plane;
  if (name == "gicp" || name == "generalized") return IcpCost::generalized;
  if (name == "colored" || name == "coloured") return IcpCost::colored;
  throw InvalidArgument("ICP cost '" + name + "': expected point_to_point, point_to_point_gn, point_to_plane, symmetric, gicp or colored");
}

const char* to_string(IcpCost cost) {
  switch (cost) {
    case IcpCost::point_to_point: return "point_to_point";
    case IcpCost::point_to_point_gauss_newton: return "point_to_point_gn";
    case IcpCost::point_to_plane: return "point_to_plane";
    case IcpCost::symmetric_point_to_plane: return "symmetric";
    case IcpCost::generalized: return "gicp";
    case IcpCost::colored: return "colored";
  }
  return "point_to_plane";
}

}  // namespace rpk::registration
