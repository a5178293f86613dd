#pragma once
// Scene preparation steps every detector (vector pairs, PPF, GRF) runs before matching: the unit check
// (a scene far smaller or larger than a model is almost always mm against m) and normals toward the sensor
// with the points that have none dropped, and bin structure removal only where there is a bin.
#include <string>
#include "bin_structure.hpp"
#include "rpk/core/point_cloud.hpp"

namespace rpk::recognition::internal {

/// Throws InvalidArgument naming `who`, the sizes and the ratio when scene_size / model_diameter lies outside
/// [1 / unit_ratio_limit, 10 x unit_ratio_limit].
void check_scene_units(const std::string& who, double scene_size, const std::string& model_name, double model_diameter,
                       double unit_ratio_limit);

/// PCA normals over `neighbors` nearest points, oriented toward `sensor`; points without a finite normal are
/// removed from the scene. Scenes with fewer than 10 points are left as they are.
void estimate_scene_normals(PointCloud& scene, int neighbors, const Vector3f& sensor, bool curvature, int num_threads);

/// Bin structure (internal/bin_structure.hpp) removed in place only when a floor is found: a scene without a
/// floor (a range scan of a single object, or a scene whose table was already cut away) has no bin, and the
/// outline rule would otherwise take every planar patch reaching the cloud's outline for a rim (it removed
/// 517 of 582 points of a Stanford bunny scan). Returns the number of points removed.
template <class DetectorSettings>
std::size_t remove_bin_structure_if_binned(PointCloud& scene, const DetectorSettings& s, float voxel_size,
                                           double largest_diameter) {
  const BinStructureResult bin = remove_bin_structure(scene, bin_structure_settings_from(s, voxel_size, largest_diameter));
  if (bin.floor_plane < 0 || bin.removed == 0) return 0;
  scene = select(scene, bin.keep);
  return bin.removed;
}

}  // namespace rpk::recognition::internal
