#pragma once
// Rigid transforms: SE(3) on Eigen::Isometry3d with exp/log maps, and a small SE(2) type.
// Tangent vectors are ordered [rho (translation part); phi (rotation part)] for SE(3) and
// [x, y, theta] for SE(2). Frames go in names: T_target_source maps source coordinates into target.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rpk {

using Isometry3d = Eigen::Isometry3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Skew-symmetric matrix [v]x so that skew(v) * w == v.cross(w).
Eigen::Matrix3d skew(const Eigen::Vector3d& v);
/// SO(3) exponential map (Rodrigues); stable near zero.
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& phi);
/// SO(3) logarithm: axis * angle with angle in [0, pi].
Eigen::Vector3d so3_log(const Eigen::Matrix3d& R);
/// SE(3) exponential map of [rho; phi].
Isometry3d se3_exp(const Vector6d& xi);
/// SE(3) logarithm, inverse of se3_exp.
Vector6d se3_log(const Isometry3d& T);
/// Rotation angle of T in radians, in [0, pi].
double rotation_angle(const Isometry3d& T);
/// Isometry from translation and quaternion (x, y, z, w order as in TUM files); normalizes q.
Isometry3d isometry_from_tq(const Eigen::Vector3d& t, const Eigen::Quaterniond& q);
/// Isometry from a 4x4 matrix; throws InvalidArgument if the rotation block is not orthonormal
/// (tolerance `tol`) or the last row is not [0 0 0 1].
Isometry3d isometry_from_matrix(const Eigen::Matrix4d& M, double tol = 1e-4);
/// Re-orthonormalize the rotation block (SVD), e.g. after averaging.
Isometry3d orthonormalized(const Isometry3d& T);
/// True if every entry is finite.
bool is_finite(const Isometry3d& T);

/// A planar rigid transform (x, y, theta); theta is kept in (-pi, pi].
struct SE2 {
  double x = 0.0;      ///< [m]
  double y = 0.0;      ///< [m]
  double theta = 0.0;  ///< [rad]

  static SE2 identity() { return {}; }
  Eigen::Vector2d translation() const { return {x, y}; }
  Eigen::Matrix2d rotation() const;
  Eigen::Matrix3d matrix() const;
  SE2 inverse() const;
  SE2 operator*(const SE2& other) const;  ///< composition: (this * other)(p) = this(other(p))
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const;
  /// Lift to SE(3) as a rotation about z.
  Isometry3d to_isometry3d() const;
  /// Project an SE(3) pose to the plane: yaw about z and the x, y translation.
  static SE2 from_isometry3d(const Isometry3d& T);
  static SE2 from_matrix(const Eigen::Matrix3d& M);
};

/// Wrap an angle into (-pi, pi].
double normalize_angle(double a);
/// SE(2) exponential and logarithm on [x, y, theta] tangent vectors.
SE2 se2_exp(const Eigen::Vector3d& xi);
Eigen::Vector3d se2_log(const SE2& T);

}  // namespace rpk
