// Loft, fan caps and extrusion for closed part meshes (see mesh_builder.hpp).
#include "sim/internal/mesh_builder.hpp"

#include <cmath>
#include <map>
#include <utility>

#include "rpk/core/error.hpp"
#include "rpk/sim/mesh_tools.hpp"

namespace rpk::sim::internal {

TriangleMesh loft(const std::vector<Loop>& loops, bool periodic, const Eigen::Vector3d& first_cap_centre,
                  const Eigen::Vector3d& last_cap_centre) {
  if (loops.size() < 2) throw InvalidArgument("loft: need at least two loops");
  const std::size_t n = loops.front().size();
  for (const auto& l : loops)
    if (l.size() != n || n < 3) throw InvalidArgument("loft: loops must have the same size (>= 3)");
  TriangleMesh mesh;
  for (const auto& l : loops)
    for (const auto& p : l) mesh.vertices.push_back(p.cast<float>());
  auto idx = [n](std::size_t loop, std::size_t j) { return std::uint32_t(loop * n + j % n); };
  const std::size_t strips = periodic ? loops.size() : loops.size() - 1;
  for (std::size_t i = 0; i < strips; ++i) {
    const std::size_t i1 = (i + 1) % loops.size();
    for (std::size_t j = 0; j < n; ++j) {
      const auto a = idx(i, j), b = idx(i, j + 1), c = idx(i1, j + 1), d = idx(i1, j);
      mesh.triangles.push_back({a, b, c});
      mesh.triangles.push_back({a, c, d});
    }
  }
  if (!periodic) {
    const auto c0 = std::uint32_t(mesh.vertices.size());
    mesh.vertices.push_back(first_cap_centre.cast<float>());
    const auto c1 = std::uint32_t(mesh.vertices.size());
    mesh.vertices.push_back(last_cap_centre.cast<float>());
    const std::size_t last = loops.size() - 1;
    for (std::size_t j = 0; j < n; ++j) {
      mesh.triangles.push_back({idx(0, j + 1), idx(0, j), c0});
      mesh.triangles.push_back({idx(last, j), idx(last, j + 1), c1});
    }
  }
  orient_outward(mesh);
  return mesh;
}

TriangleMesh extrude(const Region2D& region, double height) {
  TriangleMesh mesh;
  const auto nv = std::uint32_t(region.vertices.size());
  for (double w : {0.0, height})
    for (const auto& p : region.vertices) mesh.vertices.push_back(Eigen::Vector3f(float(p.x()), float(p.y()), float(w)));
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edge_use;
  for (const auto& t : region.triangles) {
    mesh.triangles.push_back({t[0] + nv, t[1] + nv, t[2] + nv});  // top, normal +w
    mesh.triangles.push_back({t[0], t[2], t[1]});                 // bottom, normal -w
    for (int k = 0; k < 3; ++k) ++edge_use[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [e, count] : edge_use) {
    (void)count;
    if (edge_use.count({e.second, e.first})) continue;  // interior edge
    const std::uint32_t a = e.first, b = e.second;
    // The region lies left of a->b, so the wall faces right: (a0, b0, b1), (a0, b1, a1).
    mesh.triangles.push_back({a, b, b + nv});
    mesh.triangles.push_back({a, b + nv, a + nv});
  }
  orient_outward(mesh);
  return mesh;
}

Loop circle_loop(int n, double radius, double z, double phase) {
  Loop l(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const double a = phase + 2.0 * M_PI * j / n;
    l[std::size_t(j)] = {radius * std::cos(a), radius * std::sin(a), z};
  }
  return l;
}

Loop hexagon_loop(int n, double across_flats, double z) {
  if (n % 6 != 0) throw InvalidArgument("hexagon_loop: segment count must be divisible by 6");
  const double apothem = 0.5 * across_flats;
  Loop l(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const double a = 2.0 * M_PI * j / n;
    // Edge k spans corners at 60k and 60(k+1) degrees; its normal points at 60k + 30 degrees.
    const double sector = std::floor(a / (M_PI / 3.0));
    const double r = apothem / std::cos(a - (sector * M_PI / 3.0 + M_PI / 6.0));
    l[std::size_t(j)] = {r * std::cos(a), r * std::sin(a), z};
  }
  return l;
}

}  // namespace rpk::sim::internal
