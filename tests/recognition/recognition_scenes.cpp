// Scanned test scenes of the recognition tests (see recognition_scenes.hpp).
#include "recognition_scenes.hpp"
#include "rpk/sim/primitives.hpp"
#include "rpk/sim/raycast_scene.hpp"
#include "rpk/sim/structured_light_scanner.hpp"

namespace rpk::recognition::test_scenes {

PointCloud scan_scene(const TriangleMesh* part, const Isometry3d& T_scene_part, const PinholeCamera& camera) {
  sim::RaycastScene rc;
  sim::SceneObject fo;
  fo.T_scene_model = Isometry3d::Identity();
  fo.T_scene_model.translation() = Eigen::Vector3d(0, 0, -0.005);
  rc.add(sim::make_box({0.3, 0.3, 0.01}), fo);
  if (part) {
    sim::SceneObject po;
    po.instance_id = 1;
    po.T_scene_model = T_scene_part;
    rc.add(*part, po);
  }
  return scan_from(rc, kSensor, camera);
}

PointCloud scan_from(const sim::RaycastScene& rc, const Eigen::Vector3d& sensor, const PinholeCamera& camera) {
  Isometry3d T_scene_camera = Isometry3d::Identity();
  T_scene_camera.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  T_scene_camera.translation() = sensor;
  sim::StructuredLightSettings ss;
  ss.camera = camera;
  return sim::scan_structured_light(rc, T_scene_camera, ss).cloud;
}

}  // namespace rpk::recognition::test_scenes
