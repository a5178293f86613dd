// The `floor` scene: procedural floor plan, a unicycle robot following waypoints, the 2D laser
// model and drifting wheel odometry; written in the Freiburg benchmark layout (Kuemmerle et al.
// 2009, "On measuring the accuracy of SLAM algorithms": relations are ground-truth relative poses
// between scans, Eq. (1)'s delta_ij).
#include "rpk/sim/floor_scene.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/core/trajectory.hpp"
#include "rpk/io/carmen.hpp"
#include "rpk/io/relations.hpp"
#include "rpk/io/trajectory_io.hpp"

namespace rpk::sim {
namespace {

void add_box(std::vector<Segment2D>& walls, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const Eigen::Vector2d a = lo, b(hi.x(), lo.y()), c = hi, d(lo.x(), hi.y());
  walls.push_back({a, b});
  walls.push_back({b, c});
  walls.push_back({c, d});
  walls.push_back({d, a});
}

// A wall along x at height y from x0 to x1 with door gaps centred at `doors`.
void wall_with_doors(std::vector<Segment2D>& walls, double y, double x0, double x1, const std::vector<double>& doors, double door) {
  double x = x0;
  for (double c : doors) {
    walls.push_back({{x, y}, {c - 0.5 * door, y}});
    x = c + 0.5 * door;
  }
  walls.push_back({{x, y}, {x1, y}});
}

}  // namespace

FloorPlan make_floor_plan(const FloorPlanSettings& s, std::uint64_t seed) {
  if (s.rooms_per_side < 1 || s.room_width <= s.door_width || s.room_depth <= 1.0 || s.corridor_width <= 0.5)
    throw InvalidArgument("FloorPlanSettings: need rooms_per_side >= 1, room_width > door_width, room_depth > 1 m, corridor_width > 0.5 m");
  Rng rng(seed);
  FloorPlan plan;
  const double L = s.rooms_per_side * s.room_width, hc = 0.5 * s.corridor_width, D = s.room_depth;
  std::vector<double> doors;
  for (int k = 0; k < s.rooms_per_side; ++k) doors.push_back((k + 0.5) * s.room_width);
  wall_with_doors(plan.walls, hc, 0, L, doors, s.door_width);
  wall_with_doors(plan.walls, -hc, 0, L, doors, s.door_width);
  plan.walls.push_back({{0, -hc - D}, {L, -hc - D}});  // outer walls
  plan.walls.push_back({{0, hc + D}, {L, hc + D}});
  plan.walls.push_back({{0, -hc - D}, {0, hc + D}});
  plan.walls.push_back({{L, -hc - D}, {L, hc + D}});
  for (int k = 1; k < s.rooms_per_side; ++k) {  // room dividers
    const double x = k * s.room_width;
    plan.walls.push_back({{x, hc}, {x, hc + D}});
    plan.walls.push_back({{x, -hc}, {x, -hc - D}});
  }
  // Clutter: boxes in each room, away from the central strip the robot drives through.
  for (int side : {-1, 1})
    for (int k = 0; k < s.rooms_per_side; ++k) {
      const double cx = doors[std::size_t(k)];
      for (int c = 0; c < s.clutter_per_room; ++c) {
        const double w = rng.uniform(0.2, s.clutter_size), h = rng.uniform(0.2, s.clutter_size);
        const double left = rng.uniform() < 0.5 ? -1.0 : 1.0;
        const double x = cx + left * rng.uniform(1.0, 0.5 * s.room_width - 0.3 - 0.5 * w);
        const double yd = rng.uniform(0.5 + 0.5 * h, D - 0.3 - 0.5 * h);
        const double y = side * (hc + yd);
        add_box(plan.walls, {x - 0.5 * w, y - 0.5 * h}, {x + 0.5 * w, y + 0.5 * h});
      }
      if ((k + (side > 0 ? 1 : 0)) % 2 == 0)
        plan.slippery.push_back({Eigen::AlignedBox2d(Eigen::Vector2d(k * s.room_width, side > 0 ? hc : -hc - D),
                                                     Eigen::Vector2d((k + 1) * s.room_width, side > 0 ? hc + D : -hc)),
                                 s.slippery_slip});
    }
  // The loop: along the corridor, into every room on the way out and back, returning to the start.
  const double start_x = 0.6 * s.room_width * 0.5;
  plan.waypoints.push_back({start_x, 0});
  for (int k = 0; k < s.rooms_per_side; ++k) {
    const double x = doors[std::size_t(k)];
    plan.waypoints.push_back({x, 0});
    plan.waypoints.push_back({x, hc + 0.5 * D});
    plan.waypoints.push_back({x, 0});
  }
  for (int k = s.rooms_per_side - 1; k >= 0; --k) {
    const double x = doors[std::size_t(k)];
    plan.waypoints.push_back({x, 0});
    plan.waypoints.push_back({x, -hc - 0.5 * D});
    plan.waypoints.push_back({x, 0});
  }
  return plan;
}

FloorSettings floor_preset(const std::string& name) {
  FloorSettings s;
  if (name == "small") {
    s.scan_count = 200;
  } else if (name == "medium") {
    s.scan_count = 1000;
    s.plan.rooms_per_side = 4;
    s.far_pairs = 100;
  } else if (name == "large") {
    s.scan_count = 5000;
    s.plan.rooms_per_side = 6;
    s.laser.beam_count = 361;
    s.far_pairs = 500;
  } else {
    throw InvalidArgument("unknown floor preset '" + name + "' (known: small, medium, large)");
  }
  return s;
}

FloorSequence simulate_floor(const FloorSettings& s, const ProgressCallback& progress) {
  if (s.scan_count < 2 || s.scan_period <= 0 || s.speed <= 0 || s.max_turn_rate <= 0)
    throw InvalidArgument("FloorSettings: need scan_count >= 2, scan_period > 0, speed > 0, max_turn_rate > 0");
  FloorSequence out;
  out.settings = s;
  out.plan = make_floor_plan(s.plan, s.seed);
  Rng rng(s.seed ^ 0x0D0Full);
  const auto& wp = out.plan.waypoints;
  SE2 truth{wp[0].x(), wp[0].y(), 0.0}, odom = SE2::identity();
  // Odometry starts at the origin of its own frame, as on a real robot.
  std::size_t target = 1;
  const double dt = s.scan_period;
  for (int i = 0; i < s.scan_count; ++i) {
    double tv = 0, rv = 0;
    if (i > 0) {
      Eigen::Vector2d to = wp[target % wp.size()] - truth.translation();
      if (to.norm() < 0.25) {
        ++target;
        to = wp[target % wp.size()] - truth.translation();
      }
      const double err = normalize_angle(std::atan2(to.y(), to.x()) - truth.theta);
      rv = std::clamp(2.0 * err, -s.max_turn_rate, s.max_turn_rate);
      const double c = std::max(0.0, std::cos(err));
      tv = std::min(s.speed * c * c * c, to.norm() / dt);
      truth = truth * se2_exp(Eigen::Vector3d(tv * dt, 0, rv * dt));
      double slip = 0;
      for (const auto& r : out.plan.slippery)
        if (r.box.contains(truth.translation())) slip = r.slip;
      const double tv_m = tv * (1 + s.odometry.tv_sigma * rng.normal()) / (1 - slip);
      const double rv_m = rv * (1 + s.odometry.rv_sigma * rng.normal()) + s.odometry.rv_bias + s.odometry.rv_from_tv * tv;
      odom = odom * se2_exp(Eigen::Vector3d(tv_m * dt, 0, rv_m * dt));
      tv = tv_m;
      rv = rv_m;
    }
    out.timestamps.push_back(s.start_time + i * dt);
    out.groundtruth.push_back(truth);
    out.odometry.push_back(odom);
    out.odometry_tv.push_back(tv);
    out.odometry_rv.push_back(rv);
    out.ranges.push_back(simulate_laser_scan(out.plan.walls, truth, s.laser, s.seed, std::uint64_t(i)));
    if (progress && i % 50 == 0) progress(std::size_t(i), std::size_t(s.scan_count));
  }
  // Relations: near pairs in time, plus pairs revisiting the same place (loop closures).
  const std::size_t n = out.groundtruth.size();
  auto relate = [&](std::size_t a, std::size_t b) {
    out.relations.push_back({a, b, out.groundtruth[a].inverse() * out.groundtruth[b]});
  };
  for (std::size_t i = 0; i < n; ++i)
    for (int k : s.near_offsets)
      if (k > 0 && i + std::size_t(k) < n) relate(i, i + std::size_t(k));
  std::vector<std::pair<std::size_t, std::size_t>> candidates;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + std::size_t(std::max(1, s.far_pair_min_gap)); j < n; ++j)
      if ((out.groundtruth[i].translation() - out.groundtruth[j].translation()).norm() < s.far_pair_distance)
        candidates.emplace_back(i, j);
  const std::size_t k = std::min(candidates.size(), std::size_t(std::max(0, s.far_pairs)));
  std::vector<std::size_t> pick = rng.sample_indices(candidates.size(), k);
  std::sort(pick.begin(), pick.end());
  for (auto p : pick) relate(candidates[p].first, candidates[p].second);
  return out;
}

