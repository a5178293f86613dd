// rpk plot trajectory | errors | scan: 2D figures (PNG or SVG by extension) of trajectories, position
// error over time, and one laser scan from a CARMEN log (rpk::viz plots).
#include <algorithm>
#include <cstdio>
#include <memory>

#include "command.hpp"
#include "json_output.hpp"
#include "rpk/core/error.hpp"
#include "rpk/eval/trajectory_metrics.hpp"
#include "rpk/io/carmen.hpp"
#include "rpk/io/trajectory_io.hpp"
#include "rpk/viz/plot_builders.hpp"

namespace rpk::cli {
namespace {

struct PlotOptions {
  std::vector<std::string> files;
  std::vector<std::string> names;
  std::string output;
  std::string format = "tum";
  std::string title;
  bool no_ground_truth = false;
  std::string align = "none";
  double max_dt = 0.02;
  std::string log;
  std::size_t frame = 0;
  bool world = false;
  viz::FigureSettings figure;
};

std::vector<viz::NamedTrajectory> read_trajectories(const PlotOptions& opt) {
  if (!opt.names.empty() && opt.names.size() != opt.files.size())
    throw InvalidArgument("--names has " + std::to_string(opt.names.size()) + " names for " + std::to_string(opt.files.size()) +
                          " trajectory files");
  const auto format = io::trajectory_format_from_name(opt.format);
  std::vector<viz::NamedTrajectory> out;
  for (std::size_t i = 0; i < opt.files.size(); ++i) {
    viz::NamedTrajectory t;
    t.name = opt.names.empty() ? std::filesystem::path(opt.files[i]).stem().string() : opt.names[i];
    t.trajectory = io::read_trajectory(opt.files[i], format);
    out.push_back(std::move(t));
  }
  return out;
}

// Bring each estimate into the ground truth's frame before plotting. "first": the estimate's first pose
// is put on the ground-truth pose at that time (odometry starts at identity in its own frame);
// "rigid" / "sim3": the least-squares alignment of rpk eval ate.
void align_estimates(std::vector<viz::NamedTrajectory>& trajs, const std::string& align, double max_dt) {
  if (align == "none" || trajs.size() < 2) return;
  const Trajectory& gt = trajs[0].trajectory;
  for (std::size_t k = 1; k < trajs.size(); ++k) {
    Trajectory& est = trajs[k].trajectory;
    if (est.empty()) continue;
    if (align == "first") {
      const auto i = closest_pose_index(gt, est.front().timestamp, max_dt);
      if (!i)
        throw InvalidArgument("--align first: no ground-truth pose within " + std::to_string(max_dt) + " s of the first pose of '" +
                              trajs[k].name + "'");
      const Isometry3d T_gt_est = gt[*i].pose * est.front().pose.inverse();
      for (auto& p : est) p.pose = T_gt_est * p.pose;
      continue;
    }
    AteSettings settings;
    settings.max_dt = max_dt;
    settings.alignment = trajectory_alignment_from_name(align);
    const AteResult ate = absolute_trajectory_error(gt, est, settings);
    if (!ate.valid) throw InvalidArgument("--align " + align + " failed for '" + trajs[k].name + "': " + ate.failure);
    for (auto& p : est) {
      p.pose.translation() = ate.S_gt_est.apply(p.pose.translation());
      p.pose.linear() = ate.S_gt_est.rotation * p.pose.linear();
    }
  }
}

void check_align_name(const std::string& align) {
  if (align != "none" && align != "first" && align != "rigid" && align != "sim3")
    throw InvalidArgument("--align must be none, first, rigid or sim3, got '" + align + "'");
}

void report(const CommonOptions& common, const std::string& output, nlohmann::json j, const std::string& human) {
  j["output"] = output;
  if (common.json) print_json(j);
  else if (!common.quiet) std::printf("wrote %s: %s\n", output.c_str(), human.c_str());
}

void run_trajectory(const PlotOptions& opt, const CommonOptions& common) {
  check_align_name(opt.align);
  auto trajs = read_trajectories(opt);
  if (!opt.no_ground_truth) align_estimates(trajs, opt.align, opt.max_dt);
  viz::TrajectoryPlotSettings s;
  s.first_is_ground_truth = !opt.no_ground_truth;
  if (!opt.title.empty()) s.title = opt.title;
  viz::write_figure(opt.output, viz::trajectory_top_view_plot(trajs, s), opt.figure);
  nlohmann::json j;
  j["series"] = nlohmann::json::array();
  for (const auto& t : trajs) j["series"].push_back({{"name", t.name}, {"poses", t.trajectory.size()}});
  report(common, opt.output, j, std::to_string(trajs.size()) + " trajectories");
}

void run_errors(const PlotOptions& opt, const CommonOptions& common) {
  check_align_name(opt.align);
  auto trajs = read_trajectories(opt);
  if (trajs.size() < 2) throw InvalidArgument("rpk plot errors: give the ground truth and at least one estimate");
  align_estimates(trajs, opt.align, opt.max_dt);
  const std::vector<viz::NamedTrajectory> estimates(trajs.begin() + 1, trajs.end());
  const auto curves = viz::position_error_curves(trajs[0], estimates, opt.max_dt);
  viz::write_figure(opt.output,
                    viz::error_curve_plot(curves, opt.title.empty() ? (opt.align == "none" ? "Position error (unaligned)" : "Position error (aligned: " + opt.align + ")") : opt.title, "error [m]"),
                    opt.figure);
  nlohmann::json j;
  j["series"] = nlohmann::json::array();
  for (const auto& c : curves) {
    const double max_error = c.error.empty() ? 0.0 : *std::max_element(c.error.begin(), c.error.end());
    j["series"].push_back({{"name", c.name}, {"matched_poses", c.error.size()}, {"max_error", max_error}});
  }
  report(common, opt.output, j, std::to_string(curves.size()) + " error curves");
}

void run_scan(const PlotOptions& opt, const CommonOptions& common) {
  const io::CarmenLog log = io::read_carmen_log(opt.log);
  if (log.scans.empty()) throw InvalidArgument(opt.log + ": the log holds no laser scans");
  if (opt.frame >= log.scans.size())
    throw InvalidArgument("--frame " + std::to_string(opt.frame) + " is out of range: " + opt.log + " holds " +
                          std::to_string(log.scans.size()) + " scans (0 .. " + std::to_string(log.scans.size() - 1) + ")");
  const io::CarmenLaserScan& scan = log.scans[opt.frame];
  viz::ScanPlotInput in;
  in.ranges = scan.ranges;
  in.start_angle = scan.start_angle;
  in.angular_resolution = scan.angular_resolution;
  in.max_range = scan.max_range;
  in.laser_pose = opt.world ? scan.laser_pose : SE2{};
  in.title = opt.title.empty() ? "Scan " + std::to_string(opt.frame) + " of " + std::filesystem::path(opt.log).filename().string()
                               : opt.title;
  const auto r = viz::scan_plot(in);
  viz::write_figure(opt.output, r.plot, opt.figure);
  nlohmann::json j;
  j["frame"] = opt.frame;
  j["scans_in_log"] = log.scans.size();
  j["points"] = r.points;
  j["invalid"] = r.invalid;
  j["timestamp"] = scan.timestamp;
  report(common, opt.output, j, std::to_string(r.points) + " returns (" + std::to_string(r.invalid) + " no-returns left out)");
}

void add_figure_flags(CLI::App* sub, PlotOptions& opt) {
  sub->add_option("-o,--output", opt.output, "Output figure (.png or .svg)")->required();
  sub->add_option("--width", opt.figure.width, "Figure width [px]")->capture_default_str();
  sub->add_option("--height", opt.figure.height, "Figure height [px]")->capture_default_str();
  sub->add_option("--title", opt.title, "Figure title");
}

const RegisterCommand reg("plot", [](CLI::App& app, CommonOptions& common) {
  auto opt = std::make_shared<PlotOptions>();
  auto* plot = app.add_subcommand("plot", "2D figures (PNG or SVG): trajectories, error curves, laser scans");
  plot->require_subcommand(1);

  auto* traj = plot->add_subcommand("trajectory", "Top view (x, y) of trajectories: ground truth (dashed) against estimates");
  traj->add_option("files", opt->files, "Trajectory files; the first is the ground truth")->required();
  traj->add_option("--names", opt->names, "Legend names, one per file (default: file stems)")->delimiter(',');
  traj->add_option("--format", opt->format, "tum | kitti | log")->capture_default_str();
  traj->add_flag("--no-ground-truth", opt->no_ground_truth, "Draw the first file like the others");
  traj->add_option("--align", opt->align, "Bring estimates into the ground truth's frame: none | first (start pose) | rigid | sim3")
      ->capture_default_str();
  traj->add_option("--max-dt", opt->max_dt, "Timestamp association tolerance for --align [s]")->capture_default_str();
  add_figure_flags(traj, *opt);
  add_common_flags(*traj, common);
  traj->callback([opt, &common] { run_trajectory(*opt, common); });

  auto* err = plot->add_subcommand("errors", "Position error of estimates against the ground truth over time (--align to align first)");
  err->add_option("files", opt->files, "GT then estimates")->required();
  err->add_option("--names", opt->names, "Legend names, one per file")->delimiter(',');
  err->add_option("--format", opt->format, "tum | kitti | log")->capture_default_str();
  err->add_option("--max-dt", opt->max_dt, "Timestamp association tolerance [s]")->capture_default_str();
  err->add_option("--align", opt->align, "none | first (start pose) | rigid | sim3")->capture_default_str();
  add_figure_flags(err, *opt);
  add_common_flags(*err, common);
  err->callback([opt, &common] { run_errors(*opt, common); });

  auto* scan = plot->add_subcommand("scan", "One laser scan of a CARMEN log as points, with the laser position and heading");
  scan->add_option("log", opt->log, "CARMEN log (.log, .clf, .gz)")->required();
  scan->add_option("--frame", opt->frame, "Scan index (0-based, in file order)")->capture_default_str();
  scan->add_flag("--world", opt->world, "Place the scan at its laser pose in the odometry frame (default: laser frame)");
  add_figure_flags(scan, *opt);
  add_common_flags(*scan, common);
  scan->callback([opt, &common] { run_scan(*opt, common); });
});

}  // namespace
}  // namespace rpk::cli
