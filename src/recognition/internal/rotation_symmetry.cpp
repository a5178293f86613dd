// Rotational symmetry test and canonical poses (rotation_symmetry.hpp).
#include "rotation_symmetry.hpp"

#include <cmath>
#include "rpk/core/principal_axes.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition::internal {

std::optional<SymmetryAxis> rotation_symmetry_axis(const PointCloud& model, float tolerance) {
  if (model.size() < 10 || !(tolerance > 0.0f)) return std::nullopt;
  const PrincipalAxes principal = principal_axes(model);
  const Eigen::Vector3d& c = principal.mean;
  const KdTree tree(model.positions);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d axis = principal.axes.col(k).normalized();
    bool invariant = true;
    for (double angle : {0.41, 1.3, 2.2}) {
      const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      std::size_t far = 0;
      for (const auto& p : model.positions) {
        Neighbor nb;
        const Vector3f q = (R * (p.cast<double>() - c) + c).cast<float>();
        if (!tree.nearest(q, nb) || std::sqrt(nb.squared_distance) > tolerance) ++far;
      }
      if (double(far) > 0.005 * double(model.size())) {
        invariant = false;
        break;
      }
    }
    if (invariant) return SymmetryAxis{c, axis};
  }
  return std::nullopt;
}

Isometry3d canonical_symmetric_pose(const Isometry3d& T, const SymmetryAxis& line, const Eigen::Vector3d& reference) {
  const Eigen::Vector3d& axis = line.direction;
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d A = R * axis;  // the axis in the scene
  Eigen::Vector3d g = reference.normalized();
  if (std::abs(g.dot(A)) > 0.95) g = std::abs(A.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d target = (R.transpose() * (g - g.dot(A) * A)).normalized();  // model frame, perpendicular to axis
  // A fixed model direction perpendicular to the axis.
  Eigen::Vector3d b = std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  b = (b - b.dot(axis) * axis).normalized();
  const double phi = std::atan2(b.cross(target).dot(axis), b.dot(target));
  // The turn about the line: x -> Q (x - p) + p.
  Isometry3d turn = Isometry3d::Identity();
  turn.linear() = Eigen::AngleAxisd(phi, axis).toRotationMatrix();
  turn.translation() = line.point - turn.linear() * line.point;
  return T * turn;
}

}  // namespace rpk::recognition::internal
