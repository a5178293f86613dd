#pragma once
// Closed primitive meshes for scene structure and analytic tests: boxes, UV spheres, cylinders and
// capsules (people figures), all centred at the origin with outward normals.
#include "rpk/core/triangle_mesh.hpp"

namespace rpk::sim {

/// Axis-aligned box with the given edge lengths [m], centred at the origin (12 triangles).
TriangleMesh make_box(const Eigen::Vector3d& size);
/// UV sphere of `radius` [m]: `rings` latitude bands, `segments` longitude steps.
TriangleMesh make_sphere(double radius, int rings = 24, int segments = 48);
/// Cylinder along z, z in [-height/2, height/2].
TriangleMesh make_cylinder(double radius, double height, int segments = 32);
/// Capsule along z: a cylinder of `height` between two hemispheres (total length height + 2 radius).
TriangleMesh make_capsule(double radius, double height, int rings = 8, int segments = 24);

}  // namespace rpk::sim
