#pragma once
// Scene preparation steps every detector (vector pairs, PPF, GRF) runs before matching: the unit check
// (a scene far smaller or larger than a model is almost always mm against m) and normals toward the sensor
// with the points that have none dropped (bin structure removal: internal/bin_structure.hpp).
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

}  // namespace rpk::recognition::internal
