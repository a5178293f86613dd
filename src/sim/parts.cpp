// Parametric industrial parts as closed meshes. Turned and hexagonal parts are lofts through vertex
// loops; the flange and the bracket are extruded 2D regions (the flange region is triangulated per
// bolt-hole sector as a ring between the sector outline and the hole, both star-shaped about the
// hole centre).
#include "rpk/sim/parts.hpp"

#include <cmath>

#include "rpk/core/error.hpp"
#include "rpk/sim/mesh_tools.hpp"
#include "sim/internal/mesh_builder.hpp"

namespace rpk::sim {
namespace {

using internal::circle_loop;
using internal::hexagon_loop;
using internal::Loop;

void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidArgument(what);
}

}  // namespace

TriangleMesh make_flange(const FlangeSettings& s) {
  require(s.bolt_count >= 3, "FlangeSettings.bolt_count must be >= 3");
  require(s.samples_per_edge >= 2, "FlangeSettings.samples_per_edge must be >= 2");
  require(s.bore_radius > 0 && s.bore_radius < s.outer_radius, "FlangeSettings: need 0 < bore_radius < outer_radius");
  require(s.thickness > 0, "FlangeSettings.thickness must be > 0");
  const double half = M_PI / s.bolt_count;
  const double ri = s.bore_radius, ro = s.outer_radius, rb = s.bolt_circle_radius;
  // Ring triangulation needs the sector outline star-shaped about the hole centre: cos(half) >= ri / rb.
  require(rb - s.bolt_hole_radius > ri && rb + s.bolt_hole_radius < ro && std::cos(half) > ri / rb,
          "FlangeSettings: bolt holes must lie between bore and rim (bore_radius < bolt_circle_radius * cos(pi / bolt_count))");
  require(2.0 * rb * std::sin(half) > 2.0 * s.bolt_hole_radius, "FlangeSettings: bolt holes overlap");
  const int m = s.samples_per_edge;
  internal::Region2D region;
  // Radial edges (shared between neighbouring sectors): edge e at angle (2e - 1) * half, m + 1 points.
  std::vector<std::vector<std::uint32_t>> radial(std::size_t(s.bolt_count));
  for (int e = 0; e < s.bolt_count; ++e) {
    const double a = (2 * e - 1) * half;
    for (int k = 0; k <= m; ++k) {
      const double r = ri + (ro - ri) * k / m;
      radial[std::size_t(e)].push_back(std::uint32_t(region.vertices.size()));
      region.vertices.emplace_back(r * std::cos(a), r * std::sin(a));
    }
  }
  for (int sct = 0; sct < s.bolt_count; ++sct) {
    const double a0 = (2 * sct - 1) * half, a1 = a0 + 2 * half;
    const auto& e0 = radial[std::size_t(sct)];
    const auto& e1 = radial[std::size_t((sct + 1) % s.bolt_count)];
    std::vector<std::uint32_t> outline;  // counter-clockwise around the sector
    for (int k = 0; k <= m; ++k) outline.push_back(e0[std::size_t(k)]);
    for (int k = 1; k < m; ++k) {
      const double a = a0 + (a1 - a0) * k / m;
      outline.push_back(std::uint32_t(region.vertices.size()));
      region.vertices.emplace_back(ro * std::cos(a), ro * std::sin(a));
    }
    for (int k = m; k >= 0; --k) outline.push_back(e1[std::size_t(k)]);
    for (int k = m - 1; k >= 1; --k) {
      const double a = a0 + (a1 - a0) * k / m;
      outline.push_back(std::uint32_t(region.vertices.size()));
      region.vertices.emplace_back(ri * std::cos(a), ri * std::sin(a));
    }
    const Eigen::Vector2d c(rb * std::cos(a0 + half), rb * std::sin(a0 + half));
    std::vector<std::uint32_t> hole;
    for (auto b : outline) {
      const Eigen::Vector2d d = (region.vertices[b] - c).normalized();
      hole.push_back(std::uint32_t(region.vertices.size()));
      region.vertices.push_back(c + s.bolt_hole_radius * d);
    }
    const std::size_t n = outline.size();
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t j1 = (j + 1) % n;
      region.triangles.push_back({outline[j], outline[j1], hole[j1]});
      region.triangles.push_back({outline[j], hole[j1], hole[j]});
    }
  }
  return internal::extrude(region, s.thickness);
}

TriangleMesh make_l_bracket(const LBracketSettings& s) {
  require(s.thickness > 0 && s.thickness < s.base_length && s.thickness < s.upright_height && s.width > 0,
          "LBracketSettings: need 0 < thickness < base_length, upright_height and width > 0");
  internal::Region2D r;
  const double a = s.base_length, b = s.upright_height, t = s.thickness;
  r.vertices = {{0, 0}, {a, 0}, {a, t}, {t, t}, {t, b}, {0, b}};
  r.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}};
  TriangleMesh m = internal::extrude(r, s.width);
  // (u, v, w) -> (x, z, y): profile in x-z, width along y, centred on y = 0.
  for (auto& v : m.vertices) v = Eigen::Vector3f(v.x(), v.z() - float(0.5 * s.width), v.y());
  orient_outward(m);
  return m;
}

