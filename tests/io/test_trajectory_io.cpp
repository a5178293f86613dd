// Trajectory files: TUM / KITTI round trips, the Redwood .log reader on Open3D's test data, and broken
// files (each error must name the file and line).
#include <gtest/gtest.h>

#include <fstream>

#include "rpk/core/error.hpp"
#include "rpk/io/trajectory_io.hpp"
#include "testing/scenes.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;

namespace {
Trajectory random_trajectory(std::size_t n) {
  Trajectory t;
  for (std::size_t i = 0; i < n; ++i) t.push_back({1305031102.175304 + 0.033 * double(i), test::random_transform(3.0, 10.0, 100 + i)});
  return t;
}
void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}
/// Runs f, expects a ParseError whose message holds every needle.
template <class F>
void expect_parse_error(F f, std::size_t line, std::initializer_list<std::string> needles) {
  try {
    f();
    ADD_FAILURE() << "expected a ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    for (const auto& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what() << " lacks " << n;
  }
}
}  // namespace

TEST(TrajectoryIo, TumRoundTripKeepsTimestampsExactly) {
  const auto dir = test::scratch_dir("traj_tum_roundtrip");
  const Trajectory t = random_trajectory(25);
  io::write_tum_trajectory(dir / "t.txt", t);
  const Trajectory back = io::read_tum_trajectory(dir / "t.txt");
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back[i].timestamp, t[i].timestamp);
    EXPECT_LT((back[i].pose.matrix() - t[i].pose.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
  std::ifstream in(dir / "t.txt");
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(first.rfind("1305031102.175304 ", 0), 0u) << first;
}

TEST(TrajectoryIo, TumCommentsBlankLinesCrlfAndSorting) {
  const auto dir = test::scratch_dir("traj_tum_parse");
  write_text(dir / "t.txt",
             "# ground truth\n\n2.0 1 2 3 0 0 0 2\r\n   # indented comment\n1.0\t0 0 0 0 0 0.7071068 0.7071068\n");
  const auto t = io::read_tum_trajectory(dir / "t.txt");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].timestamp, 1.0);  // sorted
  EXPECT_NEAR(rotation_angle(t[0].pose), M_PI / 2, 1e-6);
  EXPECT_EQ(t[1].pose.translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_LT((t[1].pose.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);  // (0 0 0 2) normalized
  expect_parse_error([&] { io::read_tum_trajectory(dir / "t.txt", {.require_sorted = true}); }, 5, {"t.txt", "increasing"});
}

TEST(TrajectoryIo, TumBrokenFilesNameFileLineAndExpectation) {
  const auto dir = test::scratch_dir("traj_tum_broken");
  write_text(dir / "cols.txt", "# c\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n");
  expect_parse_error([&] { io::read_tum_trajectory(dir / "cols.txt"); }, 3, {"cols.txt", "expected 8 columns", "got 7"});
  write_text(dir / "nan.txt", "1 0 0 x 0 0 0 1\n");
  expect_parse_error([&] { io::read_tum_trajectory(dir / "nan.txt"); }, 1, {"nan.txt", "tz", "'x'"});
  write_text(dir / "inf.txt", "1 0 0 inf 0 0 0 1\n");
  expect_parse_error([&] { io::read_tum_trajectory(dir / "inf.txt"); }, 1, {"finite"});
  write_text(dir / "quat.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 0\n");
  expect_parse_error([&] { io::read_tum_trajectory(dir / "quat.txt"); }, 2, {"quat.txt", "quaternion"});
  EXPECT_THROW(io::read_tum_trajectory(dir / "missing.txt"), IoError);
  EXPECT_THROW(io::read_tum_trajectory(dir), IoError);  // a directory
  EXPECT_TRUE(io::read_tum_trajectory((write_text(dir / "empty.txt", "# nothing\n"), dir / "empty.txt")).empty());
}

TEST(TrajectoryIo, KittiRoundTripAndTimesFile) {
  const auto dir = test::scratch_dir("traj_kitti");
  Trajectory t = random_trajectory(10);
  io::write_kitti_trajectory(dir / "poses.txt", t);
  const auto back = io::read_kitti_trajectory(dir / "poses.txt");
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back[i].timestamp, double(i));  // no times file: line index
    EXPECT_LT((back[i].pose.matrix() - t[i].pose.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
  std::string times;
  for (std::size_t i = 0; i < t.size(); ++i) times += std::to_string(0.1 * double(i)) + "\n";
  write_text(dir / "times.txt", times);
  const auto timed = io::read_kitti_trajectory(dir / "poses.txt", dir / "times.txt");
  EXPECT_NEAR(timed.back().timestamp, 0.9, 1e-12);
  write_text(dir / "short_times.txt", "0\n0.1\n");
  expect_parse_error([&] { io::read_kitti_trajectory(dir / "poses.txt", dir / "short_times.txt"); }, 0, {"short_times.txt", "expected 10"});
  // KITTI-style 6-digit rounding is accepted and re-orthonormalized.
  write_text(dir / "rounded.txt", "1.000000e+00 9.043680e-12 2.326809e-11 5.551115e-17 9.043683e-12 1.000000e+00 2.392370e-10 "
                                  "3.330669e-16 2.326810e-11 2.392370e-10 9.999999e-01 -4.440892e-16\n");
  EXPECT_EQ(io::read_kitti_trajectory(dir / "rounded.txt").size(), 1u);
}

TEST(TrajectoryIo, KittiBrokenFiles) {
  const auto dir = test::scratch_dir("traj_kitti_broken");
  write_text(dir / "cols.txt", "1 0 0 0 0 1 0 0 0 0 1\n");
  expect_parse_error([&] { io::read_kitti_trajectory(dir / "cols.txt"); }, 1, {"cols.txt", "expected 12 columns"});
  write_text(dir / "notrot.txt", "2 0 0 0 0 1 0 0 0 0 1 0\n");
  expect_parse_error([&] { io::read_kitti_trajectory(dir / "notrot.txt"); }, 1, {"notrot.txt", "rotation"});
  write_text(dir / "mirror.txt", "-1 0 0 0 0 1 0 0 0 0 1 0\n");
  expect_parse_error([&] { io::read_kitti_trajectory(dir / "mirror.txt"); }, 1, {"det"});
}

TEST(TrajectoryIo, RedwoodLogOfOpen3dTestData) {
  RPK_REQUIRE_SHARED_DATA(log, "open3d_test_data/RGBD/trajectory.log");
  const auto entries = io::read_redwood_log(log);
  ASSERT_EQ(entries.size(), 5u);
  EXPECT_EQ(entries[1].id0, 1);
  EXPECT_EQ(entries[1].id2, 2);
  // First block of the file: row 1 = -0.27395921869 0.02181934590 -0.96149376630 -0.31057997014.
  EXPECT_NEAR(entries[0].pose(0, 0), -0.2739592186924325, 1e-9);
  EXPECT_NEAR(entries[0].pose(0, 3), -0.31057997014702826, 1e-12);
  EXPECT_NEAR(entries[0].pose(2, 3), 2.1264800183565487, 1e-12);
  const auto t = io::read_trajectory(log, io::TrajectoryFormat::redwood_log);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(t[4].timestamp, 4.0);
  // Consecutive living-room frames are a few millimetres apart.
  EXPECT_LT((t[1].pose.translation() - t[0].pose.translation()).norm(), 0.05);
  RPK_REQUIRE_SHARED_DATA(odo, "open3d_test_data/RGBD/odometry.log");
  const auto odometry = io::read_redwood_log(odo);  // tab-separated headers, space-aligned rows
  ASSERT_EQ(odometry.size(), 5u);
  EXPECT_EQ(odometry[0].pose.translation(), Eigen::Vector3d(2, 2, -0.3));
}

TEST(TrajectoryIo, RedwoodLogBrokenFiles) {
  const auto dir = test::scratch_dir("traj_log_broken");
  write_text(dir / "trunc.log", "0 0 1\n1 0 0 0\n0 1 0 0\n");
  expect_parse_error([&] { io::read_redwood_log(dir / "trunc.log"); }, 1, {"trunc.log", "truncated"});
  write_text(dir / "hdr.log", "0 0\n");
  expect_parse_error([&] { io::read_redwood_log(dir / "hdr.log"); }, 1, {"expected 3 columns"});
  write_text(dir / "row.log", "0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 2\n");
  expect_parse_error([&] { io::read_redwood_log(dir / "row.log"); }, 5, {"0 0 0 1"});
  EXPECT_THROW(io::trajectory_format_from_name("csv"), InvalidArgument);
  EXPECT_EQ(io::trajectory_format_from_name("kitti"), io::TrajectoryFormat::kitti);
}
