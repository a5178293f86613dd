#pragma once
// Simulated thermal (LWIR) camera registered to the RGB-D camera by fixed extrinsics. Model
// (docs/sim.md): each pixel sees the temperature of the first surface its ray hits (per-object
// temperature, background_temperature for misses), the optics blur it with a Gaussian of
// blur_sigma pixels, and the sensor adds N(0, noise_sigma^2) (NETD). Output in kelvin.
#include <cstdint>

#include "rpk/core/camera.hpp"
#include "rpk/core/image.hpp"
#include "rpk/core/parallel.hpp"
#include "rpk/sim/raycast_scene.hpp"

namespace rpk::sim {

/// Default thermal intrinsics: 160 x 120, 57 degree horizontal field of view.
PinholeCamera thermal_default_intrinsics();

struct ThermalCameraSettings {
  PinholeCamera intrinsics = thermal_default_intrinsics();
  Isometry3d T_rgb_thermal = Isometry3d(Eigen::Translation3d(0.04, 0.0, 0.0));  ///< thermal pose in the RGB camera frame
  double background_temperature = 291.15;  ///< [K] rays that hit nothing
  double blur_sigma = 0.7;                 ///< [px] optical blur
  double noise_sigma = 0.05;               ///< [K] NETD
  std::uint64_t seed = 1;
  ParallelSettings parallel;
};

/// Temperatures [K] seen from the thermal camera at T_scene_rgb * T_rgb_thermal.
Image<float> render_thermal(const RaycastScene& scene, const Isometry3d& T_scene_rgb, const ThermalCameraSettings& settings = {},
                            std::uint64_t frame_index = 0);

/// Kelvin to 16-bit PNG units (centikelvin: value = round(100 K), clamped to 0..65535).
GrayImage16 thermal_to_raw(const Image<float>& kelvin);

}  // namespace rpk::sim
