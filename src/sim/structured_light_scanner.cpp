// Structured-light scanner simulation: camera rays find surface points, projector rays decide
// whether each point is lit (triangulation needs both views, which produces occlusion shadows).
#include "rpk/sim/structured_light_scanner.hpp"

#include <cmath>

#include "rpk/core/error.hpp"
#include "rpk/sim/rgbd_camera.hpp"
#include "sim/internal/hash_noise.hpp"

namespace rpk::sim {

bool visible_from(const RaycastScene& scene, const Eigen::Vector3f& origin_scene, const Eigen::Vector3f& point_scene,
                  int object_index, float tolerance) {
  const Eigen::Vector3f d = point_scene - origin_scene;
  const float dist = d.norm();
  if (dist <= 0) return false;
  Ray r;
  r.origin = origin_scene;
  r.direction = d / dist;
  r.t_max = dist + tolerance;
  const RayHit h = scene.cast(r);
  return h.hit() && h.object == object_index && h.distance >= dist - tolerance;
}

StructuredLightScan scan_structured_light(const RaycastScene& scene, const Isometry3d& T_scene_camera,
                                          const StructuredLightSettings& s) {
  s.camera.validate();
  if (s.stride < 1) throw InvalidArgument("StructuredLightSettings.stride must be >= 1");
  std::vector<Ray> rays;
  for (int v = 0; v < s.camera.height; v += s.stride)
    for (int u = 0; u < s.camera.width; u += s.stride) {
      Ray r;
      r.origin = T_scene_camera.translation().cast<float>();
      r.direction = (T_scene_camera.linear() * pixel_ray(s.camera, u, v)).cast<float>();
      r.t_min = float(s.min_range);
      r.t_max = float(s.max_range);
      rays.push_back(r);
    }
  const auto hits = scene.cast(rays, s.parallel);
  const Eigen::Vector3f projector = (T_scene_camera * s.projector_in_camera).cast<float>();
  const double cos_max = std::cos(s.max_incidence_angle);
  std::vector<char> keep(rays.size(), 0);
  std::vector<char> shadow(rays.size(), 0), graze(rays.size(), 0);
  parallel_for(
      rays.size(),
      [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
          const RayHit& h = hits[i];
          if (!h.hit()) continue;
          const Eigen::Vector3f to_proj = (projector - h.point).normalized();
          if (-h.normal.dot(rays[i].direction) < cos_max || h.normal.dot(to_proj) < cos_max) {
            graze[i] = 1;
            continue;
          }
          if (!visible_from(scene, projector, h.point, h.object, float(s.shadow_tolerance))) {
            shadow[i] = 1;
            continue;
          }
          keep[i] = 1;
        }
      },
      {s.parallel.num_threads, 256});
  StructuredLightScan out;
  std::vector<float> cls;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (hits[i].hit()) ++out.camera_hits;
    out.shadowed += std::size_t(shadow[i]);
    out.grazing += std::size_t(graze[i]);
    if (!keep[i]) continue;
    const RayHit& h = hits[i];
    const double noisy = double(h.distance) + s.range_sigma * internal::hash_normal(s.seed, 0x5CA7ull, i);
    out.cloud.positions.push_back(rays[i].origin + float(noisy) * rays[i].direction);
    out.cloud.normals.push_back(h.normal);
    const SceneObject& o = scene.object(h.object);
    out.cloud.labels.push_back(o.instance_id);
    cls.push_back(float(o.class_id));
    out.object.push_back(h.object);
  }
  out.cloud.scalar_fields["class"] = std::move(cls);
  return out;
}

}  // namespace rpk::sim
