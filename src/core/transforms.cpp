#include "rpk/core/transforms.hpp"

#include <cmath>

#include <Eigen/SVD>

#include "rpk/core/error.hpp"

namespace rpk {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  if (theta < 1e-10) return Eigen::Matrix3d::Identity() + skew(phi);
  return Eigen::AngleAxisd(theta, phi / theta).toRotationMatrix();
}

Eigen::Vector3d so3_log(const Eigen::Matrix3d& R) {
  // Through the quaternion: stable at both 0 and pi.
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;
  const double angle = 2.0 * std::atan2(s, q.w());
  return v / s * angle;
}

namespace {
// Left Jacobian of SO(3) and its inverse; used by the SE(3) exp/log.
Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d K = skew(phi);
  if (theta < 1e-8) return Eigen::Matrix3d::Identity() + 0.5 * K;
  const double t2 = theta * theta;
  return Eigen::Matrix3d::Identity() + (1 - std::cos(theta)) / t2 * K + (theta - std::sin(theta)) / (t2 * theta) * K * K;
}
Eigen::Matrix3d so3_left_jacobian_inverse(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d K = skew(phi);
  if (theta < 1e-8) return Eigen::Matrix3d::Identity() - 0.5 * K;
  const double half = 0.5 * theta;
  const double cot = std::cos(half) / std::sin(half);
  return Eigen::Matrix3d::Identity() - 0.5 * K + (1.0 / (theta * theta)) * (1 - half * cot) * K * K;
}
}  // namespace

Isometry3d se3_exp(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>(), phi = xi.tail<3>();
  Isometry3d T = Isometry3d::Identity();
  T.linear() = so3_exp(phi);
  T.translation() = so3_left_jacobian(phi) * rho;
  return T;
}

Vector6d se3_log(const Isometry3d& T) {
  const Eigen::Vector3d phi = so3_log(T.linear());
  Vector6d xi;
  xi.head<3>() = so3_left_jacobian_inverse(phi) * T.translation();
  xi.tail<3>() = phi;
  return xi;
}

double rotation_angle(const Isometry3d& T) {
  const double c = std::clamp((T.linear().trace() - 1.0) * 0.5, -1.0, 1.0);
  return std::acos(c);
}

Isometry3d isometry_from_tq(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  const double n = q.norm();
  if (!(n > 1e-12) || !std::isfinite(n)) throw InvalidArgument("quaternion has zero or non-finite norm");
  Isometry3d T = Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

Isometry3d isometry_from_matrix(const Eigen::Matrix4d& M, double tol) {
  if (!M.allFinite()) throw InvalidArgument("transform matrix has non-finite entries");
  const Eigen::Matrix3d R = M.block<3, 3>(0, 0);
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > tol || R.determinant() < 0)
    throw InvalidArgument("transform matrix rotation block is not a rotation (R R^T != I or det < 0)");
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > tol)
    throw InvalidArgument("transform matrix last row is not [0 0 0 1]");
  Isometry3d T = Isometry3d::Identity();
  T.linear() = R;
  T.translation() = M.block<3, 1>(0, 3);
  return orthonormalized(T);
}

Isometry3d orthonormalized(const Isometry3d& T) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(T.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    R = U * svd.matrixV().transpose();
  }
  Isometry3d out = T;
  out.linear() = R;
  return out;
}

bool is_finite(const Isometry3d& T) { return T.matrix().allFinite(); }

double normalize_angle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0) a += 2.0 * M_PI;
  return a - M_PI;
}

Eigen::Matrix2d SE2::rotation() const {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix2d R;
  R << c, -s, s, c;
  return R;
}

Eigen::Matrix3d SE2::matrix() const {
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  M.block<2, 2>(0, 0) = rotation();
  M(0, 2) = x;
  M(1, 2) = y;
  return M;
}

SE2 SE2::inverse() const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {-c * x - s * y, s * x - c * y, normalize_angle(-theta)};
}

SE2 SE2::operator*(const SE2& o) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {x + c * o.x - s * o.y, y + s * o.x + c * o.y, normalize_angle(theta + o.theta)};
}

Eigen::Vector2d SE2::operator*(const Eigen::Vector2d& p) const { return rotation() * p + translation(); }

Isometry3d SE2::to_isometry3d() const {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, 0.0);
  return T;
}

SE2 SE2::from_isometry3d(const Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  return {T.translation().x(), T.translation().y(), std::atan2(R(1, 0), R(0, 0))};
}

SE2 SE2::from_matrix(const Eigen::Matrix3d& M) { return {M(0, 2), M(1, 2), std::atan2(M(1, 0), M(0, 0))}; }

namespace {
// The SE(2) left Jacobian V(theta) = [[a, -b], [b, a]] that maps the twist's translation to the pose's;
// a Taylor series near zero avoids 0/0.
Eigen::Vector2d se2_v_coefficients(double th) {
  if (std::abs(th) < 1e-9) return {1.0 - th * th / 6.0, 0.5 * th};
  return {std::sin(th) / th, (1.0 - std::cos(th)) / th};
}
}  // namespace

SE2 se2_exp(const Eigen::Vector3d& xi) {
  const double th = xi.z();
  const Eigen::Vector2d ab = se2_v_coefficients(th);
  const double a = ab.x(), b = ab.y();
  return {a * xi.x() - b * xi.y(), b * xi.x() + a * xi.y(), normalize_angle(th)};
}

Eigen::Vector3d se2_log(const SE2& T) {
  const double th = T.theta;
  const Eigen::Vector2d ab = se2_v_coefficients(th);
  const double a = ab.x(), b = ab.y();
  const double det = a * a + b * b;
  return {(a * T.x + b * T.y) / det, (-b * T.x + a * T.y) / det, th};
}

}  // namespace rpk
