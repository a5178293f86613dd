// CARMEN log reader/writer: hand-written lines, round trips (plain and gzip), malformed lines under
// stop / skip, and the public Freiburg logs when present.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "rpk/core/error.hpp"
#include "rpk/io/carmen.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;
using namespace rpk::io;

namespace {
std::filesystem::path write_text(const std::filesystem::path& p, const std::string& s) {
  std::ofstream(p) << s;
  return p;
}
const char* kLog =
    "# a comment\n"
    "PARAM robot_frontlaser_offset 0.04 nohost 0\n"
    "ODOM 1.5 -2 0.25 0.3 -0.1 0 100.5 host1 100.6\n"
    "FLASER 4 1.0 2.5 81.9 0.5 1.5 -2 0.25 1.4 -2.1 0.2 100.75 host1 100.8\n"
    "NEFF 12.5 100.9 host 100.9\n"
    "ROBOTLASER1 0 -1.5708 3.14159 0.0174533 30 0.01 0 3 1 2 3 0 0.1 0.2 0.3 0.4 0.5 0.6 0 0 0 0 0 101.25 h 101.3\n";
}  // namespace

TEST(Carmen, ParsesEveryMessageType) {
  const auto dir = test::scratch_dir("carmen_parse");
  const auto log = read_carmen_log(write_text(dir / "a.clf", kLog));
  ASSERT_EQ(log.odometry.size(), 1u);
  EXPECT_DOUBLE_EQ(log.odometry[0].pose.x, 1.5);
  EXPECT_DOUBLE_EQ(log.odometry[0].rv, -0.1);
  EXPECT_DOUBLE_EQ(log.odometry[0].timestamp, 100.5);
  EXPECT_EQ(log.odometry[0].line, 3u);
  ASSERT_EQ(log.scans.size(), 2u);
  const auto& f = log.scans[0];
  EXPECT_EQ(f.kind, CarmenLaserKind::front);
  ASSERT_EQ(f.ranges.size(), 4u);
  EXPECT_FLOAT_EQ(f.ranges[2], 81.9f);
  EXPECT_DOUBLE_EQ(f.robot_pose.x, 1.4);
  EXPECT_DOUBLE_EQ(f.laser_pose.theta, 0.25);
  EXPECT_DOUBLE_EQ(f.timestamp, 100.75);
  EXPECT_EQ(f.host, "host1");
  // 4 beams over 180 deg, even count: -90, -45, 0, +45 deg.
  EXPECT_NEAR(f.start_angle, -M_PI / 2, 1e-12);
  EXPECT_NEAR(f.angular_resolution, M_PI / 4, 1e-12);
  const auto& r = log.scans[1];
  EXPECT_EQ(r.kind, CarmenLaserKind::robot_laser);
  EXPECT_DOUBLE_EQ(r.max_range, 30.0);
  EXPECT_EQ(r.ranges.size(), 3u);
  EXPECT_TRUE(r.remissions.empty());
  EXPECT_DOUBLE_EQ(r.laser_pose.x, 0.1);
  EXPECT_DOUBLE_EQ(r.robot_pose.theta, 0.6);
  EXPECT_EQ(log.params.at("robot_frontlaser_offset"), "0.04");
  EXPECT_EQ(log.ignored_messages, 1u);  // NEFF
  EXPECT_TRUE(log.skipped.empty());
}

TEST(Carmen, FlaserGeometryFollowsBeamCount) {
  double a, d;
  carmen_flaser_geometry(180, M_PI, a, d);
  EXPECT_NEAR(a + 179 * d, 89.0 * M_PI / 180, 1e-12);
  carmen_flaser_geometry(181, M_PI, a, d);
  EXPECT_NEAR(a + 180 * d, M_PI / 2, 1e-12);
  carmen_flaser_geometry(361, M_PI, a, d);
  EXPECT_NEAR(d, 0.5 * M_PI / 180, 1e-12);
}

