// The floor scene: the 2D laser matches analytic ranges, the written CARMEN log reads back through
// rpk::io and its relations agree with its own ground truth, scan endpoints lie on the walls at the
// true poses, odometry drifts, and the same seed writes the same bytes.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "rpk/io/carmen.hpp"
#include "rpk/io/relations.hpp"
#include "rpk/io/trajectory_io.hpp"
#include "rpk/sim/floor_scene.hpp"
#include "rpk/sim/laser2d.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;
using namespace rpk::sim;

namespace {

double distance_to_segment(const Eigen::Vector2d& p, const Segment2D& s) {
  const Eigen::Vector2d e = s.b - s.a;
  const double t = std::clamp((p - s.a).dot(e) / std::max(e.squaredNorm(), 1e-30), 0.0, 1.0);
  return (p - (s.a + t * e)).norm();
}

std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

FloorSettings small_floor(std::uint64_t seed) {
  FloorSettings s;
  s.scan_count = 200;
  s.seed = seed;
  return s;
}

}  // namespace

TEST(Laser2D, RangesInASquareRoomMatchGeometry) {
  std::vector<Segment2D> walls = {{{-2, -2}, {2, -2}}, {{2, -2}, {2, 2}}, {{2, 2}, {-2, 2}}, {{-2, 2}, {-2, -2}}};
  LaserRangeFinderSettings s;
  s.noise = false;
  s.beam_count = 360;
  s.fov = 2 * M_PI;
  const SE2 pose{0.5, -0.3, 0.4};
  const auto r = simulate_laser_scan(walls, pose, s, 1, 0);
  double start = 0, step = 0;
  laser_beam_geometry(s, start, step);
  EXPECT_NEAR(step, M_PI / 180.0, 1e-12);
  for (int i = 0; i < s.beam_count; ++i) {
    const double a = pose.theta + start + i * step, dx = std::cos(a), dy = std::sin(a);
    double t = 1e9;
    for (double wall : {-2.0, 2.0}) {
      if (std::abs(dx) > 1e-12 && (wall - pose.x) / dx > 0) t = std::min(t, (wall - pose.x) / dx);
      if (std::abs(dy) > 1e-12 && (wall - pose.y) / dy > 0) t = std::min(t, (wall - pose.y) / dy);
    }
    EXPECT_NEAR(r[std::size_t(i)], t, 1e-5) << i;
  }
  // Max range when nothing is hit.
  s.max_range = 1.0;
  for (float v : simulate_laser_scan(walls, pose, s, 1, 0)) EXPECT_EQ(v, 1.0f);
}

class FloorLogTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    seq_ = new FloorSequence(simulate_floor(small_floor(5)));
    dir_ = new std::filesystem::path(rpk::test::scratch_dir("sim_floor"));
    write_floor_sequence(*seq_, *dir_);
  }
  static void TearDownTestSuite() {
    delete seq_;
    delete dir_;
  }
  static FloorSequence* seq_;
  static std::filesystem::path* dir_;
};
FloorSequence* FloorLogTest::seq_ = nullptr;
std::filesystem::path* FloorLogTest::dir_ = nullptr;

TEST_F(FloorLogTest, RelationsHaveZeroErrorAgainstOwnGroundTruth) {
  const auto log = io::read_carmen_log(*dir_ / "floor.clf");
  EXPECT_EQ(log.scans.size(), 200u);
  EXPECT_EQ(log.odometry.size(), 200u);
  const Trajectory gt = io::read_tum_trajectory(*dir_ / "groundtruth.txt");
  ASSERT_EQ(gt.size(), 200u);
  for (std::size_t i = 0; i < gt.size(); ++i) EXPECT_DOUBLE_EQ(gt[i].timestamp, log.scans[i].timestamp);
  const auto relations = io::read_relations(*dir_ / "floor.relations");
  ASSERT_GT(relations.size(), 300u);
  std::size_t far = 0;
  for (const auto& r : relations) {
    const auto i = closest_pose_index(gt, r.t1, 1e-6), j = closest_pose_index(gt, r.t2, 1e-6);
    ASSERT_TRUE(i && j) << r.t1 << " " << r.t2;
    if (*j - *i >= 50) ++far;
    const Isometry3d expected = gt[*i].pose.inverse() * gt[*j].pose;
    const Isometry3d error = expected.inverse() * r.transform();
    EXPECT_LT(error.translation().norm(), 1e-6);
    EXPECT_LT(rotation_angle(error), 1e-6);
  }
  EXPECT_GT(far, 5u);  // loop-closure pairs exist
}

