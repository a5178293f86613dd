#include "rpk/core/triangle_mesh.hpp"

#include "rpk/core/error.hpp"

namespace rpk {

void TriangleMesh::check_consistent() const {
  const std::size_t n = vertices.size();
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (auto i : triangles[t])
      if (i >= n)
        throw InvalidArgument("mesh triangle " + std::to_string(t) + " refers to vertex " + std::to_string(i) + " of " +
                              std::to_string(n));
  if (!vertex_normals.empty() && vertex_normals.size() != n) throw InvalidArgument("mesh vertex_normals size mismatch");
  if (!vertex_colors.empty() && vertex_colors.size() != n) throw InvalidArgument("mesh vertex_colors size mismatch");
}

std::vector<Vector3f> triangle_normals(const TriangleMesh& mesh) {
  std::vector<Vector3f> out(mesh.triangles.size(), Vector3f::Zero());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vector3f n = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]]).cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
    const float len = n.norm();
    if (len > 0) out[t] = n / len;
  }
  return out;
}

void compute_vertex_normals(TriangleMesh& mesh) {
  std::vector<Vector3d> acc(mesh.vertices.size(), Vector3d::Zero());
  for (const auto& tri : mesh.triangles) {
    const Vector3d a = mesh.vertices[tri[0]].cast<double>(), b = mesh.vertices[tri[1]].cast<double>(),
                   c = mesh.vertices[tri[2]].cast<double>();
    const Vector3d n = (b - a).cross(c - a);  // length = 2 * area: area weighting for free
    for (auto i : tri) acc[i] += n;
  }
  mesh.vertex_normals.resize(mesh.vertices.size());
  for (std::size_t i = 0; i < acc.size(); ++i) {
    const double len = acc[i].norm();
    mesh.vertex_normals[i] = len > 0 ? Vector3f((acc[i] / len).cast<float>()) : Vector3f::UnitZ();
  }
}

double surface_area(const TriangleMesh& mesh) {
  double area = 0;
  for (const auto& tri : mesh.triangles) {
    const Vector3d a = mesh.vertices[tri[0]].cast<double>(), b = mesh.vertices[tri[1]].cast<double>(),
                   c = mesh.vertices[tri[2]].cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& T) {
  TriangleMesh out = mesh;
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (auto& v : out.vertices) v = R * v + t;
  for (auto& n : out.vertex_normals) n = R * n;
  return out;
}

void append(TriangleMesh& a, const TriangleMesh& b) {
  const bool normals = (a.vertices.empty() || a.has_vertex_normals()) && b.has_vertex_normals();
  const bool colors = (a.vertices.empty() || a.has_vertex_colors()) && b.has_vertex_colors();
  const auto offset = std::uint32_t(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto tri : b.triangles) a.triangles.push_back({tri[0] + offset, tri[1] + offset, tri[2] + offset});
  if (normals) a.vertex_normals.insert(a.vertex_normals.end(), b.vertex_normals.begin(), b.vertex_normals.end());
  else a.vertex_normals.clear();
  if (colors) a.vertex_colors.insert(a.vertex_colors.end(), b.vertex_colors.begin(), b.vertex_colors.end());
  else a.vertex_colors.clear();
}

AxisAlignedBox bounding_box(const TriangleMesh& mesh) {
  AxisAlignedBox box;
  for (const auto& p : mesh.vertices) {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  }
  return box;
}

PointCloud vertices_as_cloud(const TriangleMesh& mesh) {
  PointCloud c(mesh.vertices);
  if (mesh.has_vertex_normals()) c.normals = mesh.vertex_normals;
  if (mesh.has_vertex_colors()) c.colors = mesh.vertex_colors;
  return c;
}

}  // namespace rpk