TriangleMesh make_hex_nut(const HexNutSettings& s) {
  require(s.hole_radius > 0 && s.hole_radius < 0.5 * s.across_flats && s.thickness > 0,
          "HexNutSettings: need 0 < hole_radius < across_flats / 2 and thickness > 0");
  const int n = s.segments;
  return internal::loft({hexagon_loop(n, s.across_flats, 0), hexagon_loop(n, s.across_flats, s.thickness),
                         circle_loop(n, s.hole_radius, s.thickness), circle_loop(n, s.hole_radius, 0)},
                        true);
}

TriangleMesh make_hex_bolt(const HexBoltSettings& s) {
  require(s.shank_radius > 0 && s.shank_radius < 0.5 * s.across_flats && s.head_height > 0 && s.shank_length > 0,
          "HexBoltSettings: need 0 < shank_radius < across_flats / 2, head_height > 0, shank_length > 0");
  const int n = s.segments;
  return internal::loft({hexagon_loop(n, s.across_flats, s.head_height), hexagon_loop(n, s.across_flats, 0),
                         circle_loop(n, s.shank_radius, 0), circle_loop(n, s.shank_radius, -s.shank_length)},
                        false, {0, 0, s.head_height}, {0, 0, -s.shank_length});
}

TriangleMesh make_washer(const WasherSettings& s) {
  require(s.inner_radius > 0 && s.inner_radius < s.outer_radius && s.thickness > 0 && s.segments >= 3,
          "WasherSettings: need 0 < inner_radius < outer_radius, thickness > 0, segments >= 3");
  const int n = s.segments;
  return internal::loft({circle_loop(n, s.outer_radius, 0), circle_loop(n, s.outer_radius, s.thickness),
                         circle_loop(n, s.inner_radius, s.thickness), circle_loop(n, s.inner_radius, 0)},
                        true);
}

TriangleMesh make_shaft(const ShaftSettings& s) {
  require(!s.steps.empty() && s.segments >= 3, "ShaftSettings: need at least one step and segments >= 3");
  std::vector<Loop> loops;
  double z = 0;
  for (std::size_t i = 0; i < s.steps.size(); ++i) {
    const auto& st = s.steps[i];
    require(st.radius > 0 && st.length > 0, "ShaftSettings.steps[" + std::to_string(i) + "]: radius and length must be > 0");
    if (i > 0) require(st.radius != s.steps[i - 1].radius, "ShaftSettings.steps: consecutive radii must differ");
    loops.push_back(circle_loop(s.segments, st.radius, z));
    z += st.length;
    loops.push_back(circle_loop(s.segments, st.radius, z));
  }
  return internal::loft(loops, false, {0, 0, 0}, {0, 0, z});
}

TriangleMesh make_pipe_elbow(const PipeElbowSettings& s) {
  require(s.inner_radius > 0 && s.inner_radius < s.outer_radius && s.outer_radius < s.bend_radius,
          "PipeElbowSettings: need 0 < inner_radius < outer_radius < bend_radius");
  require(s.bend_angle > 0 && s.bend_angle < 2 * M_PI && s.bend_segments >= 1 && s.segments >= 3,
          "PipeElbowSettings: need 0 < bend_angle < 2 pi, bend_segments >= 1, segments >= 3");
  auto section = [&](double phi, double radius) {
    const Eigen::Vector3d er(std::cos(phi), std::sin(phi), 0), ez = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d c = s.bend_radius * er;
    Loop l(static_cast<std::size_t>(s.segments));
    for (int j = 0; j < s.segments; ++j) {
      const double psi = 2.0 * M_PI * j / s.segments;
      l[std::size_t(j)] = c + radius * (std::cos(psi) * er + std::sin(psi) * ez);
    }
    return l;
  };
  std::vector<Loop> loops;
  for (int k = 0; k <= s.bend_segments; ++k) loops.push_back(section(s.bend_angle * k / s.bend_segments, s.outer_radius));
  for (int k = s.bend_segments; k >= 0; --k) loops.push_back(section(s.bend_angle * k / s.bend_segments, s.inner_radius));
  return internal::loft(loops, true);
}

std::vector<PartModel> builtin_parts() {
  std::vector<PartModel> parts;
  auto add = [&](const std::string& name, TriangleMesh m) {
    parts.push_back({name, int(parts.size()), std::move(m)});
  };
  add("flange", make_flange());
  add("l_bracket", make_l_bracket());
  add("hex_nut", make_hex_nut());
  HexNutSettings thin;
  thin.thickness = 0.0065;  // same hexagon and hole as hex_nut, half the height
  add("thin_nut", make_hex_nut(thin));
  add("hex_bolt", make_hex_bolt());
  add("washer", make_washer());
  add("shaft", make_shaft());
  ShaftSettings stepped;
  stepped.steps.push_back({0.005, 0.015});  // shaft plus one more step
  add("stepped_shaft", make_shaft(stepped));
  add("pipe_elbow", make_pipe_elbow());
  return parts;
}

std::vector<std::string> builtin_part_names() {
  return {"flange", "l_bracket", "hex_nut", "thin_nut", "hex_bolt", "washer", "shaft", "stepped_shaft", "pipe_elbow"};
}

PartModel builtin_part(const std::string& name) {
  for (auto& p : builtin_parts())
    if (p.name == name) return p;
  std::string known;
  for (const auto& n : builtin_part_names()) known += (known.empty() ? "" : ", ") + n;
  throw InvalidArgument("unknown part type '" + name + "' (known: " + known + ")");
}

}  // namespace rpk::sim
