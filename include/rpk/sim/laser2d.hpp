#pragma once
// Simulated 2D laser range finder over a floor plan of line segments (a plain 2D segment ray caster:
// Embree is for 3D). Noise model (docs/sim.md): each beam's bearing is jittered by
// N(0, angular_jitter^2) before casting, the range gets N(0, range_sigma^2); beams that hit nothing
// within max_range report max_range (the CARMEN convention for "no return").
// Beam geometry follows CARMEN's FLASER convention (rpk::io::carmen_flaser_geometry): start at -fov/2,
// step fov / n for an even beam count, fov / (n - 1) for an odd one.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "rpk/core/transforms.hpp"

namespace rpk::sim {

struct Segment2D {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  ///< [m]
  Eigen::Vector2d b = Eigen::Vector2d::Zero();  ///< [m]
};

struct LaserRangeFinderSettings {
  int beam_count = 181;
  double fov = 3.14159265358979323846;  ///< [rad]
  double max_range = 30.0;              ///< [m]
  double range_sigma = 0.01;            ///< [m]
  double angular_jitter = 0.0005;       ///< [rad] standard deviation of the bearing error
  bool noise = true;
};

/// Bearing of the first beam and the step between beams [rad].
void laser_beam_geometry(const LaserRangeFinderSettings& settings, double& start_angle, double& angle_increment);

/// Distance along the ray from `origin` in direction `direction` (unit) to the nearest segment, or
/// +inf if none is hit.
double cast_ray_2d(const std::vector<Segment2D>& walls, const Eigen::Vector2d& origin, const Eigen::Vector2d& direction);

/// One scan from the laser at `pose` (world frame). scan_index selects the noise stream.
std::vector<float> simulate_laser_scan(const std::vector<Segment2D>& walls, const SE2& pose,
                                       const LaserRangeFinderSettings& settings, std::uint64_t seed,
                                       std::uint64_t scan_index);

}  // namespace rpk::sim
