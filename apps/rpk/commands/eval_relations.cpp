// rpk eval relations TRAJ RELATIONS: Freiburg relation errors (Kuemmerle et al. 2009) of a TUM trajectory
// against a relation file. Attaches to the "eval" subcommand (created by eval.cpp, set up before us).
#include <cstdio>
#include <string>

#include "command.hpp"
#include "json_output.hpp"
#include "rpk/core/error.hpp"
#include "rpk/eval/relation_error.hpp"
#include "rpk/io/relations.hpp"
#include "rpk/io/trajectory_io.hpp"

namespace rpk::cli {

/// Shared with `rpk scan2d eval`: read, evaluate, print (table or JSON).
void run_relation_eval(const std::string& trajectory_path, const std::string& relations_path, double max_dt, bool json,
                       bool quiet) {
  const Trajectory traj = io::read_tum_trajectory(trajectory_path);
  std::vector<PoseRelation> rels;
  for (const auto& r : io::read_relations(relations_path)) rels.push_back({r.t1, r.t2, r.transform()});
  const auto res = relation_error(traj, rels, {.max_time_difference = max_dt, .planar = true});
  if (res.used == 0)
    throw Error("no relation of " + relations_path + " has poses at both timestamps in " + trajectory_path + " (within " +
                std::to_string(max_dt) + " s)");
  auto stats = [](const ErrorStatistics& s) {
    return nlohmann::json{{"mean", s.mean}, {"std", s.std}, {"median", s.median}, {"max", s.max}};
  };
  if (json) {
    print_json({{"trajectory", trajectory_path},
                {"relations", relations_path},
                {"used", res.used},
                {"missing", res.missing},
                {"translation_m", stats(res.translation)},
                {"rotation_deg", stats(res.rotation)},
                {"translation_squared_m2", stats(res.translation_squared)},
                {"rotation_squared_deg2", stats(res.rotation_squared)}});
    return;
  }
  if (quiet) return;
  std::printf("relations used %zu, missing %zu\n", res.used, res.missing);
  std::printf("%-22s %12s %12s %12s %12s\n", "", "mean", "std", "median", "max");
  auto row = [](const char* name, const ErrorStatistics& s) {
    std::printf("%-22s %12.6f %12.6f %12.6f %12.6f\n", name, s.mean, s.std, s.median, s.max);
  };
  row("translation [m]", res.translation);
  row("rotation [deg]", res.rotation);
  row("translation^2 [m^2]", res.translation_squared);
  row("rotation^2 [deg^2]", res.rotation_squared);
}

namespace {

struct RelationsOptions {
  std::string trajectory, relations;
  double max_dt = 0.01;
};

const RegisterCommand reg("eval.relations", [](CLI::App& app, CommonOptions& common) {
  CLI::App* eval = nullptr;
  try {
    eval = app.get_subcommand("eval");
  } catch (const CLI::OptionNotFound&) {
    // eval.cpp is not part of this build: create the group ourselves.
    eval = app.add_subcommand("eval", "Evaluate results against ground truth");
    eval->require_subcommand(1);
  }
  auto opts = std::make_shared<RelationsOptions>();
  auto* sub = eval->add_subcommand(
      "relations",
      "Relation error (Kuemmerle et al. 2009) of a TUM trajectory against a Freiburg relation file\n"
      "(`t1 t2 x y z roll pitch yaw`): mean/std/median/max translational [m] and rotational [deg] error");
  sub->add_option("TRAJ", opts->trajectory, "Estimated trajectory, TUM format (t x y z qx qy qz qw)")->required();
  sub->add_option("RELATIONS", opts->relations, "Freiburg relation file")->required();
  sub->add_option("--max-dt", opts->max_dt, "Max time difference [s] between a relation timestamp and a pose")
      ->check(CLI::NonNegativeNumber);
  add_common_flags(*sub, common);
  sub->callback([opts, &common] { run_relation_eval(opts->trajectory, opts->relations, opts->max_dt, common.json, common.quiet); });
});

}  // namespace
}  // namespace rpk::cli
