// Render cameras: look-at construction, orbit presets fitted to a box, and the JSON camera file.
#include "rpk/viz/render_camera.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "rpk/core/error.hpp"

namespace rpk::viz {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kMargin = 1.08;  // fitted views leave 8 % around the box
}  // namespace

void RenderCamera::validate() const {
  if (!is_finite(T_world_camera)) throw InvalidArgument("render camera: T_world_camera is not finite");
  if (projection == Projection::perspective && !(vertical_fov_deg > 0.0 && vertical_fov_deg < 180.0))
    throw InvalidArgument("render camera: vertical_fov_deg must be in (0, 180), got " + std::to_string(vertical_fov_deg));
  if (projection == Projection::orthographic && !(ortho_height > 0.0 && std::isfinite(ortho_height)))
    throw InvalidArgument("render camera: ortho_height must be > 0 [m], got " + std::to_string(ortho_height));
  if (!(near > 0.0)) throw InvalidArgument("render camera: near must be > 0 [m]");
}

double RenderCamera::pixels_per_unit(int height_px) const {
  if (projection == Projection::perspective)
    return 0.5 * double(height_px) / std::tan(0.5 * vertical_fov_deg * kPi / 180.0);
  return double(height_px) / ortho_height;
}

RenderCamera look_at(const Vector3d& eye, const Vector3d& target, const Vector3d& up, Projection projection) {
  const Vector3d forward = target - eye;
  if (!(forward.norm() > 1e-12)) throw InvalidArgument("look_at: eye and target coincide");
  const Vector3d z = forward.normalized();
  const Vector3d x_raw = z.cross(up);
  if (!(x_raw.norm() > 1e-9 * up.norm()) || up.norm() == 0.0)
    throw InvalidArgument("look_at: 'up' is parallel to the viewing direction");
  const Vector3d x = x_raw.normalized();
  const Vector3d y = z.cross(x);  // image down
  RenderCamera cam;
  cam.projection = projection;
  cam.T_world_camera.linear().col(0) = x;
  cam.T_world_camera.linear().col(1) = y;
  cam.T_world_camera.linear().col(2) = z;
  cam.T_world_camera.translation() = eye;
  return cam;
}

ViewPreset view_preset_from_name(const std::string& name) {
  if (name == "front") return ViewPreset::front;
  if (name == "top") return ViewPreset::top;
  if (name == "iso") return ViewPreset::iso;
  throw InvalidArgument("unknown view '" + name + "': expected front, top, iso or a camera .json file");
}

RenderCamera fit_view(const AxisAlignedBox& bounds_in, ViewPreset preset, int width, int height, Projection projection,
                      const Vector3d& world_up) {
  if (width <= 0 || height <= 0) throw InvalidArgument("fit_view: image size must be positive");
  if (!(world_up.norm() > 0) || !world_up.allFinite()) throw InvalidArgument("fit_view: 'up' must be a non-zero vector");
  AxisAlignedBox bounds = bounds_in;
  if (bounds.empty()) {
    bounds.min = Vector3f::Constant(-1.0f);
    bounds.max = Vector3f::Constant(1.0f);
  }
  const Vector3d center = bounds.center().cast<double>();
  const double radius = std::max(0.5 * double(bounds.diagonal()), 1e-3);
  Vector3d dir(0, 1, 0), up(0, 0, 1);  // front
  if (preset == ViewPreset::top) {
    dir = Vector3d(0, 0, -1);
    up = Vector3d(0, 1, 0);
  } else if (preset == ViewPreset::iso) {
    dir = Vector3d(-1, 1, -1).normalized();
  }
  // Presets are defined for z up; rotate them onto the requested up axis.
  const Eigen::Matrix3d R_up = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), world_up.normalized()).toRotationMatrix();
  dir = R_up * dir;
  up = R_up * up;
  const double aspect = double(width) / double(height);
  RenderCamera cam;
  if (projection == Projection::perspective) {
    // Closest distance along the view axis at which every box corner lies inside the (margin-shrunk)
    // frustum: |x| <= (d + z) tan(half_h) / margin for each corner (x, y, z) relative to the centre.
    cam = look_at(center - dir, center, up, projection);
    const Eigen::Matrix3d R = cam.T_world_camera.linear();
    const double tan_v = std::tan(0.5 * cam.vertical_fov_deg * kPi / 180.0), tan_h = tan_v * aspect;
    double distance = 0.0, max_z = 0.0;
    for (int c = 0; c < 8; ++c) {
      const Vector3d corner((c & 1) ? bounds.max.x() : bounds.min.x(), (c & 2) ? bounds.max.y() : bounds.min.y(),
                            (c & 4) ? bounds.max.z() : bounds.min.z());
      const Vector3d p = R.transpose() * (corner - center);
      distance = std::max({distance, kMargin * std::abs(p.x()) / tan_h - p.z(), kMargin * std::abs(p.y()) / tan_v - p.z()});
      max_z = std::max(max_z, -p.z());
    }
    distance = std::max({distance, 1.05 * max_z + 1e-3 * radius, 1e-3});
    cam.T_world_camera.translation() = center - distance * dir;
    cam.near = std::max(1e-4, 1e-4 * distance);
    return cam;
  }
  // Orthographic: fit the projected corners of the box, not its sphere (tight for flat scenes).
  cam = look_at(center - dir, center, up, projection);
  const Eigen::Matrix3d R = cam.T_world_camera.linear();
  double min_x = 1e300, max_x = -1e300, min_y = 1e300, max_y = -1e300;
  for (int c = 0; c < 8; ++c) {
    const Vector3d corner((c & 1) ? bounds.max.x() : bounds.min.x(), (c & 2) ? bounds.max.y() : bounds.min.y(),
                          (c & 4) ? bounds.max.z() : bounds.min.z());
    const Vector3d p = R.transpose() * (corner - center);
    min_x = std::min(min_x, p.x()); max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y()); max_y = std::max(max_y, p.y());
  }
  const double extent_x = std::max(max_x - min_x, 1e-3), extent_y = std::max(max_y - min_y, 1e-3);
  cam.ortho_height = kMargin * std::max(extent_y, extent_x / aspect);
  const Vector3d shift = R * Vector3d(0.5 * (min_x + max_x), 0.5 * (min_y + max_y), 0.0);
  cam.T_world_camera.translation() = center + shift - 3.0 * radius * dir;
  cam.near = 1e-6;
  return cam;
}

