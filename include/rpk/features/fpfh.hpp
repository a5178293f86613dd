#pragma once
// Fast Point Feature Histograms (Rusu, Blodow & Beetz 2009, "Fast Point Feature Histograms (FPFH) for 3D
// registration", ICRA). For each point and each neighbour within `radius` the Darboux-frame angles
// (alpha, phi, theta) of the pair are binned into 3 x 11 bins (the simplified PFH, SPFH); the FPFH of a
// point is its SPFH plus the distance-weighted mean of its neighbours' SPFHs (Eq. (3) of the paper).
// Radius convention as in the literature: normals from ~2 voxel sizes, features from ~5 voxel sizes.
#include <array>
#include <cstddef>
#include <vector>

#include "rpk/core/point_cloud.hpp"

namespace rpk {

template <int Dim>
class KdTreeT;  // rpk/search/kd_tree.hpp
using KdTree = KdTreeT<3>;

/// 33 bins: theta (11), alpha (11), phi (11); each block of the SPFH sums to 100, the FPFH to 200.
using FpfhDescriptor = std::array<float, 33>;

struct FpfhSettings {
  float radius = 0.05f;       ///< [m] feature radius, ~5x the voxel size of the (downsampled) cloud
  int max_neighbors = 100;    ///< cap on neighbours per point (the closest ones)
  int num_threads = 0;        ///< 0 = all
};

struct FpfhResult {
  std::vector<FpfhDescriptor> descriptors;  ///< one per point; all-zero when the point had no usable neighbour
  std::size_t num_empty = 0;                ///< points without any usable neighbour
  double seconds = 0.0;
};

/// Needs normals; throws InvalidArgument on an empty cloud, missing normals or radius <= 0.
FpfhResult compute_fpfh(const PointCloud& cloud, const FpfhSettings& settings = {});
/// Same with a k-d tree already built over cloud.positions.
FpfhResult compute_fpfh(const PointCloud& cloud, const KdTree& tree, const FpfhSettings& settings = {});

/// The pair features of Rusu 2009, Eq. (1)-(2): (theta, alpha, phi, distance) for points with normals,
/// with source / target chosen so the source normal makes the smaller angle with the connecting line.
/// Returns false for coincident points or a normal parallel to the connecting line.
bool point_pair_features(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, const Eigen::Vector3f& p2,
                         const Eigen::Vector3f& n2, Eigen::Vector4f& features);

}  // namespace rpk
