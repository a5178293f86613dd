// Mesh checks and area-uniform surface sampling (barycentric sampling with the square-root trick,
// Osada et al. 2002, "Shape distributions", Eq. (1)).
#include "rpk/sim/mesh_tools.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"

namespace rpk::sim {

MeshClosedness check_closedness(const TriangleMesh& mesh) {
  MeshClosedness out;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++out.degenerate_triangles;
      continue;
    }
    const Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                   c = mesh.vertices[t[2]].cast<double>();
    if ((b - a).cross(c - a).norm() <= 1e-18) ++out.degenerate_triangles;
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [edge, count] : directed) {
    if (count > 1) ++out.non_manifold_edges;
    if (directed.find({edge.second, edge.first}) == directed.end()) ++out.boundary_edges;
  }
  return out;
}

double signed_volume(const TriangleMesh& mesh) {
  double v = 0;
  for (const auto& t : mesh.triangles) {
    const Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                   c = mesh.vertices[t[2]].cast<double>();
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

Eigen::Vector3d solid_centroid(const TriangleMesh& mesh) {
  double v = 0;
  Vector3d acc = Vector3d::Zero();
  for (const auto& t : mesh.triangles) {
    const Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                   c = mesh.vertices[t[2]].cast<double>();
    const double vt = a.dot(b.cross(c)) / 6.0;  // tetrahedron (0, a, b, c)
    v += vt;
    acc += vt * (a + b + c) / 4.0;
  }
  if (std::abs(v) < 1e-30) throw InvalidArgument("solid_centroid: mesh encloses no volume");
  return acc / v;
}

void orient_outward(TriangleMesh& mesh) {
  if (signed_volume(mesh) >= 0) return;
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
}

PointCloud sample_surface(const TriangleMesh& mesh, std::size_t n, std::uint64_t seed) {
  if (mesh.empty()) throw InvalidArgument("sample_surface: mesh has no triangles");
  std::vector<double> cumulative(mesh.triangles.size());
  std::vector<Vector3f> normals(mesh.triangles.size());
  double total = 0;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    const Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                   c = mesh.vertices[t[2]].cast<double>();
    const Vector3d cr = (b - a).cross(c - a);
    total += 0.5 * cr.norm();
    cumulative[i] = total;
    normals[i] = cr.norm() > 0 ? Vector3f(cr.normalized().cast<float>()) : Vector3f::UnitZ();
  }
  if (total <= 0) throw InvalidArgument("sample_surface: mesh has zero area");
  Rng rng(seed);
  PointCloud out;
  out.positions.reserve(n);
  out.normals.reserve(n);
  out.labels.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double r = rng.uniform(0.0, total);
    const std::size_t i = std::min<std::size_t>(
        std::size_t(std::upper_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin()), cumulative.size() - 1);
    const auto& t = mesh.triangles[i];
    const double s = std::sqrt(rng.uniform()), u = rng.uniform();  // Eq. (1)
    const Vector3d p = (1 - s) * mesh.vertices[t[0]].cast<double>() + s * (1 - u) * mesh.vertices[t[1]].cast<double>() +
                       s * u * mesh.vertices[t[2]].cast<double>();
    out.positions.push_back(p.cast<float>());
    out.normals.push_back(normals[i]);
    out.labels.push_back(std::int32_t(i));
  }
  return out;
}

}  // namespace rpk::sim