TEST(Carmen, MalformedLinesStopWithLineNumberOrAreSkipped) {
  const auto dir = test::scratch_dir("carmen_bad");
  const std::string bad = std::string(kLog) +
                          "FLASER 5 1 2 3 0 0 0 0 0 0 7 h 7\n"       // line 7: 5 readings announced, 3 given
                          "ODOM 1 2 x 0 0 0 8 h 8\n"                 // line 8: not a number
                          "lowercase garbage\n";                     // line 9: unknown message
  const auto p = write_text(dir / "bad.clf", bad);
  try {
    read_carmen_log(p);
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 7u);
    EXPECT_NE(std::string(e.what()).find("bad.clf"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("line 7"), std::string::npos);
  }
  const auto log = read_carmen_log(p, {.on_error = OnError::skip});
  ASSERT_EQ(log.skipped.size(), 3u);
  EXPECT_EQ(log.skipped[0].line, 7u);
  EXPECT_EQ(log.skipped[1].line, 8u);
  EXPECT_NE(log.skipped[1].reason.find("not a number"), std::string::npos);
  EXPECT_EQ(log.skipped[2].line, 9u);
  EXPECT_EQ(log.scans.size(), 2u);
  EXPECT_EQ(log.odometry.size(), 1u);
  EXPECT_THROW(read_carmen_log(dir / "missing.clf"), IoError);
  EXPECT_THROW(read_carmen_log(dir), IoError);
}

TEST(Carmen, WriteReadRoundTripPlainAndGzip) {
  const auto dir = test::scratch_dir("carmen_roundtrip");
  const auto log = read_carmen_log(write_text(dir / "a.clf", kLog));
  for (const char* name : {"b.clf", "b.clf.gz"}) {
    write_carmen_log(dir / name, log);
    const auto back = read_carmen_log(dir / name);
    ASSERT_EQ(back.scans.size(), log.scans.size()) << name;
    ASSERT_EQ(back.odometry.size(), 1u);
    for (std::size_t i = 0; i < log.scans.size(); ++i) {
      EXPECT_EQ(back.scans[i].kind, log.scans[i].kind);
      EXPECT_EQ(back.scans[i].ranges, log.scans[i].ranges);
      EXPECT_DOUBLE_EQ(back.scans[i].timestamp, log.scans[i].timestamp);
      EXPECT_DOUBLE_EQ(back.scans[i].robot_pose.y, log.scans[i].robot_pose.y);
    }
    EXPECT_DOUBLE_EQ(back.odometry[0].pose.theta, 0.25);
    EXPECT_EQ(back.params.at("robot_frontlaser_offset"), "0.04");
  }
  // The gzip file really is compressed (magic bytes).
  std::ifstream gz(dir / "b.clf.gz", std::ios::binary);
  unsigned char m[2] = {0, 0};
  gz.read(reinterpret_cast<char*>(m), 2);
  EXPECT_EQ(m[0], 0x1f);
  EXPECT_EQ(m[1], 0x8b);
}

TEST(Carmen, TruncatedGzipIsAnError) {
  const auto dir = test::scratch_dir("carmen_trunc");
  CarmenLog log;
  for (int i = 0; i < 2000; ++i) {
    CarmenOdometry o;
    o.pose = {0.01 * i, 0.0, 0.0};
    o.timestamp = i;
    log.odometry.push_back(o);
  }
  write_carmen_log(dir / "o.clf.gz", log);
  std::string bytes;
  {
    std::ifstream in(dir / "o.clf.gz", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::ofstream(dir / "t.clf.gz", std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
  EXPECT_THROW(read_carmen_log(dir / "t.clf.gz"), IoError);
}

TEST(Carmen, ReadsThePublicFr079Log) {
  RPK_REQUIRE_SHARED_DATA(path, "freiburg_slam_benchmark_2d/fr079.clf.gz");
  const auto log = read_carmen_log(path);
  EXPECT_EQ(log.scans.size(), 4934u);
  EXPECT_EQ(log.odometry.size(), 8951u);
  EXPECT_EQ(log.scans.front().ranges.size(), 360u);
  EXPECT_NEAR(log.scans.front().angular_resolution, 0.5 * M_PI / 180, 1e-12);
  EXPECT_EQ(log.params.at("robot_frontlaser_offset"), "0.04");
  EXPECT_TRUE(log.skipped.empty());
}