namespace {
Vector3d vec3(const nlohmann::json& j, const char* key, const std::string& source) {
  if (!j.contains(key)) throw ParseError(source, 0, std::string("missing field '") + key + "'");
  const auto& a = j.at(key);
  if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() || !a[2].is_number())
    throw ParseError(source, 0, std::string("field '") + key + "' must be an array of 3 numbers");
  return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()};
}
}  // namespace

RenderCamera parse_render_camera_json(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParseError(source, 0, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw ParseError(source, 0, "expected a JSON object with eye/target or T_world_camera");
  Projection projection = Projection::perspective;
  if (j.contains("projection")) {
    const auto p = j.at("projection").is_string() ? j.at("projection").get<std::string>() : std::string();
    if (p == "perspective") projection = Projection::perspective;
    else if (p == "orthographic") projection = Projection::orthographic;
    else throw ParseError(source, 0, "field 'projection' must be \"perspective\" or \"orthographic\"");
  }
  RenderCamera cam;
  try {
    if (j.contains("T_world_camera")) {
      const auto& m = j.at("T_world_camera");
      if (!m.is_array() || m.size() != 4) throw ParseError(source, 0, "field 'T_world_camera' must be 4 rows of 4 numbers");
      Eigen::Matrix4d M;
      for (int r = 0; r < 4; ++r) {
        if (!m[std::size_t(r)].is_array() || m[std::size_t(r)].size() != 4)
          throw ParseError(source, 0, "field 'T_world_camera' must be 4 rows of 4 numbers");
        for (int c = 0; c < 4; ++c) M(r, c) = m[std::size_t(r)][std::size_t(c)].get<double>();
      }
      cam.T_world_camera = isometry_from_matrix(M);
      cam.projection = projection;
    } else {
      const Vector3d up = j.contains("up") ? vec3(j, "up", source) : Vector3d::UnitZ();
      cam = look_at(vec3(j, "eye", source), vec3(j, "target", source), up, projection);
    }
    if (j.contains("fov_deg")) cam.vertical_fov_deg = j.at("fov_deg").get<double>();
    if (j.contains("ortho_height")) cam.ortho_height = j.at("ortho_height").get<double>();
    if (j.contains("near")) cam.near = j.at("near").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw ParseError(source, 0, std::string("bad camera field: ") + e.what());
  } catch (const ParseError&) {
    throw;
  } catch (const InvalidArgument& e) {
    throw ParseError(source, 0, e.what());
  }
  try {
    cam.validate();
  } catch (const InvalidArgument& e) {
    throw ParseError(source, 0, e.what());
  }
  return cam;
}

}  // namespace rpk::viz
