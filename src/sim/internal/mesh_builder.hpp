#pragma once
// Small helpers that build closed triangle meshes: lofts between closed vertex loops (the shape of
// every turned or hexagonal part), fans that cap a loop, and extrusion of a triangulated 2D region.
#include <array>
#include <cstdint>
#include <vector>

#include "rpk/core/triangle_mesh.hpp"

namespace rpk::sim::internal {

using Loop = std::vector<Eigen::Vector3d>;

/// Loft through loops of equal size. periodic: the last loop connects back to the first (torus-like
/// solids such as nuts, washers, elbows); otherwise both end loops are capped with a fan to the
/// given centre points. Orientation is fixed afterwards by orient_outward().
TriangleMesh loft(const std::vector<Loop>& loops, bool periodic, const Eigen::Vector3d& first_cap_centre = {},
                  const Eigen::Vector3d& last_cap_centre = {});

/// A triangulated planar region (counter-clockwise triangles) in (u, v).
struct Region2D {
  std::vector<Eigen::Vector2d> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

/// Prism over the region from w = 0 to w = height: top, bottom and one wall quad per boundary edge.
/// Coordinates map to (u, v, w) = (x, y, z).
TriangleMesh extrude(const Region2D& region, double height);

/// Closed loop of n points on a circle of `radius` in the plane z = z, starting at angle `phase`.
Loop circle_loop(int n, double radius, double z, double phase = 0.0);
/// Closed loop of n points (n divisible by 6) on a regular hexagon with the given distance across
/// flats, corners at angles 0, 60, ... degrees, sampled at the same angles as circle_loop(n, ...).
Loop hexagon_loop(int n, double across_flats, double z);

}  // namespace rpk::sim::internal
