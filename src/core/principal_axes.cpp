#include "rpk/core/principal_axes.hpp"

#include <Eigen/Eigenvalues>

namespace rpk {

PrincipalAxes principal_axes(const PointCloud& cloud) {
  PrincipalAxes out;
  if (cloud.empty()) return out;
  for (const auto& p : cloud.positions) out.mean += p.cast<double>();
  out.mean /= double(cloud.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : cloud.positions) {
    const Eigen::Vector3d d = p.cast<double>() - out.mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov / double(cloud.size()));
  out.variances = eig.eigenvalues().cwiseMax(0.0);
  out.axes = eig.eigenvectors();
  return out;
}

}  // namespace rpk
