#include "rpk/core/camera.hpp"

#include <cmath>

#include "rpk/core/error.hpp"

namespace rpk {

void PinholeCamera::validate() const {
  if (width <= 0 || height <= 0)
    throw InvalidArgument("camera size must be positive, got " + std::to_string(width) + " x " + std::to_string(height));
  if (!std::isfinite(fx) || !std::isfinite(fy) || fx == 0.0 || fy == 0.0)
    throw InvalidArgument("camera focal lengths must be finite and non-zero");
  if (!std::isfinite(cx) || !std::isfinite(cy)) throw InvalidArgument("camera principal point must be finite");
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& p) const {
  if (!(p.z() > 0)) return std::nullopt;
  double x = p.x() / p.z(), y = p.y() / p.z();
  if (has_distortion()) {
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = xd;
    y = yd;
  }
  return Eigen::Vector2d(fx * x + cx, fy * y + cy);
}

Eigen::Vector2d PinholeCamera::undistort_normalized(double u, double v) const {
  const double xd = (u - cx) / fx, yd = (v - cy) / fy;
  if (!has_distortion()) return {xd, yd};
  double x = xd, y = yd;
  for (int it = 0; it < 20; ++it) {  // fixed-point iteration, converges for realistic lenses
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  return {x, y};
}

Eigen::Vector3d PinholeCamera::back_project(double u, double v, double z) const {
  const Eigen::Vector2d n = undistort_normalized(u, v);
  return {n.x() * z, n.y() * z, z};
}

PinholeCamera PinholeCamera::tum_fr1() { return {640, 480, 517.3, 516.5, 318.6, 255.3, 0.2624, -0.9531, -0.0054, 0.0026, 1.1633}; }
PinholeCamera PinholeCamera::tum_fr2() { return {640, 480, 520.9, 521.0, 325.1, 249.7, 0.2312, -0.7849, -0.0033, -0.0001, 0.9172}; }
PinholeCamera PinholeCamera::tum_fr3() { return {640, 480, 535.4, 539.2, 320.1, 247.6}; }
PinholeCamera PinholeCamera::icl_nuim() { return {640, 480, 481.20, -480.00, 319.50, 239.50}; }
PinholeCamera PinholeCamera::kinect_default() { return {640, 480, 525.0, 525.0, 319.5, 239.5}; }

namespace {
template <class DepthT, class ToMetres>
PointCloud back_project_impl(const Image<DepthT>& depth, const PinholeCamera& cam, const BackProjectSettings& s,
                             const ColorImage* color, ToMetres to_m) {
  if (s.stride < 1) throw InvalidArgument("back_project: stride must be >= 1");
  if (depth.width != cam.width || depth.height != cam.height)
    throw InvalidArgument("back_project: depth image is " + std::to_string(depth.width) + " x " + std::to_string(depth.height) +
                          " but the camera is " + std::to_string(cam.width) + " x " + std::to_string(cam.height));
  cam.validate();
  const bool with_color = color && color->width == depth.width && color->height == depth.height;
  PointCloud cloud;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int w = (depth.width + s.stride - 1) / s.stride, h = (depth.height + s.stride - 1) / s.stride;
  cloud.reserve(std::size_t(w) * std::size_t(h));
  for (int v = 0; v < depth.height; v += s.stride) {
    for (int u = 0; u < depth.width; u += s.stride) {
      const double z = to_m(depth.at(u, v));
      const bool valid = std::isfinite(z) && z > 0 && z >= s.min_depth && z <= s.max_depth;
      if (!valid && !s.organized) continue;
      if (valid) cloud.positions.push_back(cam.back_project(u, v, z).cast<float>());
      else cloud.positions.emplace_back(nan, nan, nan);
      if (with_color) {
        const Rgb8& c = color->at(u, v);
        cloud.colors.emplace_back(c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f);
      }
    }
  }
  if (s.organized) {
    cloud.width = w;
    cloud.height = h;
  }
  return cloud;
}
}  // namespace

PointCloud back_project(const DepthImage16& depth, const PinholeCamera& camera, const BackProjectSettings& s,
                        const ColorImage* color) {
  if (!(s.depth_scale > 0)) throw InvalidArgument("back_project: depth_scale must be positive");
  const double inv = 1.0 / s.depth_scale;
  return back_project_impl(depth, camera, s, color, [inv](std::uint16_t d) { return d * inv; });
}

PointCloud back_project(const DepthImage& depth, const PinholeCamera& camera, const BackProjectSettings& s,
                        const ColorImage* color) {
  return back_project_impl(depth, camera, s, color, [](float d) { return double(d); });
}

std::vector<ProjectedPoint> project(const PointCloud& cloud, const PinholeCamera& cam, const Eigen::Isometry3d& T_cw) {
  cam.validate();
  std::vector<ProjectedPoint> out;
  out.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.positions[i].allFinite()) continue;
    const Eigen::Vector3d pc = T_cw * cloud.positions[i].cast<double>();
    auto uv = cam.project(pc);
    if (!uv) continue;
    if (uv->x() < -0.5 || uv->y() < -0.5 || uv->x() >= cam.width - 0.5 || uv->y() >= cam.height - 0.5) continue;
    out.push_back({i, uv->x(), uv->y(), pc.z()});
  }
  return out;
}

}  // namespace rpk
