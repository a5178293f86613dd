// Thermal camera: per-object temperatures by ray casting, separable Gaussian blur, additive NETD
// noise (the model in thermal_camera.hpp).
#include "rpk/sim/thermal_camera.hpp"

#include <algorithm>
#include <cmath>

#include "rpk/core/error.hpp"
#include "rpk/sim/rgbd_camera.hpp"
#include "sim/internal/hash_noise.hpp"

namespace rpk::sim {

PinholeCamera thermal_default_intrinsics() {
  return PinholeCamera{.width = 160, .height = 120, .fx = 147.0, .fy = 147.0, .cx = 79.5, .cy = 59.5};
}

namespace {
Image<float> gaussian_blur(const Image<float>& in, double sigma) {
  if (sigma <= 0) return in;
  const int r = std::max(1, int(std::ceil(3 * sigma)));
  std::vector<double> k(std::size_t(2 * r + 1));
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += k[std::size_t(i + r)] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (auto& v : k) v /= sum;
  Image<float> tmp(in.width, in.height), out(in.width, in.height);
  for (int v = 0; v < in.height; ++v)
    for (int u = 0; u < in.width; ++u) {
      double acc = 0;
      for (int i = -r; i <= r; ++i) acc += k[std::size_t(i + r)] * in.at(std::clamp(u + i, 0, in.width - 1), v);
      tmp.at(u, v) = float(acc);
    }
  for (int v = 0; v < in.height; ++v)
    for (int u = 0; u < in.width; ++u) {
      double acc = 0;
      for (int i = -r; i <= r; ++i) acc += k[std::size_t(i + r)] * tmp.at(u, std::clamp(v + i, 0, in.height - 1));
      out.at(u, v) = float(acc);
    }
  return out;
}
}  // namespace

Image<float> render_thermal(const RaycastScene& scene, const Isometry3d& T_scene_rgb, const ThermalCameraSettings& s,
                            std::uint64_t frame_index) {
  s.intrinsics.validate();
  const Isometry3d T = T_scene_rgb * s.T_rgb_thermal;
  const int W = s.intrinsics.width, H = s.intrinsics.height;
  std::vector<Ray> rays(std::size_t(W) * std::size_t(H));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      Ray& r = rays[std::size_t(v) * std::size_t(W) + std::size_t(u)];
      r.origin = T.translation().cast<float>();
      r.direction = (T.linear() * pixel_ray(s.intrinsics, u, v)).cast<float>();
    }
  const auto hits = scene.cast(rays, s.parallel);
  Image<float> t(W, H);
  for (std::size_t i = 0; i < hits.size(); ++i)
    t.pixels[i] = float(hits[i].hit() ? scene.object(hits[i].object).temperature : s.background_temperature);
  Image<float> out = gaussian_blur(t, s.blur_sigma);
  const std::uint64_t stream = 0x7E3A000000000000ull ^ frame_index;
  for (std::size_t i = 0; i < out.pixels.size(); ++i)
    out.pixels[i] += float(s.noise_sigma * internal::hash_normal(s.seed, stream, i));
  return out;
}

GrayImage16 thermal_to_raw(const Image<float>& kelvin) {
  GrayImage16 raw(kelvin.width, kelvin.height);
  for (std::size_t i = 0; i < kelvin.pixels.size(); ++i)
    raw.pixels[i] = std::uint16_t(std::clamp(std::lround(100.0 * double(kelvin.pixels[i])), 0L, 65535L));
  return raw;
}

}  // namespace rpk::sim
