#pragma once
// Closed-form eigen-decomposition of a symmetric 3x3 matrix for local PCA: eigenvalues from the
// trigonometric solution of the characteristic cubic (Smith, "Eigenvalues of a symmetric 3x3 matrix",
// CACM 1961), eigenvectors as cross products of rows of (A - lambda I). The better-separated extreme
// eigenvalue is solved first so that the smallest-eigenvalue vector stays accurate when l0 ~ l1
// (the strategy of Eberly, "A Robust Eigensolver for 3x3 Symmetric Matrices", 2014).
#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace rpk::internal {

struct SymmetricEigen3 {
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  ///< ascending l0 <= l1 <= l2
  Eigen::Vector3d smallest_vector = Eigen::Vector3d::Zero();  ///< unit eigenvector of l0
  bool valid = false;  ///< false for the zero matrix or a multiple of the identity
};

/// Unit vector spanning the null space of the rank-2 matrix m (best-conditioned pair of rows).
inline Eigen::Vector3d null_vector_rank2(const Eigen::Matrix3d& m) {
  const Eigen::Vector3d r0 = m.row(0), r1 = m.row(1), r2 = m.row(2);
  const Eigen::Vector3d c01 = r0.cross(r1), c02 = r0.cross(r2), c12 = r1.cross(r2);
  const double d01 = c01.squaredNorm(), d02 = c02.squaredNorm(), d12 = c12.squaredNorm();
  if (d01 >= d02 && d01 >= d12) return d01 > 0 ? Eigen::Vector3d(c01 / std::sqrt(d01)) : Eigen::Vector3d::Zero();
  if (d02 >= d12) return c02 / std::sqrt(d02);
  return c12 / std::sqrt(d12);
}

/// Any unit vector orthogonal to unit w.
inline Eigen::Vector3d any_orthogonal(const Eigen::Vector3d& w) {
  if (std::abs(w.x()) > std::abs(w.y())) return Eigen::Vector3d(-w.z(), 0.0, w.x()) / std::hypot(w.x(), w.z());
  return Eigen::Vector3d(0.0, w.z(), -w.y()) / std::hypot(w.y(), w.z());
}

inline SymmetricEigen3 symmetric_eigen3(const Eigen::Matrix3d& a_in) {
  SymmetricEigen3 out;
  const double scale = a_in.cwiseAbs().maxCoeff();
  if (!(scale > 0.0) || !std::isfinite(scale)) return out;
  const Eigen::Matrix3d a = a_in / scale;  // scaled to avoid over/underflow in the cubic
  const double q = a.trace() / 3.0;
  const double off = a(0, 1) * a(0, 1) + a(0, 2) * a(0, 2) + a(1, 2) * a(1, 2);
  const double b00 = a(0, 0) - q, b11 = a(1, 1) - q, b22 = a(2, 2) - q;
  const double p = std::sqrt((b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * off) / 6.0);
  if (!(p > 1e-300)) return out;  // a = q I: every direction is an eigenvector
  Eigen::Matrix3d b = a - q * Eigen::Matrix3d::Identity();
  b /= p;
  // B = (A - qI) / p has eigenvalues 2 cos(phi + 2 pi k / 3) with cos(3 phi) = det(B) / 2.
  const double half_det = std::clamp(0.5 * b.determinant(), -1.0, 1.0);
  const double phi = std::acos(half_det) / 3.0;
  constexpr double two_pi_3 = 2.0943951023931954923;
  const double beta2 = 2.0 * std::cos(phi);
  const double beta0 = 2.0 * std::cos(phi + two_pi_3);
  const double beta1 = -(beta0 + beta2);
  const double l0 = q + p * beta0, l1 = q + p * beta1, l2 = q + p * beta2;

  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  Eigen::Vector3d v0;
  if (half_det >= 0.0) {
    // l2 is the more isolated eigenvalue: solve it first, then l1 inside the plane orthogonal to it.
    const Eigen::Vector3d v2 = null_vector_rank2(a - l2 * I);
    if (v2.squaredNorm() == 0.0) return out;
    const Eigen::Vector3d u = any_orthogonal(v2);
    const Eigen::Vector3d w = v2.cross(u);
    const Eigen::Matrix3d m = a - l1 * I;
    const double m00 = u.dot(m * u), m01 = u.dot(m * w), m11 = w.dot(m * w);
    // Null vector of the symmetric 2x2 [[m00, m01], [m01, m11]] from its larger row (r0, r1): (r1, -r0).
    Eigen::Vector3d v1;
    const double n0 = m00 * m00 + m01 * m01, n1 = m01 * m01 + m11 * m11;
    if (std::max(n0, n1) == 0.0) v1 = u;
    else if (n0 >= n1) v1 = (m01 * u - m00 * w) / std::sqrt(n0);
    else v1 = (m11 * u - m01 * w) / std::sqrt(n1);
    v0 = v2.cross(v1).normalized();
  } else {
    v0 = null_vector_rank2(a - l0 * I);
    if (v0.squaredNorm() == 0.0) return out;
  }
  out.eigenvalues = Eigen::Vector3d(l0, l1, l2) * scale;
  out.smallest_vector = v0;
  out.valid = true;
  return out;
}

}  // namespace rpk::internal
