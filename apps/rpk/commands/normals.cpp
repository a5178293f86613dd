// rpk normals IN -o OUT: estimate normals and curvature by local PCA and write them with the cloud
// (flags -> NormalSettings -> estimate_normals).
#include <cmath>
#include <cstdio>
#include <memory>

#include "cli_arguments.hpp"
#include "command.hpp"
#include "json_output.hpp"
#include "rpk/core/error.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/io/point_cloud_io.hpp"

namespace rpk::cli {
namespace {

struct NormalsOptions {
  std::string input, output;
  int k = 30;
  float radius = 0.0f;
  int max_neighbors = 64;
  std::string orient = "viewpoint";
  std::string viewpoint = "0,0,0";
  int consistent_k = 10;
};

void run_normals(const NormalsOptions& opt, const CommonOptions& common) {
  NormalSettings s;
  s.k = opt.k;
  s.radius = opt.radius;
  s.max_neighbors = opt.max_neighbors;
  s.orientation = opt.orient == "none"        ? NormalOrientation::none
                  : opt.orient == "consistent" ? NormalOrientation::consistent
                                               : NormalOrientation::toward_viewpoint;
  s.viewpoint = parse_xyz(opt.viewpoint, "--viewpoint");
  s.consistent_k = opt.consistent_k;
  s.num_threads = common.threads;
  refuse_to_overwrite_input(opt.input, opt.output, "normals");
  PointCloud cloud = io::read_point_cloud(opt.input);
  const NormalResult r = estimate_normals(cloud, s);
  io::write_point_cloud(opt.output, cloud);
  if (common.json) {
    print_json({{"input", opt.input},
                {"output", opt.output},
                {"points", r.num_points},
                {"degenerate", r.num_degenerate},
                {"non_finite", r.num_non_finite},
                {"neighborhood", opt.radius > 0.0f ? "radius" : "knn"},
                {"orientation", opt.orient},
                {"seconds", r.seconds}});
  } else if (!common.quiet) {
    std::printf("wrote %s: normals for %zu points in %.2f s (%zu degenerate, %zu NaN/Inf positions)\n", opt.output.c_str(), r.num_points,
                r.seconds, r.num_degenerate, r.num_non_finite);
  }
}

const RegisterCommand reg("normals", [](CLI::App& app, CommonOptions& common) {
  auto opt = std::make_shared<NormalsOptions>();
  auto* sub = app.add_subcommand(
      "normals",
      "Estimate a normal and curvature for every point from its neighbours (k nearest, or all within --radius) and write the cloud "
      "with them. Example: rpk normals scan.ply -o scan_n.ply --k 30 --orient viewpoint --viewpoint 0,0,1.5");
  sub->add_option("input", opt->input, "Input point cloud")->required();
  sub->add_option("-o,--output", opt->output, "Output point cloud with normals (use .ply or .pcd to keep them)")->required();
  auto* k = sub->add_option("--k", opt->k, "Neighbours per point (k-NN PCA)")->check(CLI::Range(3, 10000))->capture_default_str();
  sub->add_option("--radius", opt->radius, "Neighbourhood radius [m] (radius PCA instead of k-NN)")->check(CLI::PositiveNumber)->excludes(k);
  sub->add_option("--max-neighbors", opt->max_neighbors, "Cap on neighbours for --radius")->check(CLI::Range(3, 100000))->capture_default_str();
  sub->add_option("--orient", opt->orient,
                  "Normal sign: viewpoint (face --viewpoint), consistent (agree along a spanning tree of the k-NN graph), none")
      ->check(CLI::IsMember({"viewpoint", "consistent", "none"}))
      ->capture_default_str();
  sub->add_option("--viewpoint", opt->viewpoint, "Sensor position x,y,z [m] for --orient viewpoint")->capture_default_str();
  sub->add_option("--consistent-k", opt->consistent_k, "Graph neighbours for --orient consistent")->check(CLI::Range(1, 1000))->capture_default_str();
  add_common_flags(*sub, common);
  sub->callback([opt, &common] { run_normals(*opt, common); });
});

}  // namespace
}  // namespace rpk::cli
