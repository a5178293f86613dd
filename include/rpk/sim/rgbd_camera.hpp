#pragma once
// Simulated pinhole RGB-D camera (Kinect-like). Depth noise model, documented in docs/sim.md:
//   z_meas = quantize(z + N(0, sigma(z)^2)),  sigma(z) = sigma_a + sigma_b z^2   (Khoshelham & Elberink
//   2012, "Accuracy and resolution of Kinect depth data", Eq. (9): error grows with the square of range),
//   quantize(x) = depth_unit * round(x / depth_unit);
// returns are missing (0) beyond [min_depth, max_depth], at incidence angles above
// max_incidence_angle, and on the far side of depth discontinuities (a 4-neighbour nearer by more
// than edge_jump + edge_jump_relative * z). Colour = albedo x (ambient + (1 - ambient) cos(incidence))
// with a light at the camera (Lambert). Camera frame: x right, y down, z forward.
#include <cstdint>

#include "rpk/core/camera.hpp"
#include "rpk/core/image.hpp"
#include "rpk/core/parallel.hpp"
#include "rpk/sim/raycast_scene.hpp"

namespace rpk::sim {

struct DepthNoiseSettings {
  bool enabled = true;                 ///< false: exact depth (still quantized)
  double sigma_a = 0.0010;             ///< [m] constant part of the depth noise
  double sigma_b = 0.0012;             ///< [1/m] growth with range: sigma = sigma_a + sigma_b z^2
  double depth_unit = 1.0 / 5000.0;    ///< [m] quantization step (TUM: 1/5000 m)
  double min_depth = 0.2;              ///< [m]
  double max_depth = 8.0;              ///< [m]
  double max_incidence_angle = 1.36;   ///< [rad] (78 deg) beyond this the return is lost
  double edge_jump = 0.02;             ///< [m] depth step that counts as a discontinuity
  double edge_jump_relative = 0.02;    ///< [1] added per metre of depth
};

struct RgbdCameraSettings {
  PinholeCamera intrinsics = PinholeCamera::kinect_default();
  DepthNoiseSettings noise;
  double ambient = 0.25;               ///< [1] share of light that is not direction dependent
  std::uint64_t seed = 1;
  ParallelSettings parallel;
};

struct RgbdFrame {
  DepthImage depth;                 ///< [m] measured (noise, quantization, missing = 0)
  DepthImage true_depth;            ///< [m] exact z of the first hit, 0 = no hit
  ColorImage color;
  Image<std::int32_t> instance;     ///< instance id of the object hit (-1 none)
  Image<std::int32_t> object;       ///< scene object index (-1 none)
  Image<std::uint8_t> dynamic_mask; ///< 255 where a dynamic object is hit
};

/// Unit ray direction (camera frame) of pixel (u, v); pixel centres are at integer coordinates.
Eigen::Vector3d pixel_ray(const PinholeCamera& camera, double u, double v);

/// Render one frame from T_scene_camera. frame_index feeds the noise so frames differ but repeat.
RgbdFrame render_rgbd(const RaycastScene& scene, const Isometry3d& T_scene_camera, const RgbdCameraSettings& settings = {},
                      std::uint64_t frame_index = 0);

/// sigma(z) of the depth noise model [m].
double depth_noise_sigma(const DepthNoiseSettings& noise, double z);

}  // namespace rpk::sim