void write_floor_sequence(const FloorSequence& seq, const std::filesystem::path& folder) {
  if (!std::filesystem::is_directory(folder)) throw IoError(folder, "output folder does not exist");
  io::CarmenLog log;
  double start = 0, step = 0;
  laser_beam_geometry(seq.settings.laser, start, step);
  log.params["robot_front_laser_max"] = std::to_string(seq.settings.laser.max_range);
  for (std::size_t i = 0; i < seq.timestamps.size(); ++i) {
    io::CarmenOdometry o;
    o.pose = seq.odometry[i];
    o.tv = seq.odometry_tv[i];
    o.rv = seq.odometry_rv[i];
    o.timestamp = seq.timestamps[i];
    o.host = "rpk_sim";
    o.logger_timestamp = seq.timestamps[i];
    log.odometry.push_back(o);
    io::CarmenLaserScan l;
    l.kind = io::CarmenLaserKind::front;
    l.start_angle = start;
    l.angular_resolution = step;
    l.fov = seq.settings.laser.fov;
    l.max_range = seq.settings.laser.max_range;
    l.ranges = seq.ranges[i];
    l.laser_pose = seq.odometry[i];
    l.robot_pose = seq.odometry[i];
    l.timestamp = seq.timestamps[i];
    l.host = "rpk_sim";
    l.logger_timestamp = seq.timestamps[i];
    log.scans.push_back(l);
  }
  io::write_carmen_log(folder / "floor.clf", log);
  Trajectory gt;
  for (std::size_t i = 0; i < seq.timestamps.size(); ++i) gt.push_back({seq.timestamps[i], seq.groundtruth[i].to_isometry3d()});
  io::write_tum_trajectory(folder / "groundtruth.txt", gt);
  std::vector<io::Relation> rel;
  for (const auto& r : seq.relations)
    rel.push_back(io::Relation::from_transform(seq.timestamps[r.first], seq.timestamps[r.second], r.T_first_second.to_isometry3d()));
  io::write_relations(folder / "floor.relations", rel);
}

}  // namespace rpk::sim
