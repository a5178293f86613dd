#pragma once
// Mesh checks and sampling used by the simulator and its tests: watertightness (every edge shared by
// exactly two triangles with opposite orientation), signed volume (positive = outward normals), and
// area-uniform surface sampling with triangle normals.
#include <cstddef>
#include <cstdint>

#include "rpk/core/point_cloud.hpp"
#include "rpk/core/triangle_mesh.hpp"

namespace rpk::sim {

struct MeshClosedness {
  std::size_t boundary_edges = 0;         ///< directed edges without an opposite partner
  std::size_t non_manifold_edges = 0;     ///< directed edges used by more than one triangle
  std::size_t degenerate_triangles = 0;   ///< repeated vertex indices or zero area
  bool watertight() const { return boundary_edges == 0 && non_manifold_edges == 0 && degenerate_triangles == 0; }
};

/// Edge-pairing check of a closed, consistently oriented surface.
MeshClosedness check_closedness(const TriangleMesh& mesh);

/// Signed volume by the divergence theorem (sum of tetrahedra to the origin) [m^3];
/// positive when triangles are counter-clockwise seen from outside.
double signed_volume(const TriangleMesh& mesh);

/// Centroid of the enclosed solid (uniform density) [m]; the mesh must be closed.
Eigen::Vector3d solid_centroid(const TriangleMesh& mesh);

/// Flip every triangle if the signed volume is negative, so normals point outward.
void orient_outward(TriangleMesh& mesh);

/// n points uniformly distributed over the surface area, with the normal of their triangle.
/// labels[i] holds the triangle index of point i.
PointCloud sample_surface(const TriangleMesh& mesh, std::size_t n, std::uint64_t seed = 1);

}  // namespace rpk::sim
