#pragma once
// Continuous rotational symmetry of a model (a shaft, a washer: a solid of revolution) and the canonical
// form of a pose of such a model. A symmetric part's pair votes spread around its axis; rotation clustering
// then splits one part's votes into several weak clusters, each outranked by one pose of a distinct part.
// Canonical poses gather them into one.
#include <optional>
#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"

namespace rpk::recognition::internal {

/// A line in the model frame.
struct SymmetryAxis {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  ///< unit
};

/// The axis about which the model cloud is invariant: of the three principal axes through its centroid, the
/// one about which the cloud turned by 0.41, 1.3 and 2.2 rad keeps all but 0.5 % of its points within
/// `tolerance` of the original (a shaft: all of them; a hex bolt at 3 % of its diameter, its head's corners
/// moving 1.4 mm). None when no axis passes: a hex nut (its corners move off the hexagon: 16 % of its
/// points), a flange with six bolt holes (0.6-2.8 %).
std::optional<SymmetryAxis> rotation_symmetry_axis(const PointCloud& model, float tolerance);

/// The pose T turned about `axis` (model frame) so that a fixed model direction perpendicular to the axis
/// maps to `reference` (scene) projected off the axis (another reference when the axis is nearly parallel to
/// it). Every pose of the symmetric family T * (turn about the axis) gives the same result.
Isometry3d canonical_symmetric_pose(const Isometry3d& T, const SymmetryAxis& axis, const Eigen::Vector3d& reference);

}  // namespace rpk::recognition::internal
