// rpk render CLOUD... : a PNG picture of clouds and meshes (CPU splat renderer, rpk::viz::render_scene).
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "command.hpp"
#include "json_output.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/image_io.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/viz/render.hpp"

namespace rpk::cli {
namespace {

struct RenderOptions {
  std::vector<std::string> files;
  std::string output;
  std::string color_by;  // empty: auto for one cloud, one colour per cloud for several
  std::string view = "iso";
  std::string projection = "perspective";
  std::string background = "white";
  std::string up = "z";
  viz::RenderSettings settings;
};

bool is_mesh_file(const std::string& file) {
  if (!io::is_mesh_extension(file)) return false;
  return !io::is_point_cloud_extension(file) || io::describe_file(file).is_mesh;
}

void run_render(const RenderOptions& opt, const CommonOptions& common) {
  if (opt.output.empty()) throw InvalidArgument("rpk render: -o OUT.png is required");
  if (std::filesystem::path(opt.output).extension() != ".png") throw InvalidArgument(opt.output + ": the output must be a .png file");
  std::vector<std::unique_ptr<PointCloud>> clouds;
  std::vector<std::unique_ptr<TriangleMesh>> meshes;
  std::vector<viz::CloudLayerRef> cloud_layers;
  std::vector<viz::MeshLayerRef> mesh_layers;
  std::vector<std::string> cloud_names;
  for (const auto& f : opt.files) {
    const std::string name = std::filesystem::path(f).stem().string();
    if (is_mesh_file(f)) {
      meshes.push_back(std::make_unique<TriangleMesh>(io::read_mesh(f)));
      viz::MeshLayerRef l;
      l.mesh = meshes.back().get();
      l.name = name;
      mesh_layers.push_back(l);
    } else {
      clouds.push_back(std::make_unique<PointCloud>(io::read_point_cloud(f)));
      cloud_names.push_back(name);
    }
  }
  const bool overlay = opt.color_by.empty() && clouds.size() > 1;
  for (std::size_t i = 0; i < clouds.size(); ++i) {
    viz::CloudLayerRef l;
    l.cloud = clouds[i].get();
    l.name = cloud_names[i];
    if (overlay) {
      l.color.mode = viz::ColorBy::uniform;
      l.color.uniform_color = viz::series_color(i);
    } else {
      l.color = viz::color_spec_from_name(opt.color_by.empty() ? "auto" : opt.color_by);
    }
    cloud_layers.push_back(l);
  }
  viz::RenderSettings settings = opt.settings;
  if (opt.background == "black") settings.background = viz::Color(0, 0, 0);
  else if (opt.background != "white") throw InvalidArgument("--background must be white or black");
  viz::RenderCamera camera;
  if (std::filesystem::path(opt.view).extension() == ".json") {
    std::ifstream in(opt.view);
    if (!in) throw IoError(opt.view, "cannot open the camera file");
    std::stringstream text;
    text << in.rdbuf();
    camera = viz::parse_render_camera_json(text.str(), opt.view);
  } else {
    const auto projection = opt.projection == "orthographic" ? viz::Projection::orthographic : viz::Projection::perspective;
    Vector3d up = Vector3d::UnitZ();
    if (opt.up == "y") up = Vector3d::UnitY();
    else if (opt.up == "-y") up = -Vector3d::UnitY();
    else if (opt.up == "x") up = Vector3d::UnitX();
    else if (opt.up != "z") throw InvalidArgument("--up must be z, y, -y or x, got '" + opt.up + "'");
    camera = viz::fit_view(viz::scene_bounds(cloud_layers, mesh_layers), viz::view_preset_from_name(opt.view), settings.width,
                           settings.height, projection, up);
  }
  const viz::RenderResult r = viz::render_scene(cloud_layers, mesh_layers, camera, settings);
  io::write_color_png(opt.output, r.image);
  if (common.json) {
    nlohmann::json j;
    j["output"] = opt.output;
    j["width"] = settings.width;
    j["height"] = settings.height;
    j["points_total"] = r.points_total;
    j["points_visible"] = r.points_visible;
    j["points_non_finite"] = r.points_non_finite;
    j["points_decimated"] = r.points_decimated;
    j["triangles_drawn"] = r.triangles_drawn;
    j["empty"] = r.empty();
    j["notes"] = r.notes;
    if (r.color_bar_range) j["color_bar"] = {{"label", r.color_bar_label}, {"min", r.color_bar_range->min}, {"max", r.color_bar_range->max}};
    print_json(j);
    return;
  }
  for (const auto& n : r.notes)
    if (!common.quiet) std::fprintf(stderr, "rpk render: note: %s\n", n.c_str());
  if (!common.quiet)
    std::printf("wrote %s (%d x %d): %zu of %zu points visible, %zu triangles\n", opt.output.c_str(), settings.width,
                settings.height, r.points_visible, r.points_total, r.triangles_drawn);
}

const RegisterCommand reg("render", [](CLI::App& app, CommonOptions& common) {
  auto opt = std::make_shared<RenderOptions>();
  auto* sub = app.add_subcommand("render", "Render clouds and meshes to a PNG (z-buffered splats, shading, colour by "
                                           "attribute; several clouds are overlaid in distinct colours)");
  sub->add_option("files", opt->files, "Cloud files (.ply .pcd .xyz ...) and mesh files (.stl .obj, .ply with faces)")->required();
  sub->add_option("-o,--output", opt->output, "Output .png")->required();
  sub->add_option("--color-by", opt->color_by, "rgb | label | height | normal | curvature | field:NAME | auto "
                                                "(default: auto for one cloud, one colour per cloud for several)");
  sub->add_option("--view", opt->view, "top | front | iso | CAMERA.json ({eye, target, up, fov_deg, projection, ortho_height})")
      ->capture_default_str();
  sub->add_option("--projection", opt->projection, "perspective | orthographic (presets only)")
      ->check(CLI::IsMember({"perspective", "orthographic"}))
      ->capture_default_str();
  sub->add_option("--up", opt->up, "World axis that is up in the presets: z | y | -y (camera frames) | x")->capture_default_str();
  sub->add_option("--width", opt->settings.width, "Image width [px]")->capture_default_str();
  sub->add_option("--height", opt->settings.height, "Image height [px]")->capture_default_str();
  sub->add_option("--point-size", opt->settings.point_size, "Splat diameter [px]")->capture_default_str();
  sub->add_option("--max-points", opt->settings.max_points, "Decimate (fixed seed) above this many points")->capture_default_str();
  sub->add_option("--background", opt->background, "white | black")->capture_default_str();
  sub->add_flag("!--no-shading", opt->settings.shading, "Flat colours: no normal shading or depth cueing");
  add_common_flags(*sub, common);
  sub->callback([opt, &common] { run_render(*opt, common); });
});

}  // namespace
}  // namespace rpk::cli
