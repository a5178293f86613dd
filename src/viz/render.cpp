// CPU point / mesh renderer: points become screen-space disks (splats) of a fixed pixel diameter,
// triangles are rasterized with edge functions (Pineda, "A parallel algorithm for polygon
// rasterization", SIGGRAPH 1988), and both share one z-buffer. Shading is a headlight: brightness
// grows with |n . v| (two-sided, so flipped normals still read), or depth cueing when no normals exist.
#include "rpk/viz/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "viz/internal/overlay.hpp"
#include "rpk/core/error.hpp"

namespace rpk::viz {
namespace {

constexpr float kAmbient = 0.3f;  // brightness of a surface seen edge-on

bool is_scalar_mode(ColorBy m) { return m == ColorBy::height || m == ColorBy::curvature || m == ColorBy::field; }

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Deterministic keep decision for decimation: a hash of (seed, layer, index) against the keep ratio.
bool keep_point(std::uint64_t seed, std::size_t layer, std::size_t index, double ratio) {
  if (ratio >= 1.0) return true;
  const std::uint64_t h = mix(seed ^ mix((std::uint64_t(layer) << 40) ^ std::uint64_t(index)));
  return double(h >> 11) * (1.0 / 9007199254740992.0) < ratio;
}

struct Projector {
  Eigen::Matrix3d R_cw;
  Vector3d t_cw;
  Projection projection;
  double f, cx, cy, near;

