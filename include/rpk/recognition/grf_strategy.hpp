#pragma once
// Dominant-normal rate of a model and the per-model choice between GRF matching and vector pairs
// (thesis seed 003, chapter 3, Fig. 3.8 / Table 3.1: plane-like parts, whose surface area is concentrated
// in a few normal directions, are recognised by GRF matching; parts with indented / curved shapes by
// vector pairs). The triangle normals of the mesh are clustered on the sphere (area-weighted, greedy in
// order of triangle area); the rate is the share of the surface area in the `dominant_clusters` largest
// clusters.
#include <cstdint>
#include <vector>
#include "rpk/core/point_cloud.hpp"
#include "rpk/core/triangle_mesh.hpp"

namespace rpk::recognition {

struct DominantNormalSettings {
  double cluster_angle = 0.2;  ///< [rad] a triangle joins the cluster whose seed normal is within this angle
  int dominant_clusters = 4;   ///< largest clusters whose area counts as dominant
  double grf_threshold = 0.6;  ///< rate at or above this: GRF matching, below: vector pairs
  /// Vector-pair parts at or above this rate also get a GRF model whose matches only compete in verification
  /// (SwitchingModels::face_only). Infinity = none.
  double face_threshold = 0.4;
  /// GRF parts that are solids of revolution (a washer, a disk) are matched by vector pairs as well
  /// (SwitchingModels lists them in both). Standing on its rim such a part shows its flat faces at a grazing
  /// angle, few points GRF cannot match, but its rims are curved: of 10 visible washers GRF missed in medium
  /// washer bins 1-6, vector pairs found 8. (The flange, with its bolt holes, has no axis: with vector pairs
  /// too it gave 6 wrong flanges in small bins of the whole catalogue.)
  bool vector_pairs_for_revolution = true;
};

/// Triangles whose (outward) normals fall into one direction cluster.
struct NormalCluster {
  Vector3f normal = Vector3f::UnitZ();   ///< area-weighted mean unit normal
  double area = 0.0;                     ///< [model unit^2]
  std::vector<std::uint32_t> triangles;  ///< indices into the mesh's triangles, ascending
};

struct DominantNormalResult {
  double rate = 0.0;           ///< area share of the dominant_clusters largest clusters, in [0, 1]
  double total_area = 0.0;     ///< [model unit^2]
  bool use_grf = false;        ///< rate >= grf_threshold
  bool face_only_grf = false;  ///< face_threshold <= rate < grf_threshold
  bool also_vector_pairs = false;  ///< use_grf, a solid of revolution, vector_pairs_for_revolution
  std::vector<NormalCluster> clusters;  ///< all clusters, largest area first
};

/// Normal clusters of the mesh's triangles (outward normals as stored: counter-clockwise from outside),
/// largest area first. Degenerate triangles are ignored. Throws InvalidArgument for cluster_angle <= 0.
std::vector<NormalCluster> cluster_triangle_normals(const TriangleMesh& mesh, double cluster_angle);

/// The dominant-normal rate and the strategy choice. The mesh is oriented outward first. Throws
/// InvalidArgument for an empty mesh, zero surface area, dominant_clusters < 1 or cluster_angle <= 0.
DominantNormalResult dominant_normal_rate(const TriangleMesh& mesh, const DominantNormalSettings& settings = {});

}  // namespace rpk::recognition
