// 2D laser range finder: brute-force ray / segment intersection (floor plans have a few hundred
// segments) with the bearing jitter and range noise model of laser2d.hpp.
#include "rpk/sim/laser2d.hpp"

#include <cmath>
#include <limits>

#include "rpk/core/error.hpp"
#include "sim/internal/hash_noise.hpp"

namespace rpk::sim {

void laser_beam_geometry(const LaserRangeFinderSettings& s, double& start_angle, double& angle_increment) {
  if (s.beam_count < 2 || s.fov <= 0) throw InvalidArgument("LaserRangeFinderSettings: need beam_count >= 2 and fov > 0");
  start_angle = -0.5 * s.fov;
  angle_increment = (s.beam_count % 2 == 0) ? s.fov / s.beam_count : s.fov / (s.beam_count - 1);
}

double cast_ray_2d(const std::vector<Segment2D>& walls, const Eigen::Vector2d& o, const Eigen::Vector2d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& w : walls) {
    const Eigen::Vector2d e = w.b - w.a;
    const double den = d.x() * e.y() - d.y() * e.x();  // cross(d, e)
    if (std::abs(den) < 1e-15) continue;               // parallel
    const Eigen::Vector2d ao = w.a - o;
    const double t = (ao.x() * e.y() - ao.y() * e.x()) / den;  // o + t d = a + s e
    const double s = (ao.x() * d.y() - ao.y() * d.x()) / den;
    if (t > 1e-9 && s >= 0.0 && s <= 1.0 && t < best) best = t;
  }
  return best;
}

std::vector<float> simulate_laser_scan(const std::vector<Segment2D>& walls, const SE2& pose, const LaserRangeFinderSettings& s,
                                       std::uint64_t seed, std::uint64_t scan_index) {
  double start = 0, step = 0;
  laser_beam_geometry(s, start, step);
  std::vector<float> ranges(std::size_t(s.beam_count));
  const std::uint64_t stream = 0x1A5E000000000000ull ^ scan_index;
  for (int i = 0; i < s.beam_count; ++i) {
    double bearing = pose.theta + start + i * step;
    if (s.noise) bearing += s.angular_jitter * internal::hash_normal(seed, stream, 2 * std::uint64_t(i));
    const double r = cast_ray_2d(walls, pose.translation(), {std::cos(bearing), std::sin(bearing)});
    double m = r;
    if (std::isfinite(m) && s.noise) m += s.range_sigma * internal::hash_normal(seed, stream, 2 * std::uint64_t(i) + 1);
    ranges[std::size_t(i)] = float((std::isfinite(m) && m < s.max_range) ? std::max(0.0, m) : s.max_range);
  }
  return ranges;
}

}  // namespace rpk::sim
