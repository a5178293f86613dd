// Laser scan to 2D points with invalid-range handling.
#include "rpk/scan2d/laser_scan.hpp"

#include <cmath>

#include "rpk/core/error.hpp"

namespace rpk::scan2d {

ScanPoints scan_to_points(const LaserScan2D& scan, const ScanPointsSettings& settings) {
  if (!std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment))
    throw InvalidArgument("scan_to_points: angle_min and angle_increment must be finite");
  ScanPoints out;
  out.points.reserve(scan.ranges.size());
  out.beams.reserve(scan.ranges.size());
  const double lo = std::max(settings.min_range, scan.range_min);
  double hi = settings.max_usable_range > 0.0 ? settings.max_usable_range : INFINITY;
  if (scan.range_max > 0.0) hi = std::min(hi, scan.range_max - settings.max_range_margin);
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r <= lo || r >= hi) {
      ++out.invalid;
      continue;
    }
    const double a = scan.angle_min + double(i) * scan.angle_increment;
    out.points.emplace_back(r * std::cos(a), r * std::sin(a));
    out.beams.push_back(i);
  }
  return out;
}

}  // namespace rpk::scan2d
