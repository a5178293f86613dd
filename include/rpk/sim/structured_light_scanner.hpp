#pragma once
// Simulated structured-light / laser triangulation scanner: a camera and a projector a baseline
// apart. A surface point is measured only if it is visible from both (occlusion shadows: the
// projector's ray to the point must reach it unobstructed). Noise model (docs/sim.md): the point
// moves along the camera ray by N(0, range_sigma^2) (sub-millimetre); returns beyond
// max_incidence_angle (from camera or projector) are lost.
#include <cstdint>

#include "rpk/core/camera.hpp"
#include "rpk/core/parallel.hpp"
#include "rpk/core/point_cloud.hpp"
#include "rpk/sim/raycast_scene.hpp"

namespace rpk::sim {

struct StructuredLightSettings {
  PinholeCamera camera{.width = 640, .height = 480, .fx = 600.0, .fy = 600.0, .cx = 319.5, .cy = 239.5};
  Eigen::Vector3d projector_in_camera{0.12, 0.0, 0.0};  ///< [m] projector centre in the camera frame (baseline)
  double range_sigma = 0.0002;          ///< [m] noise along the camera ray
  double max_incidence_angle = 1.40;    ///< [rad]
  double shadow_tolerance = 0.0005;     ///< [m] projector ray may stop this short of the point
  double min_range = 0.1;               ///< [m]
  double max_range = 3.0;               ///< [m]
  int stride = 1;                       ///< use every stride-th camera pixel
  std::uint64_t seed = 1;
  ParallelSettings parallel;
};

struct StructuredLightScan {
  PointCloud cloud;              ///< scene frame; normals (true surface), labels = instance id, scalar "class"
  std::vector<int> object;       ///< scene object index per point
  std::size_t camera_hits = 0;   ///< camera rays that hit something
  std::size_t shadowed = 0;      ///< hits not lit by the projector
  std::size_t grazing = 0;       ///< hits lost to the incidence limit
};

/// Scan from T_scene_camera (camera frame: x right, y down, z forward).
StructuredLightScan scan_structured_light(const RaycastScene& scene, const Isometry3d& T_scene_camera,
                                          const StructuredLightSettings& settings = {});

/// True if `point_scene` on object `object_index` is seen by a sensor centre at `origin_scene`
/// (the first hit along the ray is that object, within `tolerance` of the point).
bool visible_from(const RaycastScene& scene, const Eigen::Vector3f& origin_scene, const Eigen::Vector3f& point_scene,
                  int object_index, float tolerance);

}  // namespace rpk::sim
