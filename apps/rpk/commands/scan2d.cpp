// rpk scan2d odometry|eval|sweep: 2D laser odometry on CARMEN logs with the method variants of seed 004
// (directional line endpoints + ICP), Freiburg relation errors, and the paper's parameter sweeps.
// Thin shell: flags -> rpk::scan2d settings -> library calls -> TUM trajectory / tables.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "json_output.hpp"
#include "progress_bar.hpp"
#include "rpk/core/error.hpp"
#include "rpk/eval/relation_error.hpp"
#include "rpk/io/carmen.hpp"
#include "rpk/io/relations.hpp"
#include "rpk/io/trajectory_io.hpp"
#include "rpk/scan2d/laser_odometry.hpp"

namespace rpk::cli {

void run_relation_eval(const std::string& trajectory_path, const std::string& relations_path, double max_dt, bool json,
                       bool quiet);  // eval_relations.cpp

namespace {

struct Scan2dOptions {
  std::string log, output, relations, method = "directional+icp", on_error = "stop", prior = "odometry";
  double max_dt = 0.01;
  double distance_threshold = scan2d::LineExtractionSettings{}.distance_threshold;
  double distance_constraint = scan2d::EndpointMatchSettings{}.distance_constraint;
  double angular_constraint = scan2d::EndpointMatchSettings{}.angular_constraint_deg;
  double keyframe_distance = scan2d::LaserOdometrySettings{}.keyframe_distance;
  double keyframe_angle = scan2d::LaserOdometrySettings{}.keyframe_angle_deg;
  double max_range = 0.0;
  bool local_map = false;
  std::size_t local_map_keyframes = scan2d::LaserOdometrySettings{}.local_map_keyframes;
  std::size_t max_scans = 0;
  std::string trajectory;
};

struct LoadedScans {
  std::vector<scan2d::LaserScan2D> scans;
  std::size_t skipped_lines = 0;
  std::string first_skipped;
};

io::OnError parse_on_error(const std::string& s) {
  if (s == "stop") return io::OnError::stop;
  if (s == "skip") return io::OnError::skip;
  throw InvalidArgument("--on-error must be 'skip' or 'stop', got '" + s + "'");
}

/// CARMEN log -> plain scans (front laser / ROBOTLASER1; odometry from the embedded robot pose).
LoadedScans load_scans(const Scan2dOptions& o) {
  io::CarmenReadSettings rs;
  rs.on_error = parse_on_error(o.on_error);
  rs.read_rear_laser = false;
  const auto log = io::read_carmen_log(o.log, rs);
  LoadedScans out;
  out.skipped_lines = log.skipped.size();
  if (!log.skipped.empty())
    out.first_skipped = "line " + std::to_string(log.skipped.front().line) + ": " + log.skipped.front().reason;
  double offset = 0.0;
  if (auto it = log.params.find("robot_frontlaser_offset"); it != log.params.end()) {
    try {
      offset = std::stod(it->second);
    } catch (const std::exception&) {
      throw ParseError(o.log, 0, "PARAM robot_frontlaser_offset is not a number: '" + it->second + "'");
    }
  }
  // FLASER carries no max range: the largest reading in the log is the "no return" value.
  float log_max = 0.0f;
  for (const auto& s : log.scans)
    for (float r : s.ranges)
      if (std::isfinite(r)) log_max = std::max(log_max, r);
  for (const auto& c : log.scans) {
    if (o.max_scans > 0 && out.scans.size() >= o.max_scans) break;
    scan2d::LaserScan2D s;
    s.ranges = c.ranges;
    s.angle_min = c.start_angle;
    s.angle_increment = c.angular_resolution;
    s.range_max = o.max_range > 0.0 ? o.max_range : (c.max_range > 0.0 ? c.max_range : double(log_max));
    s.timestamp = c.timestamp;
    s.odometry = c.robot_pose;
    s.T_robot_sensor = SE2{c.kind == io::CarmenLaserKind::robot_laser ? 0.0 : offset, 0.0, 0.0};
    if (c.kind == io::CarmenLaserKind::robot_laser) s.T_robot_sensor = c.robot_pose.inverse() * c.laser_pose;
    out.scans.push_back(std::move(s));
  }
  if (out.scans.empty()) throw Error(o.log + ": no laser scans (FLASER / ROBOTLASER1) in the log");
  return out;
}

scan2d::LaserOdometrySettings odometry_settings(const Scan2dOptions& o) {
  scan2d::LaserOdometrySettings s;
  const auto m = scan2d::parse_scan_match_method(o.method);
  if (!m)
    throw InvalidArgument("--method must be one of odometry, icp, endpoints, directional, directional+icp, "
                          "directional+plicp; got '" + o.method + "'");
  s.match.method = *m;
  s.match.lines.distance_threshold = o.distance_threshold;
  s.match.matching.distance_constraint = o.distance_constraint;
  s.match.matching.angular_constraint_deg = o.angular_constraint;
  s.keyframe_distance = o.keyframe_distance;
  s.keyframe_angle_deg = o.keyframe_angle;
  s.local_map = o.local_map;
  s.local_map_keyframes = o.local_map_keyframes;
  if (o.prior == "odometry") s.prior = scan2d::MotionPrior::odometry;
  else if (o.prior == "constant-velocity") s.prior = scan2d::MotionPrior::constant_velocity;
  else if (o.prior == "none") s.prior = scan2d::MotionPrior::none;
  else throw InvalidArgument("--prior must be odometry, constant-velocity or none; got '" + o.prior + "'");
  return s;
}

Trajectory to_trajectory(const scan2d::LaserOdometryResult& r) {
  Trajectory t;
  t.reserve(r.steps.size());
  for (const auto& s : r.steps) t.push_back({s.timestamp, s.pose.to_isometry3d()});
  return t;
}

void add_tuning_flags(CLI::App& sub, Scan2dOptions& o) {
  sub.add_option("--on-error", o.on_error, "Malformed log lines: stop (error naming the line) or skip (count them)")
      ->check(CLI::IsMember({"skip", "stop"}));
  sub.add_option("--prior", o.prior, "Motion prior: odometry (wheel), constant-velocity, none")
      ->check(CLI::IsMember({"odometry", "constant-velocity", "none"}));
  sub.add_option("--distance-threshold", o.distance_threshold, "Line extraction: max point-to-line distance [m]");
  sub.add_option("--distance-constraint", o.distance_constraint, "Endpoint matching: max endpoint distance [m]");
  sub.add_option("--angular-constraint", o.angular_constraint, "Directional endpoints: max direction difference [deg]");
  sub.add_option("--keyframe-distance", o.keyframe_distance, "New keyframe after this motion [m] (0 = every scan)");
  sub.add_option("--keyframe-angle", o.keyframe_angle, "... or this rotation [deg]");
  sub.add_flag("--local-map", o.local_map, "ICP against a sliding window of recent keyframes instead of the last one");
  sub.add_option("--local-map-keyframes", o.local_map_keyframes, "Keyframes in the local map");
  sub.add_option("--max-range", o.max_range, "Readings at or above this are 'no return' [m] (default: largest in the log)");
  sub.add_option("--max-scans", o.max_scans, "Use only the first N scans (0 = all)");
}

std::map<std::string, std::size_t> fallback_counts(const scan2d::LaserOdometryResult& r) {
  std::map<std::string, std::size_t> c;
  for (const auto& s : r.steps)
    if (s.match.fell_back) ++c[scan2d::to_string(s.match.reason)];
  return c;
}

void run_odometry(const Scan2dOptions& o, const CommonOptions& common) {
  const auto settings = odometry_settings(o);
  const auto loaded = load_scans(o);
  ProgressBar bar("scan2d " + o.method, !common.quiet);
  const auto res = scan2d::run_laser_odometry(loaded.scans, settings, [&](std::size_t d, std::size_t t) { bar.update(d, t); });
  bar.finish();
  io::write_tum_trajectory(o.output, to_trajectory(res));
  const auto fb = fallback_counts(res);
  // Matches whose endpoint pose lost the validation to ICP started from the prior (not a fallback).
  std::size_t endpoint_rejected = 0;
  for (const auto& st : res.steps) endpoint_rejected += st.match.icp_from_prior ? 1 : 0;
  if (common.json) {
    nlohmann::json reasons = nlohmann::json::object();
    for (const auto& [k, v] : fb) reasons[k] = v;
    print_json({{"log", o.log},
                {"output", o.output},
                {"method", o.method},
                {"scans", res.steps.size()},
                {"keyframes", res.keyframes},
                {"fallbacks", res.fallbacks},
                {"fallback_reasons", reasons},
                {"endpoint_pose_rejected", endpoint_rejected},
                {"skipped_lines", loaded.skipped_lines},
                {"median_ms_per_scan", res.median_match_ms},
                {"mean_ms_per_scan", res.mean_match_ms},
                {"seconds", res.total_seconds}});
    return;
  }
  if (common.quiet) return;
  std::printf("%zu scans, %zu keyframes, method %s: median %.3f ms per scan match (mean %.3f), %.1f s total\n",
              res.steps.size(), res.keyframes, o.method.c_str(), res.median_match_ms, res.mean_match_ms, res.total_seconds);
  std::printf("fallbacks: %zu", res.fallbacks);
  for (const auto& [k, v] : fb) std::printf("  [%s: %zu]", k.c_str(), v);
  std::printf("\n");
  if (endpoint_rejected > 0)
    std::printf("endpoint pose rejected by validation (ICP from the prior fitted better): %zu matches\n", endpoint_rejected);
  if (loaded.skipped_lines > 0)
    std::printf("skipped %zu malformed log lines (first: %s)\n", loaded.skipped_lines, loaded.first_skipped.c_str());
  std::printf("trajectory: %s\n", o.output.c_str());
}

// ---- sweep: the structure of the paper's Tables 1-6 on a public log ----

struct SweepRow {
  std::string label;
  RelationErrorResult all, adjacent;
  double median_ms = 0.0;
  std::size_t fallbacks = 0;
};

void run_sweep(const Scan2dOptions& o, const CommonOptions& common) {
  const auto loaded = load_scans(o);
  std::vector<PoseRelation> rels_all, rels_adjacent;
  for (const auto& r : io::read_relations(o.relations)) {
    rels_all.push_back({r.t1, r.t2, r.transform()});
    if (std::abs(r.t2 - r.t1) < 1.0) rels_adjacent.push_back(rels_all.back());
  }
  const RelationErrorSettings es{.max_time_difference = o.max_dt, .planar = true};
  auto run = [&](scan2d::LaserOdometrySettings s, const std::string& label) {
    const auto res = scan2d::run_laser_odometry(loaded.scans, s);
    const auto traj = to_trajectory(res);
    SweepRow row{label, relation_error(traj, rels_all, es), relation_error(traj, rels_adjacent, es), res.median_match_ms,
                 res.fallbacks};
    if (row.all.used == 0) throw Error("no relation of " + o.relations + " matches the log's scan timestamps");
    return row;
  };
  const auto base = odometry_settings(o);
  const double thresholds[] = {0.01, 0.04, 0.07, 0.10};
  const double constraints[] = {0.5, 1.0, 2.0, 3.0};
  const double angles[] = {50, 75, 100, 125, 150};
  const std::size_t total = 16 + 5 + scan2d::all_scan_match_methods().size();
  ProgressBar bar("scan2d sweep", !common.quiet);
  std::size_t done = 0;
  std::vector<SweepRow> t1, t2, t3;
  for (double c : constraints)
    for (double d : thresholds) {
      auto s = base;
      s.match.method = scan2d::ScanMatchMethod::endpoints;
      s.match.lines.distance_threshold = d;
      s.match.matching.distance_constraint = c;
      char label[64];
      std::snprintf(label, sizeof(label), "%.2f m x %.1f m", d, c);
      t1.push_back(run(s, label));
      bar.update(++done, total);
    }
  for (double a : angles) {
    auto s = base;
    s.match.method = scan2d::ScanMatchMethod::directional;
    s.match.matching.angular_constraint_deg = a;
    t2.push_back(run(s, std::to_string(int(a)) + " deg"));
    bar.update(++done, total);
  }
  for (auto m : scan2d::all_scan_match_methods()) {
    auto s = base;
    s.match.method = m;
    t3.push_back(run(s, scan2d::to_string(m)));
    bar.update(++done, total);
  }
  bar.finish();
  auto row_json = [](const SweepRow& r) {
    return nlohmann::json{{"label", r.label},
                          {"translation_mean_m", r.all.translation.mean},
                          {"translation_std_m", r.all.translation.std},
                          {"rotation_mean_deg", r.all.rotation.mean},
                          {"rotation_std_deg", r.all.rotation.std},
                          {"adjacent_translation_mean_m", r.adjacent.translation.mean},
                          {"adjacent_rotation_mean_deg", r.adjacent.rotation.mean},
                          {"relations_used", r.all.used},
                          {"median_ms_per_scan", r.median_ms},
                          {"fallbacks", r.fallbacks}};
  };
  if (common.json) {
    nlohmann::json j;
    j["log"] = o.log;
    j["relations"] = o.relations;
    j["scans"] = loaded.scans.size();
    for (const auto& r : t1) j["table1_endpoints_threshold_x_constraint"].push_back(row_json(r));
    for (const auto& r : t2) j["table2_directional_angular_constraint"].push_back(row_json(r));
    for (const auto& r : t3) j["table3_methods"].push_back(row_json(r));
    print_json(j);
    return;
  }
  if (common.quiet) return;
  std::printf("log %s, %zu scans; relations %s (%zu, of which %zu under 1 s apart)\n", o.log.c_str(), loaded.scans.size(),
              o.relations.c_str(), rels_all.size(), rels_adjacent.size());
  std::printf("\nTable 1 - endpoint matching: mean relation error, translation [m] / rotation [deg]\n");
  std::printf("%-12s", "constraint");
  for (double d : thresholds) std::printf("   thr %.2f m        ", d);
  std::printf("\n");
  for (std::size_t ci = 0; ci < 4; ++ci) {
    std::printf("%-12.1f", constraints[ci]);
    for (std::size_t di = 0; di < 4; ++di) {
      const auto& r = t1[ci * 4 + di];
      std::printf("   %7.4f / %7.3f", r.all.translation.mean, r.all.rotation.mean);
    }
    std::printf("\n");
  }
  std::printf("\nTable 2 - directional endpoints, distance constraint %.1f m: angular constraint\n", base.match.matching.distance_constraint);
  for (const auto& r : t2)
    std::printf("  %-10s %8.4f m  %8.3f deg\n", r.label.c_str(), r.all.translation.mean, r.all.rotation.mean);
  std::printf("\nTables 3/4/6 - methods: all relations (mean +- std) | relations < 1 s apart (mean) | time\n");
  std::printf("  %-18s %22s %22s %10s %10s %9s\n", "method", "translation [m]", "rotation [deg]", "adj. [m]", "adj. [deg]", "ms/scan");
  for (const auto& r : t3)
    std::printf("  %-18s %10.4f +- %8.4f %10.3f +- %8.3f %10.4f %10.3f %9.3f\n", r.label.c_str(), r.all.translation.mean,
                r.all.translation.std, r.all.rotation.mean, r.all.rotation.std, r.adjacent.translation.mean,
                r.adjacent.rotation.mean, r.median_ms);
}

const RegisterCommand reg("scan2d", [](CLI::App& app, CommonOptions& common) {
  auto* top = app.add_subcommand("scan2d", "2D laser scan matching and odometry on CARMEN logs (directional endpoints + ICP)");
  top->require_subcommand(1);
  auto o = std::make_shared<Scan2dOptions>();

  auto* odo = top->add_subcommand(
      "odometry",
      "Laser odometry over a CARMEN log (.clf / .log, optionally .gz): one pose per laser scan, stamped with the\n"
      "scan's timestamp, written as a TUM trajectory (t x y z qx qy qz qw)");
  odo->add_option("LOG", o->log, "CARMEN log file")->required();
  odo->add_option("-o,--output", o->output, "Output trajectory (TUM format)")->required();
  odo->add_option("--method", o->method,
                  "odometry | icp | endpoints | directional | directional+icp | directional+plicp")
      ->check(CLI::IsMember({"odometry", "icp", "endpoints", "directional", "directional+icp", "directional+plicp"}));
  add_tuning_flags(*odo, *o);
  add_common_flags(*odo, common);
  odo->callback([o, &common] { run_odometry(*o, common); });

  auto* ev = top->add_subcommand("eval", "Freiburg relation errors of a TUM trajectory (same as `rpk eval relations`)");
  ev->add_option("TRAJ", o->trajectory, "Estimated trajectory (TUM format)")->required();
  ev->add_option("RELATIONS", o->relations, "Freiburg relation file (t1 t2 x y z roll pitch yaw)")->required();
  ev->add_option("--max-dt", o->max_dt, "Max time difference [s] between a relation timestamp and a pose");
  add_common_flags(*ev, common);
  ev->callback([o, &common] { run_relation_eval(o->trajectory, o->relations, o->max_dt, common.json, common.quiet); });

  auto* sw = top->add_subcommand(
      "sweep",
      "The paper's sweeps on a log with relations: line distance threshold x endpoint distance constraint (Table 1),\n"
      "angular constraint of directional endpoints (Table 2), and every method (Tables 3, 4, 6)");
  sw->add_option("LOG", o->log, "CARMEN log file")->required();
  sw->add_option("RELATIONS", o->relations, "Freiburg relation file")->required();
  add_tuning_flags(*sw, *o);
  add_common_flags(*sw, common);
  sw->callback([o, &common] { run_sweep(*o, common); });
});

}  // namespace
}  // namespace rpk::cli