TEST_F(FloorLogTest, ScanEndpointsLieOnWallsAtTrueposes) {
  const auto log = io::read_carmen_log(*dir_ / "floor.clf");
  const Trajectory gt = io::read_tum_trajectory(*dir_ / "groundtruth.txt");
  const auto& walls = seq_->plan.walls;
  const auto& laser = seq_->settings.laser;
  std::size_t checked = 0;
  for (std::size_t k = 0; k < log.scans.size(); k += 10) {
    const auto& scan = log.scans[k];
    ASSERT_EQ(scan.ranges.size(), std::size_t(laser.beam_count));
    const SE2 pose = SE2::from_isometry3d(gt[k].pose);
    for (std::size_t b = 0; b < scan.ranges.size(); ++b) {
      const double r = scan.ranges[b];
      if (r >= laser.max_range) continue;
      const double a = pose.theta + scan.bearing(b);
      const Eigen::Vector2d p = pose.translation() + r * Eigen::Vector2d(std::cos(a), std::sin(a));
      double d = 1e9;
      for (const auto& w : walls) d = std::min(d, distance_to_segment(p, w));
      EXPECT_LT(d, 5 * laser.range_sigma + 5 * laser.angular_jitter * r + 1e-3) << "scan " << k << " beam " << b;
      ++checked;
    }
  }
  EXPECT_GT(checked, 2000u);
}

TEST_F(FloorLogTest, OdometryDriftsAndThePathStaysInsideTheFloor) {
  const auto& s = *seq_;
  const SE2 gt_motion = s.groundtruth.front().inverse() * s.groundtruth.back();
  const SE2 odom_motion = s.odometry.front().inverse() * s.odometry.back();
  const double drift = (gt_motion.translation() - odom_motion.translation()).norm();
  double path = 0;
  for (std::size_t i = 1; i < s.groundtruth.size(); ++i)
    path += (s.groundtruth[i].translation() - s.groundtruth[i - 1].translation()).norm();
  EXPECT_GT(path, 10.0);
  EXPECT_GT(drift, 0.02);
  EXPECT_LT(drift, 0.3 * path);
  // The robot never crosses a wall between consecutive poses.
  for (std::size_t i = 1; i < s.groundtruth.size(); ++i) {
    const Eigen::Vector2d a = s.groundtruth[i - 1].translation(), b = s.groundtruth[i].translation();
    const double step = (b - a).norm();
    if (step < 1e-9) continue;
    EXPECT_GT(cast_ray_2d(s.plan.walls, a, (b - a) / step), step) << "pose " << i;
  }
}

TEST(FloorScene, SameSeedSameBytes) {
  const auto a = rpk::test::scratch_dir("sim_floor_a"), b = rpk::test::scratch_dir("sim_floor_b"),
             c = rpk::test::scratch_dir("sim_floor_c");
  FloorSettings s = small_floor(9);
  s.scan_count = 60;
  write_floor_sequence(simulate_floor(s), a);
  write_floor_sequence(simulate_floor(s), b);
  s.seed = 10;
  write_floor_sequence(simulate_floor(s), c);
  for (const char* f : {"floor.clf", "groundtruth.txt", "floor.relations"}) {
    EXPECT_FALSE(file_bytes(a / f).empty());
    EXPECT_EQ(file_bytes(a / f), file_bytes(b / f)) << f;
  }
  EXPECT_NE(file_bytes(a / "floor.clf"), file_bytes(c / "floor.clf"));
}
