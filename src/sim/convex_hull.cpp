// Convex hull faces from Bullet's btConvexHullComputer (Preparata-Hong style divide and conquer);
// each face polygon's plane comes from Newell's normal, oriented away from the hull centroid.
#include "rpk/sim/convex_hull.hpp"

#include <btBulletCollisionCommon.h>
#include <LinearMath/btConvexHullComputer.h>

#include <algorithm>
#include <limits>

#include "rpk/core/error.hpp"

namespace rpk::sim {

ConvexHull convex_hull(const std::vector<Vector3f>& points) {
  if (points.size() < 4) throw InvalidArgument("convex_hull: need at least 4 points, got " + std::to_string(points.size()));
  btConvexHullComputer computer;
  computer.compute(points.front().data(), int(sizeof(Vector3f)), int(points.size()), 0.0f, 0.0f);
  ConvexHull hull;
  for (int i = 0; i < computer.vertices.size(); ++i) {
    const btVector3& v = computer.vertices[i];
    hull.vertices.emplace_back(v.x(), v.y(), v.z());
  }
  if (hull.vertices.size() < 4 || computer.faces.size() < 4) throw InvalidArgument("convex_hull: points are coplanar");
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& v : hull.vertices) centroid += v;
  centroid /= double(hull.vertices.size());
  for (int f = 0; f < computer.faces.size(); ++f) {
    const btConvexHullComputer::Edge* first = &computer.edges[computer.faces[f]];
    const btConvexHullComputer::Edge* e = first;
    std::vector<Eigen::Vector3d> poly;
    do {
      poly.push_back(hull.vertices[std::size_t(e->getSourceVertex())]);
      e = e->getNextEdgeOfFace();
    } while (e != first && poly.size() <= hull.vertices.size());
    Eigen::Vector3d n = Eigen::Vector3d::Zero(), mean = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const auto& a = poly[i];
      const auto& b = poly[(i + 1) % poly.size()];
      n += Eigen::Vector3d((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()), (a.x() - b.x()) * (a.y() + b.y()));
      mean += a;
    }
    mean /= double(poly.size());
    if (n.norm() < 1e-20) continue;
    n.normalize();
    if (n.dot(mean - centroid) < 0) n = -n;
    hull.planes.emplace_back(n.x(), n.y(), n.z(), -n.dot(mean));
  }
  return hull;
}

double hull_signed_distance(const ConvexHull& hull, const Eigen::Vector3d& p) {
  double d = -std::numeric_limits<double>::infinity();
  for (const auto& pl : hull.planes) d = std::max(d, pl.head<3>().dot(p) + pl.w());
  return d;
}

}  // namespace rpk::sim
