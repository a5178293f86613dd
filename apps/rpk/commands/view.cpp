// rpk view FILES... -o viewer.html [--serve]: one self-contained browser page (three.js inlined) with
// clouds, meshes, trajectories and boxes (rpk::viz::build_viewer_page); --serve serves it on 127.0.0.1.
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "command.hpp"
#include "json_output.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/io/trajectory_io.hpp"
#include "rpk/viz/http_server.hpp"
#include "rpk/viz/viewer.hpp"

namespace rpk::cli {
namespace {

struct ViewOptions {
  std::vector<std::string> files;
  std::string output;
  bool serve = false;
  int port = 8080;
  std::size_t max_requests = 0;
  viz::ViewerSettings settings;
};

std::string read_text(const std::string& path) {
  io::require_readable_file(path);
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void run_view(const ViewOptions& opt, const CommonOptions& common) {
  if (opt.output.empty() && !opt.serve) throw InvalidArgument("rpk view: give -o OUT.html, --serve, or both");
  std::vector<std::unique_ptr<PointCloud>> clouds;
  std::vector<std::unique_ptr<TriangleMesh>> meshes;
  viz::ViewerScene scene;
  for (const auto& f : opt.files) {
    const std::filesystem::path p(f);
    const std::string name = p.filename().string();
    const std::string ext = p.extension().string();
    if (ext == ".json") {
      scene.boxes.push_back({name, viz::parse_viewer_boxes_json(read_text(f), f)});
    } else if (ext == ".txt" || ext == ".tum") {
      viz::ViewerScene::Path path{name, {}};
      for (const auto& pose : io::read_tum_trajectory(f)) path.points.push_back(pose.pose.translation().cast<float>());
      scene.trajectories.push_back(std::move(path));
    } else if (io::is_mesh_extension(f) && (!io::is_point_cloud_extension(f) || io::describe_file(f).is_mesh)) {
      meshes.push_back(std::make_unique<TriangleMesh>(io::read_mesh(f)));
      scene.meshes.push_back({name, meshes.back().get()});
    } else if (io::is_point_cloud_extension(f)) {
      clouds.push_back(std::make_unique<PointCloud>(io::read_point_cloud(f)));
      scene.clouds.push_back({name, clouds.back().get()});
    } else {
      throw InvalidArgument(f + ": unknown file type: expected a cloud (.ply .pcd .xyz ...), mesh (.stl .obj), "
                                "TUM trajectory (.txt .tum) or boxes (.json)");
    }
  }
  const viz::ViewerPage page = viz::build_viewer_page(scene, opt.settings);
  if (!opt.output.empty())
    io::write_file_atomically(opt.output, [&](std::ostream& os) { os.write(page.html.data(), std::streamsize(page.html.size())); });
  if (common.json) {
    nlohmann::json j;
    j["output"] = opt.output;
    j["bytes"] = page.html.size();
    j["color_modes"] = page.color_modes;
    j["layers"] = nlohmann::json::array();
    for (const auto& l : page.layers)
      j["layers"].push_back({{"name", l.name}, {"kind", l.kind}, {"shown", l.shown}, {"total", l.total}});
    print_json(j);
  } else if (!common.quiet) {
    if (!opt.output.empty()) std::printf("wrote %s (%zu bytes)\n", opt.output.c_str(), page.html.size());
    for (const auto& l : page.layers)
      std::printf("  %-10s %-24s %zu of %zu%s\n", l.kind.c_str(), l.name.c_str(), l.shown, l.total,
                  l.kind == "cloud" && l.shown < l.total ? " (decimated for the page)" : "");
  }
  if (opt.serve) {
    viz::LoopbackHttpServer server(opt.port);
    if (!common.quiet) std::fprintf(stderr, "rpk view: serving on http://127.0.0.1:%d/ (Ctrl-C to stop)\n", server.port());
    std::fflush(stdout);
    server.serve(page.html, opt.max_requests);
  }
}

const RegisterCommand reg("view", [](CLI::App& app, CommonOptions& common) {
  auto opt = std::make_shared<ViewOptions>();
  auto* sub = app.add_subcommand("view", "Write one self-contained HTML viewer page (three.js inlined) for clouds, meshes, "
                                         "trajectories and detection boxes; --serve serves it on 127.0.0.1");
  sub->add_option("files", opt->files, "Clouds, meshes (.stl .obj), TUM trajectories (.txt .tum), boxes (.json)")->required();
  sub->add_option("-o,--output", opt->output, "Output .html page");
  sub->add_flag("--serve", opt->serve, "Serve the page on http://127.0.0.1:PORT/ until interrupted");
  sub->add_option("--port", opt->port, "Port for --serve (0 = any free port)")->capture_default_str();
  sub->add_option("--max-requests", opt->max_requests, "Stop serving after this many requests (0 = never)")->capture_default_str();
  sub->add_option("--max-points", opt->settings.max_points_per_cloud, "Decimate clouds above this many points for the page")
      ->capture_default_str();
  sub->add_option("--point-size", opt->settings.point_size, "Initial point size [px]")->capture_default_str();
  sub->add_option("--title", opt->settings.title, "Page title")->capture_default_str();
  add_common_flags(*sub, common);
  sub->callback([opt, &common] { run_view(*opt, common); });
});

}  // namespace
}  // namespace rpk::cli
