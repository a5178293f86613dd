// Builds the self-contained viewer page: scene layers become base64 typed arrays inside a JSON block,
// with one precomputed colour array per colour mode, and the page template gets three.js and the
// viewer script inlined (see src/viz/viewer/).
#include "rpk/viz/viewer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include <nlohmann/json.hpp>

#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/viz/color_map.hpp"
#include "rpk/viz/render.hpp"
#include "viz/internal/viewer_assets.hpp"

namespace rpk::viz {
namespace {

std::string base64(const void* data, std::size_t n) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const unsigned v = unsigned(p[i]) << 16 | unsigned(p[i + 1]) << 8 | p[i + 2];
    out += table[v >> 18]; out += table[(v >> 12) & 63]; out += table[(v >> 6) & 63]; out += table[v & 63];
  }
  if (i + 1 == n) {
    const unsigned v = unsigned(p[i]) << 16;
    out += table[v >> 18]; out += table[(v >> 12) & 63]; out += "==";
  } else if (i + 2 == n) {
    const unsigned v = unsigned(p[i]) << 16 | unsigned(p[i + 1]) << 8;
    out += table[v >> 18]; out += table[(v >> 12) & 63]; out += table[(v >> 6) & 63]; out += '=';
  }
  return out;
}

template <class T>
std::string base64(const std::vector<T>& v) { return base64(v.data(), v.size() * sizeof(T)); }

std::vector<float> flatten(const std::vector<Vector3f>& points) {
  std::vector<float> out;
  out.reserve(points.size() * 3);
  for (const auto& p : points) out.insert(out.end(), {p.x(), p.y(), p.z()});
  return out;
}

std::vector<std::uint8_t> colors_u8(const std::vector<Color>& colors) {
  std::vector<std::uint8_t> out;
  out.reserve(colors.size() * 3);
  for (const auto& c : colors) {
    const Rgb8 b = to_rgb8(c);
    out.insert(out.end(), b.begin(), b.end());
  }
  return out;
}

// Replace the first "@NAME@" placeholder of `tpl` (the template is ours: each appears where expected).
std::string fill(const std::string& tpl, const std::map<std::string, std::string>& values) {
  std::string out;
  std::size_t pos = 0;
  while (true) {
    const std::size_t a = tpl.find('@', pos);
    if (a == std::string::npos) break;
    const std::size_t b = tpl.find('@', a + 1);
    if (b == std::string::npos) break;
    const auto it = values.find(tpl.substr(a + 1, b - a - 1));
    if (it == values.end()) {
      out.append(tpl, pos, a + 1 - pos);
      pos = a + 1;
      continue;
    }
    out.append(tpl, pos, a - pos);
    out += it->second;
    pos = b + 1;
  }
  out.append(tpl, pos, std::string::npos);
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

}  // namespace

