// rpk eval ate|rpe: trajectory accuracy against ground truth as in the TUM RGB-D benchmark tools
// (Sturm et al., IROS 2012). Reads the two trajectory files, calls rpk::absolute_trajectory_error /
// rpk::relative_pose_error, prints a short table (or --json). Other eval verbs attach themselves to the
// "eval" subcommand created here (app.get_subcommand("eval")).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "json_output.hpp"
#include "rpk/core/error.hpp"
#include "rpk/eval/trajectory_metrics.hpp"
#include "rpk/io/trajectory_io.hpp"

namespace rpk::cli {
namespace {

struct EvalFiles {
  std::string groundtruth, estimate, format = "tum";
};

nlohmann::json stats_json(const ErrorStatistics& s, double unit_factor = 1.0) {
  return {{"count", s.count},           {"rmse", s.rmse * unit_factor}, {"mean", s.mean * unit_factor},
          {"median", s.median * unit_factor}, {"std", s.std * unit_factor},   {"min", s.min * unit_factor},
          {"max", s.max * unit_factor}};
}

void print_stats_rows(const ErrorStatistics& s, const char* unit, double unit_factor = 1.0) {
  std::printf("  rmse    %12.6f %s\n", s.rmse * unit_factor, unit);
  std::printf("  mean    %12.6f %s\n", s.mean * unit_factor, unit);
  std::printf("  median  %12.6f %s\n", s.median * unit_factor, unit);
  std::printf("  std     %12.6f %s\n", s.std * unit_factor, unit);
  std::printf("  min     %12.6f %s\n", s.min * unit_factor, unit);
  std::printf("  max     %12.6f %s\n", s.max * unit_factor, unit);
}

void add_file_arguments(CLI::App& sub, EvalFiles& files) {
  sub.add_option("GT", files.groundtruth, "Ground-truth trajectory file")->required();
  sub.add_option("EST", files.estimate, "Estimated trajectory file")->required();
  sub.add_option("--format", files.format, "File format of both trajectories: tum (t tx ty tz qx qy qz qw), kitti (3x4 per line, "
                                           "timestamps = line index) or log (Redwood .log)")
      ->check(CLI::IsMember({"tum", "kitti", "log"}))
      ->capture_default_str();
}

struct AteOptions {
  EvalFiles files;
  AteSettings settings;
  std::string align = "rigid";
  std::string output;
};

struct RpeOptions {
  EvalFiles files;
  RpeSettings settings;
  std::string unit = "frames";
};

/// Estimate poses mapped into the ground-truth frame by the ATE alignment (scale applied to positions).
Trajectory aligned_estimate(const Trajectory& estimate, const SimilarityTransform3& S) {
  Trajectory out = estimate;
  for (auto& p : out) {
    Isometry3d T = Isometry3d::Identity();
    T.linear() = S.rotation * p.pose.linear();
    T.translation() = S.apply(p.pose.translation());
    p.pose = T;
  }
  return out;
}

void run_ate(const AteOptions& o, const CommonOptions& common) {
  const auto format = io::trajectory_format_from_name(o.files.format);
  const Trajectory gt = io::read_trajectory(o.files.groundtruth, format);
  const Trajectory est = io::read_trajectory(o.files.estimate, format);
  AteSettings settings = o.settings;
  settings.alignment = trajectory_alignment_from_name(o.align);
  const AteResult r = absolute_trajectory_error(gt, est, settings);
  if (!r.valid) throw Error("ATE of " + o.files.estimate + " against " + o.files.groundtruth + ": " + r.failure);
  if (!o.output.empty()) io::write_tum_trajectory(o.output, aligned_estimate(est, r.S_gt_est));
  if (common.json) {
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    M.topLeftCorner<3, 3>() = r.S_gt_est.scale * r.S_gt_est.rotation;
    M.topRightCorner<3, 1>() = r.S_gt_est.translation;
    nlohmann::json j = {{"metric", "ate"},
                        {"groundtruth", o.files.groundtruth},
                        {"estimate", o.files.estimate},
                        {"alignment", to_string(settings.alignment)},
                        {"max_dt", settings.max_dt},
                        {"groundtruth_poses", r.groundtruth_poses},
                        {"estimate_poses", r.estimate_poses},
                        {"pairs", r.pairs.size()},
                        {"translation_m", stats_json(r.translation)},
                        {"scale", r.S_gt_est.scale},
                        {"S_gt_est", matrix_json(M)}};
    if (!o.output.empty()) j["output"] = o.output;
    print_json(j);
    return;
  }
  if (common.quiet) return;
  std::printf("ATE of %s against %s\n", o.files.estimate.c_str(), o.files.groundtruth.c_str());
  std::printf("  %zu pose pairs within %.3f s (%zu ground-truth, %zu estimated poses), %s alignment", r.pairs.size(),
              settings.max_dt, r.groundtruth_poses, r.estimate_poses, to_string(settings.alignment));
  if (settings.alignment == TrajectoryAlignment::sim3) std::printf(", scale %.6f", r.S_gt_est.scale);
  std::printf("\n");
  print_stats_rows(r.translation, "m");
  if (!o.output.empty()) std::printf("aligned estimate written to %s\n", o.output.c_str());
}

void run_rpe(const RpeOptions& o, const CommonOptions& common) {
  const auto format = io::trajectory_format_from_name(o.files.format);
  const Trajectory gt = io::read_trajectory(o.files.groundtruth, format);
  const Trajectory est = io::read_trajectory(o.files.estimate, format);
  RpeSettings settings = o.settings;
  settings.unit = rpe_delta_unit_from_name(o.unit);
  const RpeResult r = relative_pose_error(gt, est, settings);
  if (!r.valid) throw Error("RPE of " + o.files.estimate + " against " + o.files.groundtruth + ": " + r.failure);
  constexpr double deg = 180.0 / M_PI;
  if (common.json) {
    print_json({{"metric", "rpe"},
                {"groundtruth", o.files.groundtruth},
                {"estimate", o.files.estimate},
                {"delta", settings.delta},
                {"delta_unit", to_string(settings.unit)},
                {"max_dt", settings.max_dt},
                {"associated_poses", r.associated_poses},
                {"pairs", r.errors.size()},
                {"translation_m", stats_json(r.translation)},
                {"rotation_deg", stats_json(r.rotation, deg)}});
    return;
  }
  if (common.quiet) return;
  std::printf("RPE of %s against %s\n", o.files.estimate.c_str(), o.files.groundtruth.c_str());
  std::printf("  %zu relative motions of delta %g %s over %zu associated poses\n", r.errors.size(), settings.delta,
              to_string(settings.unit), r.associated_poses);
  std::printf(" translation\n");
  print_stats_rows(r.translation, "m");
  std::printf(" rotation\n");
  print_stats_rows(r.rotation, "deg", deg);
}

const RegisterCommand reg("eval", [](CLI::App& app, CommonOptions& common) {
  auto* eval = app.add_subcommand("eval", "Evaluate results against ground truth (trajectories: ate, rpe)");
  eval->require_subcommand(1);

  auto ate_options = std::make_shared<AteOptions>();
  auto* ate = eval->add_subcommand("ate",
                                   "Absolute trajectory error (TUM RGB-D benchmark): associate poses by timestamp, align the "
                                   "estimate onto the ground truth, report position error statistics.\n"
                                   "Example: rpk eval ate groundtruth.txt estimate.txt --align sim3");
  add_file_arguments(*ate, ate_options->files);
  ate->add_option("--max-dt", ate_options->settings.max_dt, "Max timestamp difference of a pose pair [s]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  ate->add_option("--align", ate_options->align, "Alignment: rigid (SE3, RGB-D / stereo), sim3 (with scale, monocular) or none")
      ->check(CLI::IsMember({"rigid", "se3", "sim3", "none"}))
      ->capture_default_str();
  ate->add_option("-o,--output", ate_options->output, "Write the aligned estimate here (TUM format)");
  add_common_flags(*ate, common);
  ate->callback([ate_options, &common] { run_ate(*ate_options, common); });

  auto rpe_options = std::make_shared<RpeOptions>();
  auto* rpe = eval->add_subcommand("rpe",
                                   "Relative pose error (TUM RGB-D benchmark): error of the relative motion over a fixed "
                                   "step, translational [m] and rotational [deg]; no alignment needed.\n"
                                   "Example: rpk eval rpe groundtruth.txt estimate.txt --delta 1 --delta-unit m");
  add_file_arguments(*rpe, rpe_options->files);
  rpe->add_option("--delta", rpe_options->settings.delta, "Step between the two poses of a relative motion, in --delta-unit")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  rpe->add_option("--delta-unit", rpe_options->unit, "Unit of --delta: frames (associated poses), m (ground-truth path length) or s")
      ->check(CLI::IsMember({"frames", "m", "s"}))
      ->capture_default_str();
  rpe->add_option("--max-dt", rpe_options->settings.max_dt, "Max timestamp difference when associating the trajectories [s]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  add_common_flags(*rpe, common);
  rpe->callback([rpe_options, &common] { run_rpe(*rpe_options, common); });
});

}  // namespace
}  // namespace rpk::cli
