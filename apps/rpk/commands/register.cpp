// rpk register SOURCE TARGET: estimate T_target_source (ICP family, FPFH + RANSAC / FGR, or global + ICP)
// and write it as a 4x4 text matrix; optionally write the moved source.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "command.hpp"
#include "json_output.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/registration/registration_pipeline.hpp"

namespace rpk::cli {
namespace {

namespace reg = rpk::registration;

struct RegisterOptions {
  std::string source, target, output, init, apply;
  std::string method = "plane";
  std::string cost = "plane";
  std::string kernel = "none";
  double kernel_scale = 0.0;
  double voxel = 0.0;
  double max_distance = 0.0;
  int max_iterations = 30;
  bool estimate_normals = false;
  std::uint64_t seed = 42;
};

/// Reads 16 numbers (4 rows of 4) from a text file; throws ParseError naming the line.
Eigen::Matrix4d read_matrix4(const std::string& path) {
  io::require_readable_file(path);
  std::ifstream in(path);
  Eigen::Matrix4d M;
  int count = 0;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string tok;
    while (ls >> tok) {
      if (tok[0] == '#') break;
      if (count >= 16) throw ParseError(path, line_no, "more than 16 numbers; expected a 4x4 matrix (4 rows of 4)");
      char* end = nullptr;
      const double v = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0') throw ParseError(path, line_no, "'" + tok + "' is not a number");
      if (!std::isfinite(v)) throw ParseError(path, line_no, "non-finite value '" + tok + "' in the initial transform");
      M(count / 4, count % 4) = v;
      ++count;
    }
  }
  if (count != 16) throw ParseError(path, line_no, "found " + std::to_string(count) + " numbers; expected a 4x4 matrix (16 numbers)");
  return M;
}

void write_matrix4(const std::string& path, const Eigen::Matrix4d& M) {
  io::write_file_atomically(path, [&](std::ostream& os) {
    char buf[128];
    for (int r = 0; r < 4; ++r) {
      std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g\n", M(r, 0), M(r, 1), M(r, 2), M(r, 3));
      os << buf;
    }
  });
}

nlohmann::json vec6_json(const Vector6d& v) { return {v[0], v[1], v[2], v[3], v[4], v[5]}; }

void run_register(const RegisterOptions& o, const CommonOptions& common) {
  reg::RegistrationPipelineSettings s;
  s.method = reg::parse_registration_method(o.method);
  s.icp.cost = s.method == reg::RegistrationMethod::icp ? reg::parse_icp_cost(o.method) : reg::parse_icp_cost(o.cost);
  s.voxel_size = o.voxel;
  s.estimate_normals = o.estimate_normals;
  s.num_threads = common.threads;
  s.icp.max_iterations = o.max_iterations;
  if (o.max_distance > 0.0) {
    s.icp.max_correspondence_distance = o.max_distance;
    s.ransac.max_correspondence_distance = o.max_distance;
    s.fgr.max_correspondence_distance = o.max_distance;
  } else {
    s.ransac.max_correspondence_distance = 0.0;  // follow the voxel size
    s.fgr.max_correspondence_distance = 0.0;
  }
  s.icp.kernel.kernel = reg::parse_robust_kernel(o.kernel);
  if (o.kernel_scale > 0.0) s.icp.kernel.scale = o.kernel_scale;
  else s.icp.kernel.adaptive_scale = s.icp.kernel.kernel != reg::RobustKernel::none;
  s.ransac.seed = s.fgr.seed = o.seed;
  if (!o.init.empty()) {
    const Eigen::Matrix4d M = read_matrix4(o.init);
    try {
      s.icp.initial_guess = isometry_from_matrix(M);
    } catch (const Error& e) {
      throw InvalidArgument(o.init + ": not a rigid transform: " + e.what());
    }
  }
  const PointCloud source = io::read_point_cloud(o.source);
  const PointCloud target = io::read_point_cloud(o.target);
  reg::RegistrationPipelineResult r;
  try {
    r = reg::register_clouds(source, target, s);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(e.what()) + " (source " + o.source + ", target " + o.target + ")");
  }
  if (!r.success) throw Error("registration failed: " + r.message + " (nothing written)");
  write_matrix4(o.output, r.T_target_source.matrix());
  if (!o.apply.empty()) io::write_point_cloud(o.apply, transformed(source, r.T_target_source));

