#pragma once
// 3D convex hull as vertices and outward face planes (computed with Bullet's btConvexHullComputer
// behind this header). Used for part collision shapes and for interpenetration checks.
#include <vector>

#include <Eigen/Core>

#include "rpk/core/point_cloud.hpp"

namespace rpk::sim {

struct ConvexHull {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector4d> planes;  ///< (n, d) with |n| = 1, outward: n.p + d > 0 outside
};

/// Hull of at least 4 non-coplanar points; throws InvalidArgument otherwise.
ConvexHull convex_hull(const std::vector<Vector3f>& points);

/// max over planes of n.p + d: negative inside (minus the depth below the nearest face), exact
/// distance to the surface for points inside, a lower bound of the distance outside.
double hull_signed_distance(const ConvexHull& hull, const Eigen::Vector3d& p);

}  // namespace rpk::sim
