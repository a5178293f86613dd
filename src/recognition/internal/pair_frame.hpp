#pragma once
// Orthonormal frame of a vector pair (thesis seed 003, Eq. 2.9-2.10): x along PQ1, z along the plane
// normal PQ1 x PQ2, origin at P. Matching two frames gives T_scene_model = F_scene F_model^-1.
#include <array>
#include <Eigen/Geometry>
#include "rpk/core/point_cloud.hpp"

namespace rpk::recognition::internal {

inline bool pair_frame(const std::array<Vector3f, 3>& p, Eigen::Isometry3d& frame) {
  const Eigen::Vector3d P = p[0].cast<double>();
  const Eigen::Vector3d a = p[1].cast<double>() - P;
  const Eigen::Vector3d b = p[2].cast<double>() - P;
  const double na = a.norm();
  if (na <= 0.0) return false;
  const Eigen::Vector3d e1 = a / na;
  Eigen::Vector3d e3 = e1.cross(b);
  const double n3 = e3.norm();
  if (n3 <= 1e-9 * (na * b.norm() + 1e-30)) return false;
  e3 /= n3;
  const Eigen::Vector3d e2 = e3.cross(e1);
  frame = Eigen::Isometry3d::Identity();
  frame.linear().col(0) = e1;
  frame.linear().col(1) = e2;
  frame.linear().col(2) = e3;
  frame.translation() = P;
  return true;
}

}  // namespace rpk::recognition::internal
