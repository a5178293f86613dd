#pragma once
// Scanned test scenes shared by the recognition tests (vector pairs and PPF): a structured-light scanner
// straight down from kSensor over a 0.3 m floor box whose top is z = 0, optionally with one part.
#include "rpk/core/camera.hpp"
#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/core/triangle_mesh.hpp"
#include "rpk/sim/raycast_scene.hpp"

namespace rpk::recognition::test_scenes {

inline const Eigen::Vector3d kSensor(0.0, 0.0, 0.45);  ///< [m] scanner centre

/// The scanner's camera unless a test asks for another: 320 x 240 pixels, 1.5 mm apart on the floor.
inline const PinholeCamera kCamera{.width = 320, .height = 240, .fx = 300.0, .fy = 300.0, .cx = 159.5, .cy = 119.5};

/// The structured-light scan of `rc` straight down from `sensor`.
PointCloud scan_from(const sim::RaycastScene& rc, const Eigen::Vector3d& sensor, const PinholeCamera& camera = kCamera);

/// The scan of the floor and, when `part` is given, the part at pose T_scene_part.
PointCloud scan_scene(const TriangleMesh* part, const Isometry3d& T_scene_part, const PinholeCamera& camera = kCamera);

}  // namespace rpk::recognition::test_scenes
