#pragma once
// Small ground-truthed point sets generated in code for unit tests: sampled analytic surfaces with
// exact normals, and random rigid transforms. Fixed seeds.
#include <cstdint>

#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"

namespace rpk::test {

/// Uniform random points in the box [-half, half]^3.
PointCloud random_cloud(std::size_t n, float half_extent = 1.0f, std::uint64_t seed = 1);
/// Points on a sphere of `radius` with outward normals.
PointCloud sphere_cloud(std::size_t n, float radius = 1.0f, std::uint64_t seed = 2);
/// Points on the z = 0 plane patch [-half, half]^2 with normals +z.
PointCloud plane_cloud(std::size_t n, float half_extent = 1.0f, std::uint64_t seed = 3);
/// Points on the surface of an axis-aligned box centred at the origin, outward normals.
PointCloud box_surface_cloud(std::size_t n, const Eigen::Vector3f& size, std::uint64_t seed = 4);
/// Random rigid transform with rotation angle up to max_angle [rad] and translation up to max_t [m].
Isometry3d random_transform(double max_angle, double max_translation, std::uint64_t seed = 5);

}  // namespace rpk::test
