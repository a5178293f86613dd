// Synthetic ground-truthed registration pairs (see registration_scenes.hpp).
#include "registration/registration_scenes.hpp"

#include <cmath>

#include "rpk/core/random.hpp"

namespace rpk::test {
namespace {
constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d blob_point(double th, double ph) {
  const double r = 1.0 + 0.12 * std::sin(3 * th) * std::cos(4 * ph) + 0.08 * std::cos(5 * th + ph);
  return r * Eigen::Vector3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
}

Eigen::Vector3f color_of(const Eigen::Vector3d& p) {
  return Eigen::Vector3f(float(0.5 + 0.4 * std::sin(4 * p.x() + 1.0)), float(0.5 + 0.4 * std::sin(3 * p.y() - 2 * p.z())),
                         float(0.5 + 0.4 * std::cos(5 * p.z())));
}

double depth_at(double x, double y) { return 2.0 + 0.12 * std::sin(5 * x) * std::cos(4 * y) + 0.1 * std::cos(3 * x + 2 * y); }
}  // namespace

PointCloud bumpy_blob_view(std::size_t n, const Eigen::Vector3d& view_dir, double crop, double sigma, std::uint64_t seed) {
  Rng rng(seed);
  PointCloud c;
  const Eigen::Vector3d v = view_dir.normalized();
  while (c.size() < n) {
    // Uniform on the unit sphere, then mapped to the blob (near-uniform density for small bumps).
    const double z = rng.uniform(-1.0, 1.0), ph = rng.uniform(0.0, 2 * kPi);
    const double th = std::acos(z);
    const Eigen::Vector3d p = blob_point(th, ph);
    if (p.dot(v) < -crop) continue;
    const double h = 1e-5;
    const Eigen::Vector3d dth = (blob_point(th + h, ph) - blob_point(th - h, ph)) / (2 * h);
    const Eigen::Vector3d dph = (blob_point(th, ph + h) - blob_point(th, ph - h)) / (2 * h);
    Eigen::Vector3d nrm = dth.cross(dph);
    if (nrm.norm() < 1e-9) continue;  // poles
    nrm.normalize();
    if (nrm.dot(p) < 0) nrm = -nrm;
    const Eigen::Vector3d noisy = p + Eigen::Vector3d(rng.normal(0, sigma), rng.normal(0, sigma), rng.normal(0, sigma));
    c.positions.push_back(noisy.cast<float>());
    c.normals.push_back(nrm.cast<float>());
    c.colors.push_back(color_of(p));
  }
  return c;
}

RegistrationPair blob_pair(std::size_t n_source, std::size_t n_target, double view_angle_deg, double sigma,
                           const Isometry3d& T_target_source, std::uint64_t seed) {
  RegistrationPair pair;
  const double a = view_angle_deg * kPi / 180.0;
  pair.target = bumpy_blob_view(n_target, Eigen::Vector3d(1, 0, 0.2), 0.2, sigma, seed);
  const Eigen::Vector3d vb(std::cos(a), std::sin(a), 0.2);
  pair.source = transformed(bumpy_blob_view(n_source, vb, 0.2, sigma, seed + 1000), T_target_source.inverse());
  pair.T_target_source = T_target_source;
  pair.scene_size = 2.0;
  return pair;
}

RegistrationPair depth_surface_pair(const PinholeCamera& cam, std::size_t n_source, double sigma,
                                    const Isometry3d& T_target_source, std::uint64_t seed) {
  RegistrationPair pair;
  PointCloud& t = pair.target;
  t.width = cam.width;
  t.height = cam.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const double x = (u - cam.cx) / cam.fx, y = (v - cam.cy) / cam.fy;
      const double z = depth_at(x, y);
      const bool hole = u > cam.width / 3 && u < cam.width / 3 + 3;  // a band of invalid pixels
      t.positions.push_back(hole ? Eigen::Vector3f(nan, nan, nan) : Eigen::Vector3f(float(x * z), float(y * z), float(z)));
      t.colors.push_back(hole ? Eigen::Vector3f(0, 0, 0) : color_of(Eigen::Vector3d(x * z, y * z, z)));
    }
  Rng rng(seed);
  PointCloud s;
  while (s.size() < n_source) {
    const double u = rng.uniform(0.1 * cam.width, 0.9 * cam.width), v = rng.uniform(0.1 * cam.height, 0.9 * cam.height);
    const double x = (u - cam.cx) / cam.fx, y = (v - cam.cy) / cam.fy, z = depth_at(x, y);
    const Eigen::Vector3d p(x * z, y * z, z);
    s.positions.push_back((p + Eigen::Vector3d(rng.normal(0, sigma), rng.normal(0, sigma), rng.normal(0, sigma))).cast<float>());
    s.colors.push_back(color_of(p));
  }
  pair.source = transformed(s, T_target_source.inverse());
  pair.T_target_source = T_target_source;
  pair.scene_size = 1.5;
  return pair;
}

double rotation_error_deg(const Isometry3d& e, const Isometry3d& t) { return rotation_angle(e.inverse() * t) * 180.0 / kPi; }
double translation_error(const Isometry3d& e, const Isometry3d& t) { return (e.translation() - t.translation()).norm(); }

}  // namespace rpk::test
