#pragma once
// TriangleMesh: shared vertices and index triangles, with optional per-vertex normals and colours.
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "rpk/core/point_cloud.hpp"

namespace rpk {

struct TriangleMesh {
  std::vector<Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< counter-clockwise seen from outside
  std::vector<Vector3f> vertex_normals;                  ///< optional, one per vertex
  std::vector<Vector3f> vertex_colors;                   ///< optional, RGB in [0, 1]

  bool empty() const { return triangles.empty(); }
  bool has_vertex_normals() const { return !vertices.empty() && vertex_normals.size() == vertices.size(); }
  bool has_vertex_colors() const { return !vertices.empty() && vertex_colors.size() == vertices.size(); }
  /// Throws InvalidArgument on an out-of-range vertex index or mismatched attribute sizes.
  void check_consistent() const;
};

/// Area-weighted vertex normals (and stores them in the mesh).
void compute_vertex_normals(TriangleMesh& mesh);
/// Unit normal of each triangle (zero for degenerate triangles).
std::vector<Vector3f> triangle_normals(const TriangleMesh& mesh);
/// Total surface area.
double surface_area(const TriangleMesh& mesh);
/// Mesh moved by T.
TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& T);
/// Append b to a (indices shifted).
void append(TriangleMesh& a, const TriangleMesh& b);
/// Bounding box of the vertices.
AxisAlignedBox bounding_box(const TriangleMesh& mesh);
/// Vertices as a cloud (with normals and colours when present).
PointCloud vertices_as_cloud(const TriangleMesh& mesh);

}  // namespace rpk
