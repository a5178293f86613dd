#pragma once
// Planar patches and their boundary line directions for global-reference-frame (GRF) matching (thesis
// seed 003, chapter 3, Fig. 3.4 / 3.5): a scene is segmented into planar patches by region growing on
// normals; the boundary points of a patch (a large angular gap among their in-plane neighbours) are fitted
// with local line segments, whose in-plane orientations are accumulated in a histogram over [0, pi); its
// peaks are the patch's edge directions. The GRF of a patch is (edge direction, normal x edge, normal).
// The same histogram is built from the boundary edges of a model face.
#include <cstddef>
#include <cstdint>
#include <vector>
#include "rpk/core/point_cloud.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition {

struct LineDirectionSettings {
  int angle_bins = 36;             ///< orientation histogram bins over [0, pi)
  int max_directions = 3;          ///< peaks kept
  double peak_ratio = 0.3;         ///< a peak needs at least this share of the highest bin
  double min_separation = 0.25;    ///< [rad] peaks closer than this to a stronger one are dropped
};

/// In-plane unit directions (sorted strongest first) of weighted line segments `directions` (any sign)
/// on a plane with unit `normal`: peaks of the smoothed orientation histogram over [0, pi). Empty when
/// there are no segments or no peak.
std::vector<Vector3f> dominant_line_directions(const Vector3f& normal, const std::vector<Vector3f>& directions,
                                               const std::vector<float>& weights, const LineDirectionSettings& settings = {});

struct PlanarPatchSettings {
  float spacing = 0.001f;          ///< [scene unit] point spacing (voxel size) of the cloud
  int neighbors = 12;              ///< region growing: k nearest neighbours
  double normal_angle = 0.2;       ///< [rad] a neighbour joins when its normal is this close to the patch's seed normal
  double plane_distance = 1.5;     ///< neighbour off the seed plane by at most this, in spacings
  double link_distance = 2.0;      ///< neighbours further apart than this, in spacings, are not linked (parts lying side by side)
  int min_points = 30;             ///< smaller regions are dropped
  double boundary_radius = 2.5;    ///< in-plane neighbourhood of the boundary test, in spacings
  double boundary_gap = 1.5707963; ///< [rad] a point is on the boundary when its neighbours leave a gap this wide
  double line_radius = 4.0;        ///< boundary neighbours fitted as a line segment, in spacings
  double line_linearity = 0.1;     ///< a fit is a line when its second / first eigenvalue is at most this
  LineDirectionSettings directions;
};

struct PlanarPatch {
  Vector3f normal = Vector3f::UnitZ();    ///< unit, the cloud's normal side (toward the sensor for scans)
  Vector3f centroid = Vector3f::Zero();   ///< [scene unit]
  float offset = 0.0f;                    ///< normal . x on the plane
  double area = 0.0;                      ///< [scene unit^2] points x spacing^2
  std::vector<std::uint32_t> indices;     ///< cloud points of the patch, ascending
  std::size_t boundary_points = 0;
  std::vector<Vector3f> edge_directions;  ///< dominant boundary line directions, strongest first (may be empty)
};

/// Planar patches of a cloud with unit normals (region growing from the flattest points, in index order
/// for ties: deterministic), largest first. `tree` is built over `cloud`. Throws InvalidArgument when the
/// cloud has no normals or spacing <= 0.
std::vector<PlanarPatch> extract_planar_patches(const PointCloud& cloud, const KdTree& tree, const PlanarPatchSettings& settings);

}  // namespace rpk::recognition
