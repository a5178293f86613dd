// Laser odometry over a synthetic drive with drifting wheel odometry, and on the first Intel scans
// against the Freiburg benchmark relations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "room_raycaster.hpp"
#include "rpk/core/random.hpp"
#include "rpk/eval/relation_error.hpp"
#include "rpk/io/carmen.hpp"
#include "rpk/io/relations.hpp"
#include "rpk/scan2d/laser_odometry.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;
using namespace rpk::scan2d;

namespace {
constexpr double kDeg = M_PI / 180.0;

/// A drive through the L-shaped room; wheel odometry with a 3% scale error and a heading bias.
std::vector<LaserScan2D> synthetic_drive(std::vector<SE2>& truth) {
  const auto walls = test::l_shaped_room();
  std::vector<LaserScan2D> scans;
  SE2 pose{0.0, 0.0, 0.0}, odom = pose;
  Rng rng(3);
  for (int i = 0; i < 60; ++i) {
    const SE2 step{0.08, 0.0, (i < 30 ? 1.0 : -1.5) * kDeg};
    pose = pose * step;
    odom = odom * SE2{step.x * 1.03, 0.0, step.theta + 0.4 * kDeg};
    test::RenderSettings rs;
    rs.noise_sigma = 0.005;
    rs.seed = std::uint64_t(100 + i);
    auto s = test::render_scan(walls, pose, rs);
    s.timestamp = 0.1 * i;
    s.odometry = odom;
    scans.push_back(std::move(s));
    truth.push_back(pose);
  }
  return scans;
}
}  // namespace

TEST(LaserOdometry, DirectionalIcpBeatsDriftingWheelOdometry) {
  std::vector<SE2> truth;
  const auto scans = synthetic_drive(truth);
  for (bool local_map : {false, true}) {
    LaserOdometrySettings s;
    s.local_map = local_map;
    s.match.method = ScanMatchMethod::directional_icp;
    const auto r = run_laser_odometry(scans, s);
    ASSERT_EQ(r.steps.size(), scans.size());
    s.match.method = ScanMatchMethod::odometry;
    const auto o = run_laser_odometry(scans, s);
    // Compare end-to-end relative motion (first -> last scan) with the truth.
    auto rel_error = [&](const LaserOdometryResult& res) {
      const SE2 est = res.steps.front().pose.inverse() * res.steps.back().pose;
      const SE2 gt = truth.front().inverse() * truth.back();
      const SE2 e = gt.inverse() * est;
      return std::pair{std::hypot(e.x, e.y), std::abs(e.theta)};
    };
    const auto [t_lo, r_lo] = rel_error(r);
    const auto [t_odo, r_odo] = rel_error(o);
    EXPECT_LT(t_lo, 0.08) << "local_map=" << local_map;
    EXPECT_LT(r_lo, 1.0 * kDeg);
    EXPECT_GT(t_odo, 3 * t_lo);
    EXPECT_GT(r_odo, 3 * r_lo);
    EXPECT_EQ(r.fallbacks, 0u);
    EXPECT_GT(r.keyframes, 5u);
    EXPECT_LT(r.keyframes, scans.size());
  }
}

TEST(LaserOdometry, IntelFirstScansMatchTheBenchmarkRelations) {
  RPK_REQUIRE_SHARED_DATA(log_path, "freiburg_slam_benchmark_2d/intel.clf.gz");
  RPK_REQUIRE_SHARED_DATA(rel_path, "freiburg_slam_benchmark_2d/intel.relations");
  const auto log = io::read_carmen_log(log_path);
  // The scans covering the first relations (the relations start ~40 s into the log), at most 400 scans.
  const auto all_rels = io::read_relations(rel_path);
  ASSERT_FALSE(all_rels.empty());
  double t_begin = all_rels.front().t1;
  for (const auto& r : all_rels) t_begin = std::min({t_begin, r.t1, r.t2});
  std::vector<LaserScan2D> scans;
  for (std::size_t i = 0; i < log.scans.size() && scans.size() < 400; ++i) {
    const auto& c = log.scans[i];
    if (c.timestamp < t_begin - 1e-6) continue;
    LaserScan2D s;
    s.ranges = c.ranges;
    s.angle_min = c.start_angle;
    s.angle_increment = c.angular_resolution;
    s.range_max = 81.0;
    s.timestamp = c.timestamp;
    s.odometry = c.robot_pose;
    scans.push_back(std::move(s));
  }
  ASSERT_FALSE(scans.empty());
  const double t_end = scans.back().timestamp;
  std::vector<PoseRelation> rels;
  for (const auto& r : all_rels)
    if (r.t1 >= t_begin && r.t2 >= t_begin && r.t1 <= t_end && r.t2 <= t_end) rels.push_back({r.t1, r.t2, r.transform()});
  ASSERT_GE(rels.size(), 10u);
  auto evaluate = [&](ScanMatchMethod m) {
    LaserOdometrySettings s;
    s.match.method = m;
    const auto res = run_laser_odometry(scans, s);
    Trajectory traj;
    for (const auto& st : res.steps) traj.push_back({st.timestamp, st.pose.to_isometry3d()});
    return relation_error(traj, rels);
  };
  const auto odo = evaluate(ScanMatchMethod::odometry);
  const auto dicp = evaluate(ScanMatchMethod::directional_icp);
  std::printf("intel first %zu scans, %zu relations: odometry %.4f m %.3f deg, directional+icp %.4f m %.3f deg\n", scans.size(),
              rels.size(), odo.translation.mean, odo.rotation.mean, dicp.translation.mean, dicp.rotation.mean);
  EXPECT_EQ(dicp.missing, 0u);
  // The Intel odometry is good over the first minute; the scan matcher must stay within a few cm / tenths of a degree.
  EXPECT_LT(dicp.translation.mean, 0.05);
  EXPECT_LT(dicp.rotation.mean, 1.0);
  EXPECT_LT(dicp.translation.max, 0.3);
  EXPECT_LT(dicp.rotation.mean, odo.rotation.mean);
}
