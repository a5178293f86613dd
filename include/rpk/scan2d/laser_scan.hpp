#pragma once
// A 2D laser scan as plain data (ranges + beam geometry + optional wheel odometry) and its conversion to
// 2D points in the sensor frame, dropping invalid ranges (0, at/above max range, NaN, Inf).
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "rpk/core/transforms.hpp"

namespace rpk::scan2d {

struct LaserScan2D {
  std::vector<float> ranges;       ///< [m], one per beam
  double angle_min = 0.0;          ///< bearing of beam 0 in the sensor frame [rad]
  double angle_increment = 0.0;    ///< [rad]
  double range_min = 0.0;          ///< [m] readings <= this are invalid
  double range_max = 0.0;          ///< [m] readings >= this are "no return" (0 = unknown, then only 0/NaN/Inf are invalid)
  double timestamp = 0.0;          ///< [s]
  std::optional<SE2> odometry;     ///< wheel odometry pose of the robot at this scan, if known
  SE2 T_robot_sensor;              ///< sensor mounting on the robot (e.g. a laser x-offset)
};

struct ScanPointsSettings {
  double min_range = 0.02;          ///< [m] readings closer than this are dropped
  double max_range_margin = 0.01;   ///< [m] readings within this of range_max count as "no return"
  double max_usable_range = 40.0;   ///< [m] readings beyond this are dropped (noisy far returns)
};

/// Valid points of a scan in the sensor frame, in beam order.
struct ScanPoints {
  std::vector<Eigen::Vector2d> points;  ///< [m] sensor frame
  std::vector<std::size_t> beams;       ///< beam index of each point
  std::size_t invalid = 0;              ///< dropped readings
};

ScanPoints scan_to_points(const LaserScan2D& scan, const ScanPointsSettings& settings = {});


}  // namespace rpk::scan2d
