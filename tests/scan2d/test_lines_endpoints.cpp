// Tests of scan-to-points, split-and-merge line extraction and directional endpoints on exact walls.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "room_raycaster.hpp"
#include "rpk/core/error.hpp"
#include "rpk/scan2d/endpoint_matching.hpp"
#include "rpk/scan2d/laser_scan.hpp"
#include "rpk/scan2d/line_extraction.hpp"

using namespace rpk;
using namespace rpk::scan2d;

TEST(ScanToPoints, DropsInvalidRanges) {
  LaserScan2D s;
  s.angle_min = -M_PI / 2;
  s.angle_increment = M_PI / 2;
  s.range_max = 10.0;
  s.ranges = {1.0f, 0.0f, std::numeric_limits<float>::quiet_NaN(), 10.0f, std::numeric_limits<float>::infinity()};
  s.angle_increment = M_PI / 4;
  const auto p = scan_to_points(s);
  ASSERT_EQ(p.points.size(), 1u);
  EXPECT_EQ(p.invalid, 4u);
  EXPECT_EQ(p.beams[0], 0u);
  EXPECT_NEAR(p.points[0].x(), 0.0, 1e-12);
  EXPECT_NEAR(p.points[0].y(), -1.0, 1e-12);
}

TEST(LineExtraction, RectangleSeenAllAroundGivesFourWallsExactly) {
  const auto walls = test::polygon_walls({{-3, -2}, {4, -2}, {4, 3}, {-3, 3}});
  test::RenderSettings rs;
  rs.beams = 720;
  rs.angle_min = -M_PI;
  rs.angle_increment = 2 * M_PI / 720;
  const auto scan = test::render_scan(walls, {0.3, 0.2, 0.1}, rs);
  const auto pts = scan_to_points(scan);
  ASSERT_EQ(pts.points.size(), 720u);
  const auto segs = extract_lines(pts.points, {.distance_threshold = 0.01, .min_points = 5, .min_length = 0.5});
  // The scan starts mid-wall (behind the robot), so that wall comes out in two pieces.
  ASSERT_EQ(segs.size(), 5u);
  for (const auto& sg : segs) {
    EXPECT_LT(sg.rms, 1e-5);  // ranges are stored as float
    // Each segment lies on one wall line in the sensor frame: transform endpoints to the world.
    const SE2 T{0.3, 0.2, 0.1};
    const Eigen::Vector2d a = T * sg.start, b = T * sg.end;
    const bool on_vertical = std::abs(a.x() - b.x()) < 1e-4 && (std::abs(a.x() + 3) < 1e-4 || std::abs(a.x() - 4) < 1e-4);
    const bool on_horizontal = std::abs(a.y() - b.y()) < 1e-4 && (std::abs(a.y() + 2) < 1e-4 || std::abs(a.y() - 3) < 1e-4);
    EXPECT_TRUE(on_vertical || on_horizontal) << a.transpose() << " -> " << b.transpose();
  }
  double total = 0.0;
  for (const auto& sg : segs) total += sg.length();
  // Perimeter 24 m minus at most one beam spacing lost at each of the 4 corners and the seam.
  EXPECT_NEAR(total, 24.0, 0.3);
}

TEST(LineExtraction, SettingsFilterShortSegmentsAndGapsSplit) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 20; ++i) pts.emplace_back(1.0 + 0.05 * i, 2.0);   // 0.95 m line
  for (int i = 0; i < 20; ++i) pts.emplace_back(3.0 + 0.05 * i, 2.0);   // gap of 1.05 m, then a second line
  for (int i = 0; i < 3; ++i) pts.emplace_back(5.0, 2.0 + 0.05 * i);    // 3 points: too few
  const auto segs = extract_lines(pts, {.distance_threshold = 0.02, .min_points = 5, .min_length = 0.5, .max_gap = 0.3});
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_NEAR(segs[0].start.x(), 1.0, 1e-9);
  EXPECT_NEAR(segs[0].end.x(), 1.95, 1e-9);
  EXPECT_NEAR(segs[1].start.x(), 3.0, 1e-9);
  EXPECT_NEAR(std::abs(segs[1].normal.y()), 1.0, 1e-9);
  EXPECT_NEAR(segs[1].offset * segs[1].normal.y(), 2.0, 1e-9);
  EXPECT_THROW(extract_lines(pts, {.distance_threshold = 0.0}), InvalidArgument);
}

TEST(LineExtraction, TlsRefitAveragesNoise) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 40; ++i) pts.emplace_back(0.05 * i, 1.0 + ((i % 2) ? 0.005 : -0.005));
  const auto segs = extract_lines(pts, {.distance_threshold = 0.02, .min_points = 5, .min_length = 0.5});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(std::abs(segs[0].offset), 1.0, 1e-3);
  EXPECT_NEAR(segs[0].rms, 0.005, 1e-4);
}

TEST(DirectionalEndpoints, DirectionsPointIntoTheirSegment) {
  LineSegment2D s;
  s.start = {1, 1};
  s.end = {4, 5};
  const auto e = directional_endpoints({s});
  ASSERT_EQ(e.size(), 2u);
  EXPECT_NEAR((e[0].direction - Eigen::Vector2d(0.6, 0.8)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((e[1].direction + Eigen::Vector2d(0.6, 0.8)).norm(), 0.0, 1e-12);
  EXPECT_EQ(e[1].position, s.end);
}

TEST(EndpointMatching, DirectionGateRejectsOppositeEndpoints) {
  // Two endpoints at nearly the same place but pointing in opposite directions (ends of two walls meeting).
  std::vector<DirectionalEndpoint> ref{{{0, 0}, {1, 0}, 0}, {{0.1, 0}, {-1, 0}, 1}};
  std::vector<DirectionalEndpoint> cur{{{0.12, 0.0}, {1, 0}, 0}};
  const auto plain = match_endpoints(ref, cur, {}, {.distance_constraint = 2.0, .use_direction = false});
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_EQ(plain[0].reference, 1u);  // nearest, but wrong
  const auto directed = match_endpoints(ref, cur, {}, {.distance_constraint = 2.0, .use_direction = true, .angular_constraint_deg = 100});
  ASSERT_EQ(directed.size(), 1u);
  EXPECT_EQ(directed[0].reference, 0u);
  EXPECT_TRUE(match_endpoints(ref, cur, {5.0, 0.0, 0.0}, {.distance_constraint = 2.0}).empty());
}

TEST(EndpointMatching, RansacPoseRecoversKnownMotionDespiteOutlier) {
  const SE2 T{0.4, -0.2, 0.15};
  std::vector<DirectionalEndpoint> cur, ref;
  const std::vector<Eigen::Vector2d> pts{{1, 2}, {3, -1}, {-2, 0.5}, {4, 4}, {0, -3}};
  for (std::size_t i = 0; i < pts.size(); ++i) {
    cur.push_back({pts[i], {1, 0}, i});
    ref.push_back({T * pts[i], T.rotation() * Eigen::Vector2d(1, 0), i});
  }
  ref[4].position += Eigen::Vector2d(1.0, 1.0);  // one bad endpoint
  std::vector<EndpointMatch> m;
  for (std::size_t i = 0; i < pts.size(); ++i) m.push_back({i, i, 0.0});
  const auto r = pose_from_endpoint_matches(ref, cur, m);
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.inliers, 4u);
  EXPECT_NEAR(r.T_ref_cur.x, T.x, 1e-9);
  EXPECT_NEAR(r.T_ref_cur.y, T.y, 1e-9);
  EXPECT_NEAR(r.T_ref_cur.theta, T.theta, 1e-9);
}
