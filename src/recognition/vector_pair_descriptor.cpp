// Vector-pair descriptor (thesis seed 003, Eq. 2.1): the angles between the normals of P, Q1, Q2 and the
// normal of the plane through them, each quantized into angle_step bins.
#include <algorithm>
#include <cmath>
#include "rpk/recognition/vector_pair_model.hpp"

namespace rpk::recognition {

int VectorPairModel::bins() const { return std::max(1, int(std::ceil(3.14159265358979 / angle_step - 1e-9))); }

bool vector_pair_key(const std::array<Vector3f, 3>& p, const std::array<Vector3f, 3>& n, double angle_step,
                     std::uint32_t& key, std::array<float, 3>* angles) {
  const Vector3f a = p[1] - p[0];
  const Vector3f b = p[2] - p[0];
  Vector3f plane = a.cross(b);  // Eq. (2.1): n = PQ1 x PQ2 / |PQ1 x PQ2|
  const float len = plane.norm();
  if (!(len > 1e-12f * (a.norm() * b.norm() + 1e-30f))) return false;
  plane /= len;
  const int bins = std::max(1, int(std::ceil(3.14159265358979 / angle_step - 1e-9)));
  std::uint32_t k = 0, mul = 1;
  for (int i = 0; i < 3; ++i) {
    const float c = std::clamp(n[std::size_t(i)].dot(plane), -1.0f, 1.0f);
    const float ang = std::acos(c);
    if (angles) (*angles)[std::size_t(i)] = ang;
    const int q = std::clamp(int(ang / angle_step), 0, bins - 1);
    k += std::uint32_t(q) * mul;
    mul *= std::uint32_t(bins);
  }
  key = k;
  return true;
}

}  // namespace rpk::recognition
