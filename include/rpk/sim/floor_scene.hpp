#pragma once
// The `floor` scene: a 2D floor plan (a corridor with rooms on both sides, doors, clutter) and a
// robot driving a loop through it with a 2D laser and wheel odometry that drifts (multiplicative
// velocity noise, a yaw-rate bias, and slip on some floor types). Output like the Freiburg 2D SLAM
// benchmark logs (Kuemmerle et al. 2009): a CARMEN log, ground-truth poses and a relations file.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "rpk/core/progress.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/sim/laser2d.hpp"

namespace rpk::sim {

struct FloorPlanSettings {
  int rooms_per_side = 3;
  double room_width = 4.0;      ///< [m] along the corridor
  double room_depth = 4.0;      ///< [m] away from the corridor
  double corridor_width = 2.0;  ///< [m]
  double door_width = 1.0;      ///< [m]
  int clutter_per_room = 3;     ///< boxes per room, kept off the robot's path
  double clutter_size = 0.5;    ///< [m] largest box edge
  double slippery_slip = 0.08;  ///< [1] wheel slip on slippery floors (every other room)
};

/// Axis-aligned floor patch where the wheels slip: odometry reports tv / (1 - slip).
struct SlipRegion {
  Eigen::AlignedBox2d box;
  double slip = 0.0;
};

struct FloorPlan {
  std::vector<Segment2D> walls;
  std::vector<SlipRegion> slippery;
  std::vector<Eigen::Vector2d> waypoints;  ///< the robot's loop (last returns to the first)
};

FloorPlan make_floor_plan(const FloorPlanSettings& settings = {}, std::uint64_t seed = 1);

struct OdometryNoiseSettings {
  double tv_sigma = 0.02;     ///< [1] relative noise on the measured translational velocity
  double rv_sigma = 0.02;     ///< [1] relative noise on the measured rotational velocity
  double rv_bias = 0.004;     ///< [rad/s] constant yaw-rate bias
  double rv_from_tv = 0.01;   ///< [rad/m] yaw error per metre driven (unequal wheel radii)
};

struct FloorSettings {
  FloorPlanSettings plan;
  LaserRangeFinderSettings laser;
  OdometryNoiseSettings odometry;
  int scan_count = 200;
  double scan_period = 0.2;      ///< [s] one laser scan and one odometry reading per period
  double speed = 0.6;            ///< [m/s] cruise speed
  double max_turn_rate = 0.9;    ///< [rad/s]
  double start_time = 1000.0;    ///< [s] timestamp of the first scan
  std::vector<int> near_offsets = {1, 5};  ///< relations between scan i and i + k
  int far_pairs = 20;            ///< relations between scans far apart in time but close in space
  double far_pair_distance = 1.0;  ///< [m] ground-truth distance limit for far pairs
  int far_pair_min_gap = 50;     ///< [scans]
  std::uint64_t seed = 1;
};

struct FloorRelation {
  std::size_t first = 0, second = 0;  ///< scan indices
  SE2 T_first_second;                 ///< ground-truth pose of `second` in the frame of `first`
};

struct FloorSequence {
  FloorPlan plan;
  std::vector<double> timestamps;       ///< [s]
  std::vector<SE2> groundtruth;         ///< true robot (= laser) pose per scan
  std::vector<SE2> odometry;            ///< drifting wheel-odometry pose per scan
  std::vector<double> odometry_tv, odometry_rv;  ///< measured velocities [m/s], [rad/s]
  std::vector<std::vector<float>> ranges;        ///< [m] one scan per timestamp
  std::vector<FloorRelation> relations;
  FloorSettings settings;
};

/// Presets: "small" (200 scans, 3 rooms a side: tests), "medium" (1000 scans, 4 rooms a side),
/// "large" (5000 scans, 6 rooms a side, 361 beams: benchmarks). Throws InvalidArgument.
FloorSettings floor_preset(const std::string& name);

FloorSequence simulate_floor(const FloorSettings& settings = {}, const ProgressCallback& progress = {});

/// Writes floor.clf (CARMEN FLASER + ODOM), groundtruth.txt (TUM, one pose per scan) and
/// floor.relations (Freiburg `t1 t2 x y z roll pitch yaw`) into the existing `folder`.
void write_floor_sequence(const FloorSequence& sequence, const std::filesystem::path& folder);

}  // namespace rpk::sim
