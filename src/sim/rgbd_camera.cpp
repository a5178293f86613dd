// Simulated Kinect-like RGB-D camera: ray casting per pixel, then the noise model of
// rgbd_camera.hpp (Khoshelham & Elberink 2012, Eq. (9): sigma grows with z^2).
#include "rpk/sim/rgbd_camera.hpp"

#include <algorithm>
#include <cmath>

#include "rpk/core/error.hpp"
#include "sim/internal/hash_noise.hpp"

namespace rpk::sim {

Eigen::Vector3d pixel_ray(const PinholeCamera& camera, double u, double v) {
  return camera.back_project(u, v, 1.0).normalized();
}

double depth_noise_sigma(const DepthNoiseSettings& noise, double z) { return noise.sigma_a + noise.sigma_b * z * z; }

RgbdFrame render_rgbd(const RaycastScene& scene, const Isometry3d& T_scene_camera, const RgbdCameraSettings& s,
                      std::uint64_t frame_index) {
  const PinholeCamera& cam = s.intrinsics;
  cam.validate();
  if (s.noise.depth_unit <= 0) throw InvalidArgument("DepthNoiseSettings.depth_unit must be > 0");
  const int W = cam.width, H = cam.height;
  const std::size_t n = std::size_t(W) * std::size_t(H);
  std::vector<Ray> rays(n);
  const Eigen::Matrix3d R = T_scene_camera.linear();
  const Eigen::Vector3f origin = T_scene_camera.translation().cast<float>();
  std::vector<double> dir_z(n);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::size_t i = std::size_t(v) * std::size_t(W) + std::size_t(u);
      const Eigen::Vector3d d = pixel_ray(cam, u, v);
      dir_z[i] = d.z();
      rays[i].origin = origin;
      rays[i].direction = (R * d).cast<float>();
    }
  const std::vector<RayHit> hits = scene.cast(rays, s.parallel);

  RgbdFrame f;
  f.depth = DepthImage(W, H, 0.0f);
  f.true_depth = DepthImage(W, H, 0.0f);
  f.color = ColorImage(W, H, Rgb8{0, 0, 0});
  f.instance = Image<std::int32_t>(W, H, -1);
  f.object = Image<std::int32_t>(W, H, -1);
  f.dynamic_mask = Image<std::uint8_t>(W, H, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const RayHit& h = hits[i];
    if (!h.hit()) continue;
    f.true_depth.pixels[i] = float(double(h.distance) * dir_z[i]);
    const SceneObject& o = scene.object(h.object);
    f.instance.pixels[i] = o.instance_id;
    f.object.pixels[i] = h.object;
    if (o.dynamic) f.dynamic_mask.pixels[i] = 255;
    const double cos_inc = std::max(0.0, double(-h.normal.dot(rays[i].direction)));
    const Eigen::Vector3f a = scene.albedo_at(h);
    const double shade = s.ambient + (1.0 - s.ambient) * cos_inc;
    for (int c = 0; c < 3; ++c)
      f.color.pixels[i][std::size_t(c)] = std::uint8_t(std::clamp(std::lround(255.0 * a[c] * shade), 0L, 255L));
  }
  // Measured depth: validity tests on the exact depth, then noise and quantization.
  const std::uint64_t stream = 0xD5A0000000000000ull ^ frame_index;
  const double jump_a = s.noise.edge_jump, jump_b = s.noise.edge_jump_relative;
  parallel_for(
      std::size_t(H),
      [&](std::size_t vb, std::size_t ve) {
        for (int v = int(vb); v < int(ve); ++v)
          for (int u = 0; u < W; ++u) {
            const std::size_t i = std::size_t(v) * std::size_t(W) + std::size_t(u);
            const double z = f.true_depth.pixels[i];
            if (z <= 0 || z < s.noise.min_depth || z > s.noise.max_depth) continue;
            const double cos_inc = -double(hits[i].normal.dot(rays[i].direction));
            if (cos_inc < std::cos(s.noise.max_incidence_angle)) continue;
            bool edge = false;
            const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
            for (int k = 0; k < 4 && !edge; ++k) {
              const int uu = u + du[k], vv = v + dv[k];
              if (!f.true_depth.contains(uu, vv)) continue;
              const double zn = f.true_depth.at(uu, vv);
              if (zn > 0 && z - zn > jump_a + jump_b * z) edge = true;  // a nearer surface occludes: far side drops
            }
            if (edge) continue;
            double zm = z;
            if (s.noise.enabled) zm += depth_noise_sigma(s.noise, z) * internal::hash_normal(s.seed, stream, i);
            zm = s.noise.depth_unit * std::round(zm / s.noise.depth_unit);
            f.depth.pixels[i] = zm > 0 ? float(zm) : 0.0f;
          }
      },
      {s.parallel.num_threads, 8});
  return f;
}

}  // namespace rpk::sim