  Projector(const RenderCamera& cam, int w, int h) {
    const Isometry3d T_cw = cam.T_world_camera.inverse();
    R_cw = T_cw.linear();
    t_cw = T_cw.translation();
    projection = cam.projection;
    f = cam.pixels_per_unit(h);
    cx = 0.5 * double(w - 1);
    cy = 0.5 * double(h - 1);
    near = cam.near;
  }
  Vector3d to_camera(const Vector3f& p) const { return R_cw * p.cast<double>() + t_cw; }
  // Pixel coordinates and depth; false when the point is behind the near plane.
  bool project(const Vector3d& pc, double& u, double& v) const {
    if (!(pc.z() >= near)) return false;
    if (projection == Projection::perspective) {
      u = cx + f * pc.x() / pc.z();
      v = cy + f * pc.y() / pc.z();
    } else {
      u = cx + f * pc.x();
      v = cy + f * pc.y();
    }
    return std::isfinite(u) && std::isfinite(v);
  }
  Vector3d view_direction(const Vector3d& pc) const {  // from the surface towards the eye
    if (projection == Projection::orthographic) return {0, 0, -1};
    const double n = pc.norm();
    return n > 0 ? Vector3d(-pc / n) : Vector3d(0, 0, -1);
  }
};

struct Splat {
  float u, v, depth;
  float shade;  // < 0: use depth cueing
  Color color;
};

std::string scalar_caption(const ColorSpec& spec) {
  switch (spec.mode) {
    case ColorBy::height: return "height z [m]";
    case ColorBy::curvature: return "curvature";
    case ColorBy::field: return spec.field;
    default: return "";
  }
}

}  // namespace

ColorSpec color_spec_from_name(const std::string& name) {
  ColorSpec s;
  if (name == "auto") s.mode = ColorBy::automatic;
  else if (name == "rgb") s.mode = ColorBy::rgb;
  else if (name == "label") s.mode = ColorBy::label;
  else if (name == "height") s.mode = ColorBy::height;
  else if (name == "normal") s.mode = ColorBy::normal;
  else if (name == "curvature") s.mode = ColorBy::curvature;
  else if (name.rfind("field:", 0) == 0 && name.size() > 6) {
    s.mode = ColorBy::field;
    s.field = name.substr(6);
  } else {
    throw InvalidArgument("unknown colour mode '" + name +
                          "': expected auto, rgb, label, height, normal, curvature or field:NAME");
  }
  return s;
}

ColorBy resolved_mode(const PointCloud& cloud, const ColorSpec& spec) {
  if (spec.mode != ColorBy::automatic) return spec.mode;
  if (cloud.has_colors()) return ColorBy::rgb;
  if (cloud.has_labels()) return ColorBy::label;
  return ColorBy::height;
}

std::vector<float> scalar_values(const PointCloud& cloud, const ColorSpec& spec) {
  switch (resolved_mode(cloud, spec)) {
    case ColorBy::height: {
      std::vector<float> z(cloud.size());
      for (std::size_t i = 0; i < cloud.size(); ++i) z[i] = cloud.positions[i].z();
      return z;
    }
    case ColorBy::curvature:
      if (!cloud.has_curvatures()) throw InvalidArgument("colour by curvature: the cloud has no curvature attribute");
      return cloud.curvatures;
    case ColorBy::field:
      return cloud.scalar_field(spec.field);
    default: return {};
  }
}

std::vector<Color> point_colors(const PointCloud& cloud, const ColorSpec& spec, const ScalarRange& range) {
  const ColorBy mode = resolved_mode(cloud, spec);
  std::vector<Color> out(cloud.size(), spec.uniform_color);
  switch (mode) {
    case ColorBy::rgb:
      if (!cloud.has_colors()) throw InvalidArgument("colour by rgb: the cloud has no colours");
      out = cloud.colors;
      break;
    case ColorBy::label:
      if (!cloud.has_labels()) throw InvalidArgument("colour by label: the cloud has no labels");
      for (std::size_t i = 0; i < cloud.size(); ++i) out[i] = label_color(cloud.labels[i]);
      break;
    case ColorBy::normal:
      if (!cloud.has_normals()) throw InvalidArgument("colour by normal: the cloud has no normals");
      for (std::size_t i = 0; i < cloud.size(); ++i)
        out[i] = (cloud.normals[i] * 0.5f + Vector3f::Constant(0.5f)).cwiseMax(0.0f).cwiseMin(1.0f);
      break;
    case ColorBy::height:
    case ColorBy::curvature:
    case ColorBy::field: {
      const std::vector<float> values = scalar_values(cloud, spec);
      for (std::size_t i = 0; i < cloud.size(); ++i) out[i] = viridis(range.normalized(values[i]));
      break;
    }
    case ColorBy::uniform:
    case ColorBy::automatic: break;
  }
  return out;
}

AxisAlignedBox scene_bounds(const std::vector<CloudLayerRef>& clouds, const std::vector<MeshLayerRef>& meshes) {
  AxisAlignedBox box;
  for (const auto& l : clouds) {
    if (!l.cloud) continue;
    const AxisAlignedBox b = bounding_box(*l.cloud);
    if (b.empty()) continue;
    box.min = box.min.cwiseMin(b.min);
    box.max = box.max.cwiseMax(b.max);
  }
  for (const auto& l : meshes) {
    if (!l.mesh) continue;
    for (const auto& v : l.mesh->vertices) {
      if (!v.allFinite()) continue;
      box.min = box.min.cwiseMin(v);
      box.max = box.max.cwiseMax(v);
    }
  }
  return box;
}

RenderResult render_scene(const std::vector<CloudLayerRef>& clouds, const std::vector<MeshLayerRef>& meshes,
                          const RenderCamera& camera, const RenderSettings& settings) {
  if (settings.width <= 0 || settings.height <= 0 || settings.width > 16384 || settings.height > 16384)
    throw InvalidArgument("render: width and height must be in [1, 16384] px, got " + std::to_string(settings.width) +
                          " x " + std::to_string(settings.height));
  if (!(settings.point_size > 0.0f && settings.point_size <= 64.0f))
    throw InvalidArgument("render: point_size must be in (0, 64] px, got " + std::to_string(settings.point_size));
  if (settings.max_points == 0) throw InvalidArgument("render: max_points must be > 0");
  camera.validate();
  for (std::size_t i = 0; i < clouds.size(); ++i) {
    if (!clouds[i].cloud) throw InvalidArgument("render: cloud layer " + std::to_string(i) + " is null");
    clouds[i].cloud->check_consistent();
  }
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    if (!meshes[i].mesh) throw InvalidArgument("render: mesh layer " + std::to_string(i) + " is null");
    meshes[i].mesh->check_consistent();
  }

  const int W = settings.width, H = settings.height;
  RenderResult result;
  result.image = ColorImage(W, H, to_rgb8(settings.background));
  const Projector proj(camera, W, H);

  // One scalar range shared by all scalar-coloured layers, so the colour bar holds for all of them.
  std::optional<ScalarRange> range;
  const ColorSpec* scalar_spec = nullptr;
  {
    std::vector<float> all;
    for (const auto& l : clouds) {
      if (!is_scalar_mode(resolved_mode(*l.cloud, l.color))) continue;
      if (l.color.range) range = l.color.range;
      if (!scalar_spec) scalar_spec = &l.color;
      const auto v = scalar_values(*l.cloud, l.color);
      all.insert(all.end(), v.begin(), v.end());
    }
    if (scalar_spec && !range) {
      bool any_finite = std::any_of(all.begin(), all.end(), [](float x) { return std::isfinite(x); });
      range = any_finite ? robust_range(all) : ScalarRange{};
    }
  }

