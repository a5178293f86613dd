// Primitive closed meshes (box, sphere, cylinder, capsule) built as lofts through latitude loops.
#include "rpk/sim/primitives.hpp"

#include <cmath>

#include "rpk/core/error.hpp"
#include "rpk/sim/mesh_tools.hpp"
#include "sim/internal/mesh_builder.hpp"

namespace rpk::sim {

TriangleMesh make_box(const Eigen::Vector3d& size) {
  if (!(size.array() > 0).all()) throw InvalidArgument("make_box: every edge length must be > 0");
  TriangleMesh m;
  const Eigen::Vector3f h = (0.5 * size).cast<float>();
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  // Faces as quads (counter-clockwise from outside).
  const std::uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  orient_outward(m);
  return m;
}

namespace {
TriangleMesh revolve_profile(const std::vector<Eigen::Vector2d>& rz, int segments, double z_first, double z_last) {
  std::vector<internal::Loop> loops;
  for (const auto& p : rz) loops.push_back(internal::circle_loop(segments, p.x(), p.y()));
  return internal::loft(loops, false, {0, 0, z_first}, {0, 0, z_last});
}
}  // namespace

TriangleMesh make_sphere(double radius, int rings, int segments) {
  if (radius <= 0 || rings < 2 || segments < 3) throw InvalidArgument("make_sphere: need radius > 0, rings >= 2, segments >= 3");
  std::vector<Eigen::Vector2d> rz;
  for (int k = 1; k < rings; ++k) {
    const double polar = M_PI * k / rings;
    rz.emplace_back(radius * std::sin(polar), -radius * std::cos(polar));
  }
  return revolve_profile(rz, segments, -radius, radius);
}

TriangleMesh make_cylinder(double radius, double height, int segments) {
  if (radius <= 0 || height <= 0 || segments < 3) throw InvalidArgument("make_cylinder: need radius > 0, height > 0, segments >= 3");
  return revolve_profile({{radius, -0.5 * height}, {radius, 0.5 * height}}, segments, -0.5 * height, 0.5 * height);
}

TriangleMesh make_capsule(double radius, double height, int rings, int segments) {
  if (radius <= 0 || height <= 0 || rings < 2 || segments < 3)
    throw InvalidArgument("make_capsule: need radius > 0, height > 0, rings >= 2, segments >= 3");
  std::vector<Eigen::Vector2d> rz;
  for (int k = 1; k <= rings; ++k) {  // lower hemisphere, pole excluded, equator included
    const double polar = 0.5 * M_PI * k / rings;
    rz.emplace_back(radius * std::sin(polar), -0.5 * height - radius * std::cos(polar));
  }
  for (int k = rings; k >= 1; --k) {
    const double polar = 0.5 * M_PI * k / rings;
    rz.emplace_back(radius * std::sin(polar), 0.5 * height + radius * std::cos(polar));
  }
  return revolve_profile(rz, segments, -0.5 * height - radius, 0.5 * height + radius);
}

}  // namespace rpk::sim
