#include "testing/scenes.hpp"

#include <cmath>

#include "rpk/core/random.hpp"

namespace rpk::test {

PointCloud random_cloud(std::size_t n, float h, std::uint64_t seed) {
  Rng rng(seed);
  PointCloud c;
  c.positions.resize(n);
  for (auto& p : c.positions) p = Vector3f(float(rng.uniform(-h, h)), float(rng.uniform(-h, h)), float(rng.uniform(-h, h)));
  return c;
}

PointCloud sphere_cloud(std::size_t n, float r, std::uint64_t seed) {
  Rng rng(seed);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    Vector3d d(rng.normal(), rng.normal(), rng.normal());
    d.normalize();
    c.positions.push_back((r * d).cast<float>());
    c.normals.push_back(d.cast<float>());
  }
  return c;
}

PointCloud plane_cloud(std::size_t n, float h, std::uint64_t seed) {
  Rng rng(seed);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.positions.emplace_back(float(rng.uniform(-h, h)), float(rng.uniform(-h, h)), 0.0f);
    c.normals.emplace_back(0.0f, 0.0f, 1.0f);
  }
  return c;
}

PointCloud box_surface_cloud(std::size_t n, const Eigen::Vector3f& size, std::uint64_t seed) {
  Rng rng(seed);
  PointCloud c;
  const Vector3d half = 0.5 * size.cast<double>();
  const double areas[3] = {size.y() * size.z(), size.x() * size.z(), size.x() * size.y()};
  const double total = 2 * (areas[0] + areas[1] + areas[2]);
  for (std::size_t i = 0; i < n; ++i) {
    double pick = rng.uniform(0, total);
    int axis = 0;
    while (axis < 2 && pick >= 2 * areas[axis]) pick -= 2 * areas[axis++];
    const double sign = pick < areas[axis] ? -1.0 : 1.0;
    Vector3d p(rng.uniform(-half.x(), half.x()), rng.uniform(-half.y(), half.y()), rng.uniform(-half.z(), half.z()));
    p[axis] = sign * half[axis];
    Vector3d nrm = Vector3d::Zero();
    nrm[axis] = sign;
    c.positions.push_back(p.cast<float>());
    c.normals.push_back(nrm.cast<float>());
  }
  return c;
}

Isometry3d random_transform(double max_angle, double max_t, std::uint64_t seed) {
  Rng rng(seed);
  Vector3d axis(rng.normal(), rng.normal(), rng.normal());
  axis.normalize();
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(rng.uniform(0, max_angle), axis).toRotationMatrix();
  Vector3d t(rng.normal(), rng.normal(), rng.normal());
  T.translation() = t.normalized() * rng.uniform(0, max_t);
  return T;
}

}  // namespace rpk::test