ViewerPage build_viewer_page(const ViewerScene& scene, const ViewerSettings& settings) {
  if (scene.clouds.empty() && scene.meshes.empty() && scene.trajectories.empty() && scene.boxes.empty())
    throw InvalidArgument("viewer: nothing to show (no clouds, meshes, trajectories or boxes)");
  if (settings.max_points_per_cloud == 0) throw InvalidArgument("viewer: max_points_per_cloud must be > 0");
  if (!(settings.point_size > 0.0f)) throw InvalidArgument("viewer: point_size must be > 0 px");
  ViewerPage page;
  nlohmann::json data;
  data["point_size"] = settings.point_size;
  data["clouds"] = nlohmann::json::array();
  data["meshes"] = nlohmann::json::array();
  data["trajectories"] = nlohmann::json::array();
  data["boxes"] = nlohmann::json::array();
  std::size_t layer_index = 0;

  bool any_rgb = false, any_label = false;
  for (const auto& c : scene.clouds) {
    if (!c.cloud) throw InvalidArgument("viewer: cloud layer '" + c.name + "' is null");
    c.cloud->check_consistent();
    any_rgb |= c.cloud->has_colors();
    any_label |= c.cloud->has_labels();
  }
  for (const auto& layer : scene.clouds) {
    const PointCloud& full = *layer.cloud;
    std::vector<std::size_t> keep = finite_indices(full);
    const std::size_t total = keep.size();
    if (keep.size() > settings.max_points_per_cloud) {  // uniform sample without replacement, in file order
      Rng rng(settings.seed);
      std::vector<std::size_t> pick = rng.sample_indices(keep.size(), settings.max_points_per_cloud);
      std::sort(pick.begin(), pick.end());
      for (auto& i : pick) i = keep[i];
      keep = std::move(pick);
    }
    const PointCloud cloud = select(full, keep);
    const Color swatch = series_color(layer_index++);
    nlohmann::json j;
    j["name"] = layer.name;
    j["shown"] = cloud.size();
    j["total"] = total;
    j["swatch"] = to_hex(swatch);
    j["positions"] = base64(flatten(cloud.positions));
    nlohmann::json modes = nlohmann::json::array();
    auto add_mode = [&](const std::string& name, const std::vector<Color>& colors) {
      modes.push_back({{"mode", name}, {"rgb", base64(colors_u8(colors))}});
      if (std::find(page.color_modes.begin(), page.color_modes.end(), name) == page.color_modes.end())
        page.color_modes.push_back(name);
    };
    auto scalar = [&](const ColorSpec& spec) {
      const auto values = scalar_values(cloud, spec);
      const bool finite = std::any_of(values.begin(), values.end(), [](float v) { return std::isfinite(v); });
      return point_colors(cloud, spec, finite ? robust_range(values) : ScalarRange{});
    };
    if (cloud.has_colors()) add_mode("rgb", cloud.colors);
    if (cloud.has_labels()) add_mode("label", point_colors(cloud, color_spec_from_name("label"), {}));
    add_mode("layer", std::vector<Color>(cloud.size(), swatch));
    if (!cloud.empty()) add_mode("height", scalar(color_spec_from_name("height")));
    if (cloud.has_normals()) add_mode("normal", point_colors(cloud, color_spec_from_name("normal"), {}));
    if (cloud.has_curvatures()) add_mode("curvature", scalar(color_spec_from_name("curvature")));
    for (const auto& [name, values] : cloud.scalar_fields)
      if (values.size() == cloud.size() && !cloud.empty()) add_mode("field:" + name, scalar(color_spec_from_name("field:" + name)));
    j["colors"] = modes;
    data["clouds"].push_back(j);
    page.layers.push_back({layer.name, "cloud", cloud.size(), total});
  }
  for (const auto& layer : scene.meshes) {
    if (!layer.mesh) throw InvalidArgument("viewer: mesh layer '" + layer.name + "' is null");
    const TriangleMesh& mesh = *layer.mesh;
    mesh.check_consistent();
    if (mesh.triangles.size() > settings.max_triangles)
      throw InvalidArgument("viewer: mesh '" + layer.name + "' has " + std::to_string(mesh.triangles.size()) +
                            " triangles, more than max_triangles = " + std::to_string(settings.max_triangles));
    std::vector<std::uint32_t> indices;
    indices.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles) indices.insert(indices.end(), t.begin(), t.end());
    std::vector<Vector3f> vertices = mesh.vertices;
    for (auto& v : vertices)
      if (!v.allFinite()) v.setZero();
    nlohmann::json j;
    j["name"] = layer.name;
    j["shown"] = mesh.triangles.size();
    j["total"] = mesh.triangles.size();
    j["swatch"] = to_hex(Color(0.72f, 0.72f, 0.72f) * 0.5f + series_color(layer_index++) * 0.5f);
    j["positions"] = base64(flatten(vertices));
    j["indices"] = base64(indices);
    if (mesh.has_vertex_colors()) j["colors"] = base64(colors_u8(mesh.vertex_colors));
    data["meshes"].push_back(j);
    page.layers.push_back({layer.name, "mesh", mesh.triangles.size(), mesh.triangles.size()});
  }
  for (const auto& layer : scene.trajectories) {
    std::vector<Vector3f> pts;
    for (const auto& p : layer.points)
      if (p.allFinite()) pts.push_back(p);
    nlohmann::json j;
    j["name"] = layer.name;
    j["shown"] = pts.size();
    j["total"] = layer.points.size();
    j["swatch"] = to_hex(series_color(layer_index++));
    j["positions"] = base64(flatten(pts));
    data["trajectories"].push_back(j);
    page.layers.push_back({layer.name, "trajectory", pts.size(), layer.points.size()});
  }
  for (const auto& layer : scene.boxes) {
    nlohmann::json j;
    j["name"] = layer.name;
    j["swatch"] = to_hex(series_color(layer_index++));
    std::map<std::string, int> label_ids;
    nlohmann::json boxes = nlohmann::json::array();
    for (const auto& b : layer.boxes) {
      const int id = label_ids.emplace(b.label, int(label_ids.size())).first->second;
      boxes.push_back({{"center", {b.center.x(), b.center.y(), b.center.z()}},
                       {"size", {b.size.x(), b.size.y(), b.size.z()}},
                       {"yaw", b.yaw},
                       {"label", b.label},
                       {"color", to_hex(label_color(id))}});
    }
    j["boxes"] = boxes;
    data["boxes"].push_back(j);
    page.layers.push_back({layer.name, "boxes", layer.boxes.size(), layer.boxes.size()});
  }
  data["default_mode"] = any_rgb ? "rgb" : any_label ? "label" : scene.clouds.size() > 1 ? "layer" : "height";
  std::string json = data.dump();
  // Keep the JSON block from closing its <script> element early.
  for (std::size_t p = json.find("</"); p != std::string::npos; p = json.find("</", p + 3)) json.replace(p, 2, "<\\/");
  page.html = fill(internal::viewer_html_template(), {{"TITLE", html_escape(settings.title)},
                                                       {"DATA", json},
                                                       {"THREE_JS", internal::viewer_three_js()},
                                                       {"VIEWER_JS", internal::viewer_js()}});
  return page;
}

