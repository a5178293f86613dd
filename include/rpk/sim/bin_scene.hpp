#pragma once
// The `bin` scene: parts dropped into a box with rigid-body physics (Bullet, behind this header)
// until at rest, then seen from above by a structured-light scanner and an RGB-D camera.
// Scene frame: origin at the centre of the bin floor, z up. Cameras look straight down.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rpk/core/progress.hpp"
#include "rpk/sim/parts.hpp"
#include "rpk/sim/rgbd_camera.hpp"
#include "rpk/sim/structured_light_scanner.hpp"

namespace rpk::sim {

/// RGB-D camera of the bin scene: 640 x 480, f = 570 px, Kinect-like noise.
RgbdCameraSettings bin_rgbd_defaults();

struct BinSettings {
  int part_count = 5;
  std::vector<std::string> part_types;      ///< drawn uniformly from these names; empty = whole catalogue
  Eigen::Vector3d bin_size{0.30, 0.22, 0.10};  ///< [m] inner length (x), width (y), wall height (z)
  double wall_thickness = 0.02;             ///< [m]
  double time_step = 1.0 / 240.0;           ///< [s] physics step
  int max_steps = 2400;                     ///< cap on physics steps (10 s at the default step)
  double rest_linear_velocity = 0.005;      ///< [m/s] a part is at rest below this ...
  double rest_angular_velocity = 0.1;       ///< [rad/s] ... and this
  int rest_steps = 30;                      ///< consecutive steps with every part at rest
  double friction = 0.6;
  double restitution = 0.05;
  double density = 7800.0;                  ///< [kg/m^3]
  double collision_margin = 0.0005;         ///< [m] Bullet's margin around each convex hull
  double camera_height = 0.60;              ///< [m] above the bin floor
  RgbdCameraSettings rgbd = bin_rgbd_defaults();
  StructuredLightSettings scanner;
  int visibility_samples = 500;             ///< surface samples per part for the visibility fraction
  std::uint64_t seed = 1;
  ParallelSettings parallel;
};

struct BinPart {
  std::string type;                               ///< model name
  int class_id = 0;
  int instance_id = 0;                            ///< 1-based; 0 / -1 are never parts
  Isometry3d T_scene_model = Isometry3d::Identity();
  double visibility = 0.0;                        ///< fraction of surface samples the scanner measures
};

struct BinScene {
  std::vector<PartModel> models;                  ///< the catalogue entries used (model frame)
  std::vector<BinPart> parts;
  StructuredLightScan scan;                       ///< scene-frame cloud with instance / class labels
  RgbdFrame rgbd;
  Isometry3d T_scene_scanner = Isometry3d::Identity();
  Isometry3d T_scene_camera = Isometry3d::Identity();
  PinholeCamera camera;                           ///< RGB-D intrinsics
  int physics_steps = 0;
  bool at_rest = false;                           ///< false: the step cap was reached first
  double final_max_speed = 0.0;                   ///< [m/s] fastest part at the last step
  int final_fastest_part = -1;                    ///< index in parts of that part
  BinSettings settings;
};

/// Presets: "small" (5 parts, 320 x 240 sensors: tests), "medium" (15 parts, 640 x 480),
/// "large" (40 parts in a 40 x 30 cm bin, 1280 x 960 scanner: benchmarks). Throws InvalidArgument.
BinSettings bin_preset(const std::string& name);

/// Drop parts, settle, render. Deterministic for a given seed and catalogue.
BinScene simulate_bin(const BinSettings& settings = {}, const std::vector<PartModel>& catalogue = builtin_parts(),
                      const ProgressCallback& progress = {});

/// The static bin (floor and four walls) as one mesh in the scene frame.
TriangleMesh bin_mesh(const BinSettings& settings);

/// A ray-casting scene with the bin and the parts at their poses (instance id / class id set).
RaycastScene make_bin_raycast_scene(const BinScene& scene);

/// Writes scene.ply, depth.png, color.png, scene.json and models/<type>.ply into `folder`, which must
/// exist. Depth PNG: 16 bit, depth_scale 5000 units per metre.
void write_bin_scene(const BinScene& scene, const std::filesystem::path& folder);

}  // namespace rpk::sim
