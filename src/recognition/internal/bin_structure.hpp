#pragma once
// Bin structure removal shared by the vector-pair detector (thesis seed 003, chapter 2), the PPF baseline
// and the GRF detector: up to max_planes sequential RANSAC planes, each split into connected inlier
// regions, then each region classified as bin structure or not.
//  - outline rule (default): the floor is the plane facing the sensor that lies farthest from it (its
//    regions larger than the hole patches below together span more than min_extent, and nothing lies
//    beyond it; of planes within one gate of the farthest, the one with most inliers); its regions are
//    removed except patches smaller than
//    floor_keep_fraction x min_extent (the floor seen through a part's holes). Regions of other planes are bin
//    structure when they reach the scene's outline (the 2D convex hull of the cloud seen along the floor
//    normal: the bin rims), or when they are roughly perpendicular to the floor (walls) and touch such a
//    region or another wall. Parts lying flat inside the bin are kept whatever their size.
//  - size rule (the earlier one, kept for comparison): regions larger than min_extent are removed.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>
#include "rpk/core/point_cloud.hpp"

namespace rpk::recognition::internal {

enum class BinStructureRule { outline, size };

struct BinStructureSettings {
  float plane_distance = 0.001f;  ///< [scene unit] plane inlier gate
  double min_fraction = 0.02;     ///< a best plane with fewer inliers (share of the scene) ends the search
  double min_extent = 0.1;        ///< [scene unit] size rule: regions whose bounding-box diagonal exceeds this are
                                  ///< removed; outline rule: the floor's regions must span at least this
  float connect_gap = 0.003f;     ///< [scene unit] inliers closer than this belong to one region
  int max_planes = 8;             ///< RANSAC planes examined
  int ransac_iterations = 200;    ///< plane hypotheses per plane
  std::uint64_t seed = 1;
  BinStructureRule rule = BinStructureRule::outline;
  /// [scene unit] sensor centre; non-finite (default): the plane with most inliers is taken as the floor
  Vector3f sensor_position = Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  double floor_max_tilt = 0.45;   ///< [rad] floor candidates: normal within this of the direction to the sensor
  double floor_keep_fraction = 0.1;  ///< floor patches smaller than this x min_extent are kept (seen through holes)
  /// The sensor cannot see through the floor: a floor candidate with more than this share of the scene
  /// beyond it (more than floor_below_gates plane gates, away from the sensor) is not the floor. In a medium
  /// bin whose floor a heap of flat flanges covers (seed 49) no floor region was large enough and the rim,
  /// 0.1 m up, was taken: every part lay "below the floor" and was dropped.
  double floor_below_fraction = 0.01;
  double floor_below_gates = 5.0;
  double wall_max_tilt = 0.45;    ///< [rad] walls: normal within this of perpendicular to the floor normal
  int extra_planes = 6;              ///< outline rule: planes examined below min_fraction ...
  double min_extra_fraction = 0.005; ///< ... down to this share of the scene (walls seen at a grazing angle)
  double wall_gap_spacings = 6.0;  ///< wall regions grow and touch with this x the median point spacing (at least connect_gap)
  float outline_margin = 0.0f;    ///< [scene unit] a region within this of the outline reaches it; 0 = connect_gap
  /// Outline rule: a floor found before (n, d; n toward the sensor). Its points within known_floor_gates x
  /// plane_distance are the first plane, and that plane is the floor. NaN = find the floor.
  Eigen::Vector4f known_floor = Eigen::Vector4f::Constant(std::numeric_limits<float>::quiet_NaN());
  double known_floor_gates = 2.0;
};

struct BinStructureResult {
  std::vector<std::size_t> keep;  ///< indices of the points off the bin structure, ascending
  std::size_t removed = 0;        ///< points removed
  int floor_plane = -1;           ///< index of the plane taken as the floor (outline rule), -1 = none
  /// The floor as (n, d) with n . p + d = 0 and n toward the sensor (the side the parts rest on); NaN = none
  Eigen::Vector4f floor = Eigen::Vector4f::Constant(std::numeric_limits<float>::quiet_NaN());
  int planes = 0;                 ///< RANSAC planes found
};

/// Scenes with fewer than 10 points are returned whole.
BinStructureResult remove_bin_structure(const PointCloud& scene, const BinStructureSettings& settings);

/// What every detector does with its downsampled scene: the bin structure removed in place, with the
/// detector's plane settings (plane_distance in scene voxels, plane_min_extent in model diameters,
/// plane_min_fraction, max_planes, seed, sensor_position). Returns the number of points removed.
template <class DetectorSettings>
BinStructureSettings bin_structure_settings_from(const DetectorSettings& s, float voxel_size, double largest_diameter) {
  BinStructureSettings bss;
  bss.plane_distance = float(s.plane_distance * voxel_size);
  bss.min_fraction = s.plane_min_fraction;
  bss.min_extent = s.plane_min_extent * largest_diameter;
  bss.connect_gap = 3.0f * voxel_size;
  bss.max_planes = s.max_planes;
  bss.seed = s.seed;
  bss.sensor_position = s.sensor_position;
  if constexpr (requires { s.floor; }) bss.known_floor = s.floor;
  return bss;
}

/// Bin structure removed from `scene` in place, only when a floor is found: a scene without a floor (a range
/// scan of a single object, or a scene whose table was already cut away) has no bin, and the outline rule
/// would otherwise take every planar patch reaching the cloud's outline for a rim (it removed 517 of 582
/// points of a Stanford bunny scan). `floor` (may be null) receives BinStructureResult::floor (NaN when
/// none). Returns the number of points removed.
template <class DetectorSettings>
std::size_t remove_bin_structure_from(PointCloud& scene, const DetectorSettings& s, float voxel_size,
                                      double largest_diameter, Eigen::Vector4f* floor = nullptr) {
  const BinStructureResult bin = remove_bin_structure(scene, bin_structure_settings_from(s, voxel_size, largest_diameter));
  if (floor) *floor = bin.floor;
  if (bin.floor_plane < 0 || bin.removed == 0) return 0;
  scene = select(scene, bin.keep);
  return bin.removed;
}

}  // namespace rpk::recognition::internal
