// rpk sim bin|room|floor: generate ground-truthed synthetic scenes (rpk::sim). Each verb picks a
// preset, applies the flags, calls one simulate_* function and writes the result into DIR through
// a staging folder (DIR.tmp renamed on success), so no partial output is left behind.
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "json_output.hpp"
#include "progress_bar.hpp"
#include "rpk/core/error.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/sim/bin_scene.hpp"
#include "rpk/sim/floor_scene.hpp"
#include "rpk/sim/output_folder.hpp"
#include "rpk/sim/room_scene.hpp"

namespace rpk::cli {
namespace {

struct SimOptions {
  std::string output;
  std::string preset = "small";
  std::uint64_t seed = 1;
  bool force = false;
};

struct BinOptions {
  SimOptions sim;
  int parts = 0;
  std::string types;
  std::vector<std::string> models;
};

struct RoomOptions {
  SimOptions sim;
  int frames = 0;
  int people = -1;
};

struct FloorOptions {
  SimOptions sim;
  int scans = 0;
};

void add_sim_flags(CLI::App& sub, SimOptions& o, CommonOptions& common) {
  sub.add_option("-o,--output", o.output, "Output folder (created; must be empty unless --force)")->required();
  sub.add_option("--preset", o.preset, "Size preset: small (tests), medium, large (benchmarks)")
      ->check(CLI::IsMember({"small", "medium", "large"}))
      ->capture_default_str();
  sub.add_option("--seed", o.seed, "Random seed (same seed, same bytes)")->capture_default_str();
  sub.add_flag("--force", o.force, "Replace a non-empty output folder");
  add_common_flags(sub, common);
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

void finish(const std::string& scene, const SimOptions& o, const CommonOptions& common, nlohmann::json summary,
            double seconds, const std::string& human) {
  summary["scene"] = scene;
  summary["output"] = o.output;
  summary["preset"] = o.preset;
  summary["seed"] = o.seed;
  summary["seconds"] = seconds;
  if (common.json) print_json(summary);
  else if (!common.quiet) std::printf("%s -> %s (%.2f s)\n", human.c_str(), o.output.c_str(), seconds);
}

void run_bin(const BinOptions& o, const CommonOptions& common) {
  sim::BinSettings s = sim::bin_preset(o.sim.preset);
  s.seed = o.sim.seed;
  s.parallel.num_threads = common.threads;
  s.rgbd.parallel.num_threads = common.threads;
  s.scanner.parallel.num_threads = common.threads;
  if (o.parts > 0) s.part_count = o.parts;
  s.part_types = split_commas(o.types);
  std::vector<sim::PartModel> catalogue = sim::builtin_parts();
  for (const auto& path : o.models) {
    sim::PartModel m;
    m.name = std::filesystem::path(path).stem().string();
    m.class_id = int(catalogue.size());
    m.mesh = io::read_mesh(path);
    catalogue.push_back(std::move(m));
    if (o.types.empty()) s.part_types.push_back(catalogue.back().name);
  }
  sim::StagedOutputFolder out(o.sim.output, o.sim.force);
  Timer timer;
  ProgressBar bar("sim bin", !common.quiet && !common.json);
  const sim::BinScene scene = sim::simulate_bin(s, catalogue, [&](std::size_t d, std::size_t t) { bar.update(d, t); });
  sim::write_bin_scene(scene, out.staging());
  out.commit();
  bar.finish();
  nlohmann::json parts = nlohmann::json::array();
  for (const auto& p : scene.parts) parts.push_back({{"instance", p.instance_id}, {"type", p.type}, {"visibility", p.visibility}});
  finish("bin", o.sim, common,
         {{"parts", parts},
          {"points", scene.scan.cloud.size()},
          {"at_rest", scene.at_rest},
          {"physics_steps", scene.physics_steps},
          {"final_max_speed", scene.final_max_speed},
          {"files", {"scene.ply", "depth.png", "color.png", "scene.json", "models/"}}},
         timer.seconds(),
         "bin: " + std::to_string(scene.parts.size()) + " parts, " + std::to_string(scene.scan.cloud.size()) + " points" +
             (scene.at_rest ? "" : " (step cap reached before rest)"));
}

void run_floor(const FloorOptions& o, const CommonOptions& common) {
  sim::FloorSettings s = sim::floor_preset(o.sim.preset);
  s.seed = o.sim.seed;
  if (o.scans > 0) s.scan_count = o.scans;
  sim::StagedOutputFolder out(o.sim.output, o.sim.force);
  Timer timer;
  ProgressBar bar("sim floor", !common.quiet && !common.json);
  const sim::FloorSequence seq = sim::simulate_floor(s, [&](std::size_t d, std::size_t t) { bar.update(d, t); });
  sim::write_floor_sequence(seq, out.staging());
  out.commit();
  bar.finish();
  finish("floor", o.sim, common,
         {{"scans", seq.timestamps.size()},
          {"beams", s.laser.beam_count},
          {"relations", seq.relations.size()},
          {"walls", seq.plan.walls.size()},
          {"files", {"floor.clf", "groundtruth.txt", "floor.relations"}}},
         timer.seconds(),
         "floor: " + std::to_string(seq.timestamps.size()) + " scans, " + std::to_string(seq.relations.size()) + " relations");
}

void run_room(const RoomOptions& o, const CommonOptions& common) {
  sim::RoomSettings s = sim::room_preset(o.sim.preset);
  s.seed = o.sim.seed;
  s.parallel.num_threads = common.threads;
  if (o.frames > 0) s.frame_count = o.frames;
  if (o.people >= 0) s.people = o.people;
  sim::StagedOutputFolder out(o.sim.output, o.sim.force);
  Timer timer;
  ProgressBar bar("sim room", !common.quiet && !common.json);
  const sim::RoomSequenceInfo info =
      sim::simulate_room(s, out.staging(), [&](std::size_t d, std::size_t t) { bar.update(d, t); });
  out.commit();
  bar.finish();
  finish("room", o.sim, common,
         {{"frames", info.frames},
          {"width", s.rgbd.intrinsics.width},
          {"height", s.rgbd.intrinsics.height},
          {"people", s.people},
          {"dynamic_pixels", info.dynamic_pixels},
          {"files", {"rgb/", "depth/", "thermal/", "mask/", "rgb.txt", "depth.txt", "groundtruth.txt", "calib.json"}}},
         timer.seconds(), "room: " + std::to_string(info.frames) + " frames");
}

const RegisterCommand reg("sim", [](CLI::App& app, CommonOptions& common) {
  auto* sim = app.add_subcommand("sim", "Generate ground-truthed synthetic scenes: bin (parts), room (RGB-D), floor (2D laser)");
  sim->require_subcommand(1);

  auto bin = std::make_shared<BinOptions>();
  auto* b = sim->add_subcommand("bin", "Parts dropped into a bin (Bullet), seen by a structured-light scanner and an RGB-D camera");
  add_sim_flags(*b, bin->sim, common);
  b->add_option("--parts", bin->parts, "Number of parts (default: from the preset)")->check(CLI::PositiveNumber);
  b->add_option("--types", bin->types, "Comma-separated part types to draw from (default: all built-in types)");
  b->add_option("--model", bin->models, "Extra part model (PLY / STL / OBJ, metres, closed mesh); repeatable");
  b->callback([bin, &common] { run_bin(*bin, common); });

  auto room = std::make_shared<RoomOptions>();
  auto* r = sim->add_subcommand("room", "A furnished room and a looping camera path, TUM RGB-D layout plus thermal and masks");
  add_sim_flags(*r, room->sim, common);
  r->add_option("--frames", room->frames, "Number of frames (default: from the preset)")->check(CLI::PositiveNumber);
  r->add_option("--people", room->people, "Number of walking people (default: from the preset)")->check(CLI::NonNegativeNumber);
  r->callback([room, &common] { run_room(*room, common); });

  auto floor = std::make_shared<FloorOptions>();
  auto* f = sim->add_subcommand("floor", "A 2D floor plan and a robot loop: CARMEN log, ground truth, Freiburg relations");
  add_sim_flags(*f, floor->sim, common);
  f->add_option("--scans", floor->scans, "Number of laser scans (default: from the preset)")->check(CLI::PositiveNumber);
  f->callback([floor, &common] { run_floor(*floor, common); });
});

}  // namespace
}  // namespace rpk::cli
