#pragma once
// Test helper: a tiny exact 2D ray caster over polygonal walls, to render synthetic laser scans with
// known sensor poses (ground truth for the scan2d tests).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "rpk/core/transforms.hpp"
#include "rpk/scan2d/laser_scan.hpp"

namespace rpk::test {

struct Wall2D {
  Eigen::Vector2d a, b;
};

/// Closed polygon -> its walls.
std::vector<Wall2D> polygon_walls(const std::vector<Eigen::Vector2d>& corners);
/// An L-shaped 12 m x 9 m room with a pillar and a box: enough structure to fix any 2D pose.
std::vector<Wall2D> l_shaped_room();
/// Two parallel walls `length` long, `width` apart, along x (a featureless corridor).
std::vector<Wall2D> corridor(double length, double width);

struct RenderSettings {
  std::size_t beams = 180;
  double angle_min = -1.5707963267948966;        ///< [rad]
  double angle_increment = 3.14159265358979 / 180.0;  ///< [rad]
  double range_max = 30.0;                        ///< [m]; no hit -> range_max
  double noise_sigma = 0.0;                       ///< [m] Gaussian range noise
  std::uint64_t seed = 11;
};

/// Scan seen from T_world_sensor.
scan2d::LaserScan2D render_scan(const std::vector<Wall2D>& walls, const SE2& T_world_sensor, const RenderSettings& s = {});

}  // namespace rpk::test