  std::size_t finite_total = 0;
  for (const auto& l : clouds) {
    result.points_total += l.cloud->size();
    for (const auto& p : l.cloud->positions) finite_total += p.allFinite() ? 1 : 0;
  }
  result.points_non_finite = result.points_total - finite_total;
  const double keep_ratio = finite_total > settings.max_points ? double(settings.max_points) / double(finite_total) : 1.0;

  // Pass 1: project the points that survive decimation.
  std::vector<Splat> splats;
  float zmin = std::numeric_limits<float>::infinity(), zmax = -zmin;
  std::size_t kept = 0;
  for (std::size_t li = 0; li < clouds.size(); ++li) {
    const PointCloud& cloud = *clouds[li].cloud;
    const std::vector<Color> colors = point_colors(cloud, clouds[li].color, range.value_or(ScalarRange{}));
    const bool normals = settings.shading && cloud.has_normals();
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Vector3f& p = cloud.positions[i];
      if (!p.allFinite()) continue;
      if (!keep_point(settings.seed, li, i, keep_ratio)) continue;
      ++kept;
      const Vector3d pc = proj.to_camera(p);
      double u, v;
      if (!proj.project(pc, u, v)) continue;
      const double r = 0.5 * settings.point_size;
      if (u < -r - 1 || v < -r - 1 || u > W + r || v > H + r) continue;
      float shade = -1.0f;
      if (normals) {
        const Vector3d n = proj.R_cw * cloud.normals[i].cast<double>();
        const double ndotv = n.allFinite() ? std::abs(n.normalized().dot(proj.view_direction(pc))) : 1.0;
        shade = kAmbient + (1.0f - kAmbient) * float(ndotv);
      } else if (!settings.shading) {
        shade = 1.0f;
      }
      splats.push_back({float(u), float(v), float(pc.z()), shade, colors[i]});
      zmin = std::min(zmin, float(pc.z()));
      zmax = std::max(zmax, float(pc.z()));
    }
  }
  result.points_decimated = finite_total - kept;

  // Pass 2: splat into the z-buffer. A splat always covers the pixel it lands in, plus every pixel
  // whose centre lies within point_size / 2 of it.
  std::vector<float> zbuf(std::size_t(W) * std::size_t(H), std::numeric_limits<float>::infinity());
  const double r = 0.5 * settings.point_size;
  const int reach = int(std::ceil(r));
  for (const Splat& s : splats) {
    float shade = s.shade;
    if (shade < 0.0f) shade = zmax > zmin ? 1.0f - 0.5f * (s.depth - zmin) / (zmax - zmin) : 1.0f;  // depth cue
    const Rgb8 rgb = to_rgb8(s.color * shade);
    const int u0 = int(std::lround(s.u)), v0 = int(std::lround(s.v));
    bool drew = false;
    for (int dv = -reach; dv <= reach; ++dv) {
      for (int du = -reach; du <= reach; ++du) {
        const int u = u0 + du, v = v0 + dv;
        if (u < 0 || v < 0 || u >= W || v >= H) continue;
        const double ex = double(u) - s.u, ey = double(v) - s.v;
        if (!(du == 0 && dv == 0) && ex * ex + ey * ey > r * r) continue;
        float& z = zbuf[std::size_t(v) * std::size_t(W) + std::size_t(u)];
        if (s.depth < z) {
          z = s.depth;
          result.image.at(u, v) = rgb;
        }
        drew = true;
      }
    }
    if (drew) ++result.points_visible;
  }

  // Meshes: per-triangle edge functions over the clipped bounding box. Triangles crossing the near
  // plane are skipped (a render aid, not a clipper).
  for (const auto& layer : meshes) {
    const TriangleMesh& mesh = *layer.mesh;
    const bool vcol = mesh.has_vertex_colors();
    std::vector<Vector3d> pc(mesh.vertices.size());
    std::vector<Eigen::Vector2d> uv(mesh.vertices.size());
    std::vector<char> ok(mesh.vertices.size(), 0);
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      if (!mesh.vertices[i].allFinite()) continue;
      pc[i] = proj.to_camera(mesh.vertices[i]);
      ok[i] = proj.project(pc[i], uv[i].x(), uv[i].y()) ? 1 : 0;
    }
    for (const auto& tri : mesh.triangles) {
      if (!ok[tri[0]] || !ok[tri[1]] || !ok[tri[2]]) continue;
      const Eigen::Vector2d &a = uv[tri[0]], &b = uv[tri[1]], &c = uv[tri[2]];
      const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
      if (std::abs(area) < 1e-12) continue;
      const Vector3d n = (pc[tri[1]] - pc[tri[0]]).cross(pc[tri[2]] - pc[tri[0]]);
      const Vector3d centroid = (pc[tri[0]] + pc[tri[1]] + pc[tri[2]]) / 3.0;
      const float shade = settings.shading && n.norm() > 0
                              ? kAmbient + (1.0f - kAmbient) * float(std::abs(n.normalized().dot(proj.view_direction(centroid))))
                              : 1.0f;
      const int umin = std::max(0, int(std::ceil(std::min({a.x(), b.x(), c.x()}))));
      const int umax = std::min(W - 1, int(std::floor(std::max({a.x(), b.x(), c.x()}))));
      const int vmin = std::max(0, int(std::ceil(std::min({a.y(), b.y(), c.y()}))));
      const int vmax = std::min(H - 1, int(std::floor(std::max({a.y(), b.y(), c.y()}))));
      bool drew = false;
      for (int v = vmin; v <= vmax; ++v) {
        for (int u = umin; u <= umax; ++u) {
          const double px = u, py = v;
          // Barycentric weights from the edge functions, Eq. (1) of Pineda 1988.
          const double w0 = ((b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px)) / area;
          const double w1 = ((c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px)) / area;
          const double w2 = 1.0 - w0 - w1;
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          double depth;
          if (proj.projection == Projection::perspective)  // 1/z is affine in screen space
            depth = 1.0 / (w0 / pc[tri[0]].z() + w1 / pc[tri[1]].z() + w2 / pc[tri[2]].z());
          else
            depth = w0 * pc[tri[0]].z() + w1 * pc[tri[1]].z() + w2 * pc[tri[2]].z();
          float& z = zbuf[std::size_t(v) * std::size_t(W) + std::size_t(u)];
          if (float(depth) >= z) continue;
          z = float(depth);
          const Color base = vcol ? Color(float(w0) * mesh.vertex_colors[tri[0]] + float(w1) * mesh.vertex_colors[tri[1]] +
                                          float(w2) * mesh.vertex_colors[tri[2]])
                                  : layer.color;
          result.image.at(u, v) = to_rgb8(base * shade);
          drew = true;
        }
      }
      if (drew) ++result.triangles_drawn;
    }
  }

  // Overlays and notes.
  if (result.empty()) {
    std::vector<std::string> lines;
    if (finite_total == 0 && meshes.empty())
      lines.push_back(result.points_total == 0 ? "empty scene: no points to draw"
                                               : "no finite points: all " + std::to_string(result.points_total) + " are non-finite"
);
    else
      lines.push_back("nothing in view: the scene lies outside this camera's image");
    result.notes = lines;
    internal::draw_centered_note(result.image, lines);
  }
  if (result.points_non_finite > 0)
    result.notes.push_back("skipped " + std::to_string(result.points_non_finite) + " non-finite points");
  if (result.points_decimated > 0) {
    const std::string note = "decimated: drew " + std::to_string(kept) + " of " + std::to_string(finite_total) + " points";
    result.notes.push_back(note);
    internal::draw_footer(result.image, note);
  }
  if (settings.color_bar && scalar_spec && range && !result.empty()) {
    result.color_bar_range = range;
    result.color_bar_label = scalar_caption(*scalar_spec);
    internal::draw_color_bar(result.image, *range, result.color_bar_label);
  }
  if (settings.legend) {
    std::vector<std::string> names;
    std::vector<Color> colors;
    for (const auto& l : clouds)
      if (!l.name.empty() && l.color.mode == ColorBy::uniform) {
        names.push_back(l.name);
        colors.push_back(l.color.uniform_color);
      }
    for (const auto& l : meshes)
      if (!l.name.empty()) {
        names.push_back(l.name);
        colors.push_back(l.color);
      }
    if (names.size() > 1) internal::draw_legend(result.image, names, colors);
  }
  return result;
}

}  // namespace rpk::viz
