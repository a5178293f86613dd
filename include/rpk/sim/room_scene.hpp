#pragma once
// The `room` scene: a furnished room (walls, floor, ceiling, tables, boxes, checker-textured objects,
// warm objects) and an RGB-D camera on a smooth closed path (an ellipse with gentle height and gaze
// changes, so the end meets the start: a loop), optional people (warm capsule + head figures walking
// back and forth). Written in the TUM RGB-D layout (Sturm et al. 2012) plus thermal/, mask/ and
// calib.json; ICL-NUIM (Handa et al. 2014) was rendered the same way.
// World frame: z up, floor at z = 0, room centred on x = y = 0.
#include <cstdint>
#include <filesystem>
#include <string>

#include "rpk/core/progress.hpp"
#include "rpk/core/trajectory.hpp"
#include "rpk/sim/rgbd_camera.hpp"
#include "rpk/sim/thermal_camera.hpp"

namespace rpk::sim {

struct RoomSettings {
  Eigen::Vector3d room_size{6.0, 5.0, 2.8};  ///< [m]
  int frame_count = 300;
  double frame_rate = 30.0;                   ///< [Hz]
  double start_time = 1000.0;                 ///< [s] first timestamp
  Eigen::Vector2d path_radii{1.6, 1.1};       ///< [m] ellipse of the camera path about the room centre
  double camera_height = 1.35;                ///< [m]
  int people = 1;
  double person_speed = 0.8;                  ///< [m/s]
  RgbdCameraSettings rgbd;
  ThermalCameraSettings thermal;
  std::uint64_t seed = 1;
  ParallelSettings parallel;
};

/// Presets: "small" (20 frames, 320 x 240, 80 x 60 thermal: tests), "medium" (300 frames, 640 x 480),
/// "large" (1000 frames, 640 x 480, 2 people: benchmarks). Throws InvalidArgument.
RoomSettings room_preset(const std::string& name);

/// The camera pose (T_world_camera, camera x right, y down, z forward) at time fraction s in [0, 1];
/// s = 0 and s = 1 give the same pose.
Isometry3d room_camera_pose(const RoomSettings& settings, double s);

/// The static room plus people (dynamic objects, instance ids 1000 + k) at time t [s] from the start.
RaycastScene make_room_scene(const RoomSettings& settings);
/// Move the people of a scene made by make_room_scene to time t [s].
void pose_room_people(RaycastScene& scene, const RoomSettings& settings, double t);

struct RoomSequenceInfo {
  std::size_t frames = 0;
  std::size_t dynamic_pixels = 0;  ///< mask pixels over all frames
  Trajectory groundtruth;          ///< T_world_camera (RGB / depth camera) per frame
};

/// Renders every frame and writes the TUM layout into the existing `folder`:
/// rgb/<t>.png, depth/<t>.png (16 bit, 5000 per metre), thermal/<t>.png (16 bit centikelvin),
/// mask/<t>.png (8 bit, 255 = dynamic), rgb.txt, depth.txt, thermal.txt, mask.txt, groundtruth.txt,
/// calib.json. Frames are streamed, not kept in memory.
RoomSequenceInfo simulate_room(const RoomSettings& settings, const std::filesystem::path& folder,
                               const ProgressCallback& progress = {});

}  // namespace rpk::sim
