#pragma once
// Normal and curvature estimation by local PCA (the smallest-eigenvalue direction of the neighbourhood
// covariance), with orientation toward a viewpoint or made consistent over a neighbourhood graph
// (Hoppe et al., "Surface reconstruction from unorganized points", SIGGRAPH 1992).
#include <optional>

#include <Eigen/Core>

#include "rpk/core/point_cloud.hpp"

namespace rpk {

template <int Dim>
class KdTreeT;  // rpk/search/kd_tree.hpp
using KdTree = KdTreeT<3>;

enum class NormalOrientation {
  none,          ///< sign as PCA gives it
  toward_viewpoint,  ///< n . (viewpoint - p) >= 0
  consistent,    ///< propagate along a minimum spanning tree of the k-NN graph (Hoppe et al. 1992)
};

struct NormalSettings {
  int k = 30;                 ///< neighbours for k-NN PCA (used when radius <= 0)
  float radius = 0.0f;        ///< [m] radius PCA when > 0 (at most max_neighbors points)
  int max_neighbors = 64;     ///< cap for radius search
  NormalOrientation orientation = NormalOrientation::toward_viewpoint;
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  ///< [m] sensor origin for toward_viewpoint
  bool compute_curvature = true;  ///< also fill cloud.curvatures (lambda0 / (l0 + l1 + l2))
  int consistent_k = 10;      ///< neighbours of the k-NN graph used by NormalOrientation::consistent
  int num_threads = 0;        ///< 0 = all
};

struct NormalResult {
  std::size_t num_points = 0;
  std::size_t num_degenerate = 0;  ///< neighbourhoods with < 3 points or rank < 2 (normal set to NaN)
  std::size_t num_non_finite = 0;  ///< NaN / Inf positions (normal set to NaN, not counted as degenerate)
  double seconds = 0.0;
};

/// Estimates normals (and curvature) in place. Throws InvalidArgument on an empty cloud or bad settings.
NormalResult estimate_normals(PointCloud& cloud, const NormalSettings& settings = {});

/// Same, reusing a k-d tree built over cloud.positions (e.g. by registration preprocessing).
NormalResult estimate_normals(PointCloud& cloud, const KdTree& tree, const NormalSettings& settings = {});

/// Flip normals so that n . (viewpoint - p) >= 0, on num_threads threads (0 = all).
void orient_normals_toward(PointCloud& cloud, const Eigen::Vector3f& viewpoint, int num_threads = 0);

/// Make neighbouring normals agree in sign (MST propagation over the k-NN graph, edge weight
/// 1 - |n_i . n_j|). In each connected component the point with the largest z is oriented to +z first.
/// NaN normals are left alone. Throws InvalidArgument without normals or with k < 1.
void orient_normals_consistently(PointCloud& cloud, int k = 10);
/// Same, reusing a k-d tree over cloud.positions.
void orient_normals_consistently(PointCloud& cloud, const KdTree& tree, int k = 10);

}  // namespace rpk