  if (common.json) {
    nlohmann::json j = {{"source", o.source},
                        {"target", o.target},
                        {"method", reg::to_string(s.method)},
                        {"T_target_source", matrix_json(r.T_target_source.matrix())},
                        {"fitness", r.fitness},
                        {"rmse", r.rmse},
                        {"source_points", r.source_points},
                        {"target_points", r.target_points},
                        {"message", r.message},
                        {"seconds", r.seconds_total}};
    if (s.method == reg::RegistrationMethod::icp || s.method == reg::RegistrationMethod::ransac_icp ||
        s.method == reg::RegistrationMethod::fgr_icp) {
      nlohmann::json dirs = nlohmann::json::array();
      for (const auto& d : r.icp.degenerate_directions) dirs.push_back(vec6_json(d));
      nlohmann::json info = nlohmann::json::array();
      for (int i = 0; i < 6; ++i) info.push_back(vec6_json(r.icp.information.row(i).transpose()));
      j["icp"] = {{"cost", reg::to_string(s.icp.cost)},   {"converged", r.icp.converged},
                  {"iterations", r.icp.iterations},      {"num_inliers", r.icp.num_inliers},
                  {"fitness", r.icp.fitness},            {"rmse", r.icp.rmse},
                  {"degenerate", r.icp.degenerate},      {"degenerate_directions", dirs},
                  {"information", info},                 {"seconds", r.icp.timings.total}};
    }
    if (s.method != reg::RegistrationMethod::icp)
      j["global"] = {{"success", r.global.success},
                     {"num_matches", r.num_matches},
                     {"num_inlier_correspondences", r.global.num_inlier_correspondences},
                     {"iterations", r.global.iterations},
                     {"fitness", r.global.fitness},
                     {"rmse", r.global.rmse},
                     {"seconds_features", r.seconds_features},
                     {"seconds_solve", r.global.timings.solve}};
    print_json(j);
  } else if (!common.quiet) {
    std::printf("fitness %.6f rmse %.6g (%s: %s)\n", r.fitness, r.rmse, reg::to_string(s.method), r.message.c_str());
    if (r.icp.degenerate && s.method != reg::RegistrationMethod::ransac && s.method != reg::RegistrationMethod::fgr)
      std::printf("warning: %zu degenerate direction(s): the geometry does not constrain the full pose\n", r.icp.degenerate_directions.size());
    std::printf("wrote %s\n", o.output.c_str());
  }
}

const RegisterCommand reg_cmd("register", [](CLI::App& app, CommonOptions& common) {
  auto o = std::make_shared<RegisterOptions>();
  auto* sub = app.add_subcommand("register", "Estimate the rigid transform T_target_source that aligns SOURCE onto TARGET");
  sub->add_option("source", o->source, "Source cloud (moved)")->required();
  sub->add_option("target", o->target, "Target cloud (fixed)")->required();
  sub->add_option("-o,--output", o->output, "Output 4x4 transform (text, 4 rows)")->required();
  sub->add_option("--method", o->method,
                  "icp (point-to-point), point_to_point_gn, plane, symmetric, gicp, colored, ransac, fgr, ransac+icp, fgr+icp")
      ->capture_default_str();
  sub->add_option("--cost", o->cost, "ICP cost of the refinement after ransac / fgr (plane, gicp, icp, ...)")->capture_default_str();
  sub->add_option("--voxel", o->voxel, "Voxel filter size [m] for both clouds (needed by ransac / fgr; sets their scales)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--max-distance", o->max_distance, "Correspondence distance gate [m] (default: 2 x voxel, or 0.05)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--max-iterations", o->max_iterations, "ICP iterations at most")->check(CLI::NonNegativeNumber)->capture_default_str();
  sub->add_option("--kernel", o->kernel, "Robust kernel: none, huber, tukey, cauchy, geman_mcclure")->capture_default_str();
  sub->add_option("--kernel-scale", o->kernel_scale, "Kernel width [m] (default: adaptive, from the residuals' MAD)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--init", o->init, "Initial T_target_source (4x4 text)");
  sub->add_option("--apply", o->apply, "Write the source moved by the result to this cloud file");
  sub->add_flag("--estimate-normals", o->estimate_normals, "Compute normals the method needs when the clouds have none");
  sub->add_option("--seed", o->seed, "Seed of RANSAC / FGR sampling")->capture_default_str();
  add_common_flags(*sub, common);
  sub->callback([o, &common] { run_register(*o, common); });
});

}  // namespace
}  // namespace rpk::cli