std::vector<ViewerBox> parse_viewer_boxes_json(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParseError(source, 0, std::string("not valid JSON: ") + e.what());
  }
  const nlohmann::json* list = &j;
  if (j.is_object()) {
    if (!j.contains("boxes")) throw ParseError(source, 0, "expected a 'boxes' array");
    list = &j.at("boxes");
  }
  if (!list->is_array()) throw ParseError(source, 0, "'boxes' must be an array");
  std::vector<ViewerBox> out;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const auto& b = (*list)[i];
    auto vec = [&](const char* key, bool required, const Vector3d& fallback) -> Vector3d {
      if (!b.contains(key)) {
        if (required) throw ParseError(source, 0, "box " + std::to_string(i) + ": missing '" + key + "'");
        return fallback;
      }
      const auto& a = b.at(key);
      if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() || !a[2].is_number())
        throw ParseError(source, 0, "box " + std::to_string(i) + ": '" + key + "' must be 3 numbers");
      return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()};
    };
    if (!b.is_object()) throw ParseError(source, 0, "box " + std::to_string(i) + " is not an object");
    ViewerBox box;
    box.center = vec("center", true, {});
    box.size = vec("size", true, {});
    if (b.contains("yaw")) {
      if (!b.at("yaw").is_number()) throw ParseError(source, 0, "box " + std::to_string(i) + ": 'yaw' must be a number [rad]");
      box.yaw = b.at("yaw").get<double>();
    }
    if (b.contains("label")) box.label = b.at("label").is_string() ? b.at("label").get<std::string>() : b.at("label").dump();
    if (!(box.size.array() > 0).all() || !box.center.allFinite())
      throw ParseError(source, 0, "box " + std::to_string(i) + ": size must be positive and center finite");
    out.push_back(box);
  }
  return out;
}

}  // namespace rpk::viz
