// Test helper: exact ray casting against 2D wall segments.
#include "room_raycaster.hpp"

#include <cmath>

#include "rpk/core/random.hpp"

namespace rpk::test {

std::vector<Wall2D> polygon_walls(const std::vector<Eigen::Vector2d>& c) {
  std::vector<Wall2D> w;
  for (std::size_t i = 0; i < c.size(); ++i) w.push_back({c[i], c[(i + 1) % c.size()]});
  return w;
}

std::vector<Wall2D> l_shaped_room() {
  auto w = polygon_walls({{-2, -3}, {10, -3}, {10, 2}, {5, 2}, {5, 6}, {-2, 6}});
  const auto pillar = polygon_walls({{2, 3}, {2.6, 3}, {2.6, 3.6}, {2, 3.6}});
  const auto box = polygon_walls({{6.5, -1.5}, {8, -1.8}, {8.3, -0.6}, {6.8, -0.3}});
  w.insert(w.end(), pillar.begin(), pillar.end());
  w.insert(w.end(), box.begin(), box.end());
  return w;
}

std::vector<Wall2D> corridor(double length, double width) {
  return {{{-0.5 * length, -0.5 * width}, {0.5 * length, -0.5 * width}}, {{-0.5 * length, 0.5 * width}, {0.5 * length, 0.5 * width}}};
}

scan2d::LaserScan2D render_scan(const std::vector<Wall2D>& walls, const SE2& T, const RenderSettings& s) {
  scan2d::LaserScan2D scan;
  scan.angle_min = s.angle_min;
  scan.angle_increment = s.angle_increment;
  scan.range_max = s.range_max;
  scan.ranges.resize(s.beams);
  Rng rng(s.seed);
  const Eigen::Vector2d o(T.x, T.y);
  for (std::size_t i = 0; i < s.beams; ++i) {
    const double a = T.theta + s.angle_min + double(i) * s.angle_increment;
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double best = s.range_max;
    for (const auto& w : walls) {
      // Solve o + t d = a + u (b - a), t > 0, u in [0, 1].
      const Eigen::Vector2d e = w.b - w.a;
      const double den = d.x() * (-e.y()) - d.y() * (-e.x());
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d r = w.a - o;
      const double t = (r.x() * (-e.y()) - r.y() * (-e.x())) / den;
      const double u = (d.x() * r.y() - d.y() * r.x()) / den;
      if (t > 1e-9 && u >= 0.0 && u <= 1.0 && t < best) best = t;
    }
    if (best < s.range_max && s.noise_sigma > 0.0) best += rng.normal(0.0, s.noise_sigma);
    scan.ranges[i] = float(best);
  }
  return scan;
}

}  // namespace rpk::test
