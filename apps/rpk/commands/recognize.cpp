// rpk recognize train|detect|eval: 3D vector-pair recognition for bin picking (thesis seed 003, ch. 2).
// train: mesh -> VectorPairTrainSettings -> train_vector_pair_model -> .rpkm; detect: .rpkm + scene ->
// detect_vector_pairs -> detections.json (+ coloured PLY); eval: simulated bins -> evaluate_on_bins.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "command.hpp"
#include "json_output.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/recognition/bin_evaluation.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/recognition/vector_pair_model.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::cli {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct TrainOptions {
  std::string input, output, name;
  double l1 = 0.0, l2 = 0.0, theta_deg = 90.0, weight = 0.5;
  int viewpoints = 80;
};

struct DetectOptions {
  std::vector<std::string> models;
  std::string scene, output, apply_ply, sensor;
};

struct EvalOptions {
  int scenes = 10;
  int first_seed = 1;
  int part_count = 0;
  std::vector<std::string> types;
  std::string preset = "small", output;
};

Eigen::Vector3f parse_xyz(const std::string& text, const char* flag) {
  std::stringstream ss(text);
  Eigen::Vector3f v;
  char c1 = 0, c2 = 0;
  ss >> v.x() >> c1 >> v.y() >> c2 >> v.z();
  if (!ss || c1 != ',' || c2 != ',' || !(ss >> std::ws).eof() || !v.allFinite())
    throw CLI::ValidationError(flag, "expected three numbers x,y,z, got '" + text + "'");
  return v;
}

void run_train(const TrainOptions& o, const CommonOptions& common) {
  recognition::VectorPairTrainSettings s;
  s.l1 = o.l1;
  s.l2 = o.l2;
  s.theta = o.theta_deg * kDeg;
  s.weight = o.weight;
  s.viewpoints = o.viewpoints;
  s.parallel.num_threads = common.threads;
  const std::string name = o.name.empty() ? std::filesystem::path(o.input).stem().string() : o.name;
  const io::FileFormatInfo info = io::describe_file(o.input);
  recognition::VectorPairModel m;
  if (info.is_mesh) m = recognition::train_vector_pair_model(io::read_mesh(o.input), name, s);
  else m = recognition::train_vector_pair_model(io::read_point_cloud(o.input), name, s);
  recognition::write_vector_pair_model(o.output, m);
  if (common.json) {
    print_json({{"model", name}, {"output", o.output}, {"diameter", m.diameter}, {"l1", m.l1}, {"l2", m.l2},
                {"theta_deg", m.theta / kDeg}, {"points", m.cloud.size()}, {"enumerated_pairs", m.enumerated_pairs},
                {"pairs", m.pairs.size()}});
  } else if (!common.quiet) {
    std::printf("wrote %s: model '%s', diameter %.4g, l1 %.4g, l2 %.4g, %zu of %zu pairs kept\n", o.output.c_str(), name.c_str(),
                m.diameter, m.l1, m.l2, m.pairs.size(), m.enumerated_pairs);
  }
}

// Sensor position: --sensor, else T_scene_scanner from a scene.json next to the scene (rpk sim bin), else origin.
Eigen::Vector3f sensor_for(const DetectOptions& o) {
  if (!o.sensor.empty()) return parse_xyz(o.sensor, "--sensor");
  const auto json_path = std::filesystem::path(o.scene).parent_path() / "scene.json";
  std::ifstream f(json_path);
  if (f) {
    try {
      const auto j = nlohmann::json::parse(f);
      if (j.contains("scanner") && j["scanner"].contains("T_scene_scanner")) {
        const auto& M = j["scanner"]["T_scene_scanner"];
        return Eigen::Vector3f(M[0][3].get<float>(), M[1][3].get<float>(), M[2][3].get<float>());
      }
    } catch (const nlohmann::json::exception&) {
    }
  }
  return Eigen::Vector3f::Zero();
}

void run_detect(const DetectOptions& o, const CommonOptions& common) {
  std::vector<recognition::VectorPairModel> models;
  for (const auto& p : o.models) models.push_back(recognition::read_vector_pair_model(p));
  const PointCloud scene = io::read_point_cloud(o.scene);
  recognition::DetectSettings s;
  s.sensor_position = sensor_for(o);
  s.parallel.num_threads = common.threads;
  const auto r = recognition::detect_vector_pairs(scene, models, s);
  nlohmann::json dets = nlohmann::json::array();
  for (const auto& d : r.detections)
    dets.push_back({{"model", d.model}, {"T_scene_model", matrix_json(d.T_scene_model.matrix())}, {"score", d.score},
                    {"support", d.support}, {"votes", d.votes}, {"visibility", d.visibility}, {"icp_rmse", d.icp_rmse}});
  const nlohmann::json out{{"scene", o.scene},
                           {"sensor_position", {s.sensor_position.x(), s.sensor_position.y(), s.sensor_position.z()}},
                           {"detections", dets},
                           {"pick_order", r.pick_order},
                           {"message", r.message},
                           {"seconds", r.seconds}};
  io::write_file_atomically(o.output, [&](std::ostream& os) { os << out.dump(2) << "\n"; });
  if (!o.apply_ply.empty()) {
    PointCloud colored = remove_non_finite(scene);
    colored.colors.assign(colored.size(), Vector3f(0.5f, 0.5f, 0.5f));
    colored.labels.assign(colored.size(), 0);
    const KdTree tree = build_kd_tree(colored);
    for (std::size_t k = 0; k < r.detections.size(); ++k) {
      const auto& d = r.detections[k];
      const auto& m = models[std::size_t(d.model_index)];
      const float h = float(k) * 0.618034f;
      const Vector3f c(0.5f + 0.5f * std::cos(6.2832f * h), 0.5f + 0.5f * std::cos(6.2832f * (h + 0.333f)),
                       0.5f + 0.5f * std::cos(6.2832f * (h + 0.667f)));
      const float gate = float(0.03 * m.diameter);
      for (const auto& p : m.cloud.positions) {
        const Vector3f q = (d.T_scene_model * p.cast<double>()).cast<float>();
        for (const auto& nb : tree.radius(q, gate)) {
          colored.colors[nb.index] = c;
          colored.labels[nb.index] = int(k) + 1;
        }
      }
    }
    io::write_point_cloud(o.apply_ply, colored);
  }
  if (common.json) print_json(out);
  else if (!common.quiet) {
    std::printf("%s: %s in %.2f s\n", o.output.c_str(), r.message.c_str(), r.seconds);
    for (std::size_t k = 0; k < r.pick_order.size(); ++k) {
      const auto& d = r.detections[std::size_t(r.pick_order[k])];
      const Eigen::Vector3d t = d.T_scene_model.translation();
      std::printf("  pick %zu: %s at (%.4f, %.4f, %.4f) score %.2f visibility %.2f\n", k + 1, d.model.c_str(), t.x(), t.y(), t.z(),
                  d.score, d.visibility);
    }
  }
}

void run_eval(const EvalOptions& o, const CommonOptions& common) {
  recognition::BinEvaluationSettings s;
  s.scenes = o.scenes;
  s.first_seed = std::uint64_t(o.first_seed);
  s.part_count = o.part_count;
  s.part_types = o.types;
  s.preset = o.preset;
  s.detect.parallel.num_threads = common.threads;
  s.train.parallel.num_threads = common.threads;
  const auto r = recognition::evaluate_on_bins(s);
  const nlohmann::json out{{"scenes", o.scenes}, {"instances", r.instances}, {"found", r.found}, {"recall", r.recall()},
                           {"detections", r.detections}, {"correct_detections", r.correct_detections},
                           {"precision", r.precision()}, {"seconds_per_scene_per_model", r.seconds_per_scene_per_model()},
                           {"train_seconds", r.train_seconds}, {"per_scene", r.per_scene}};
  if (!o.output.empty()) io::write_file_atomically(o.output, [&](std::ostream& os) { os << out.dump(2) << "\n"; });
  if (common.json) print_json(out);
  else if (!common.quiet) {
    for (const auto& l : r.per_scene) std::printf("%s\n", l.c_str());
    std::printf("recall %.3f (%d/%d), precision %.3f (%d/%d), %.3f s per scene per model\n", r.recall(), r.found, r.instances,
                r.precision(), r.correct_detections, r.detections, r.seconds_per_scene_per_model());
  }
}

const RegisterCommand reg("recognize", [](CLI::App& app, CommonOptions& common) {
  auto* sub = app.add_subcommand("recognize", "Object recognition and 6-DoF pose with 3D vector pairs (train, detect, eval)");
  sub->require_subcommand(1);
  auto to = std::make_shared<TrainOptions>();
  auto* train = sub->add_subcommand("train", "Train a vector-pair model from a mesh. Example: rpk recognize train part.stl -o part.rpkm");
  train->add_option("model", to->input, "Model mesh (.ply/.stl/.obj) or cloud with outward normals")->required()->check(CLI::ExistingFile);
  train->add_option("-o,--output", to->output, "Output .rpkm model")->required();
  train->add_option("--name", to->name, "Model name (default: file stem)");
  train->add_option("--l1", to->l1, "|PQ1| in model units (default 0.45 x diameter)")->check(CLI::PositiveNumber);
  train->add_option("--l2", to->l2, "|PQ2| in model units (default 0.30 x diameter)")->check(CLI::PositiveNumber);
  train->add_option("--theta", to->theta_deg, "Angle between PQ1 and PQ2 [deg]")->check(CLI::Range(5.0, 175.0))->capture_default_str();
  train->add_option("--weight", to->weight, "w of I(v) = w Obs + (1 - w)(1 - Ph)")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  train->add_option("--viewpoints", to->viewpoints, "Observability views")->check(CLI::Range(0, 2000))->capture_default_str();
  add_common_flags(*train, common);
  train->callback([to, &common] { run_train(*to, common); });

  auto dopt = std::make_shared<DetectOptions>();
  auto* det = sub->add_subcommand("detect", "Detect trained models in a scene. Example: rpk recognize detect --model a.rpkm scene.ply -o det.json");
  det->add_option("--model", dopt->models, "Trained .rpkm model (repeatable)")->required()->expected(1)->allow_extra_args(false)->check(CLI::ExistingFile);
  det->add_option("scene", dopt->scene, "Scene point cloud")->required()->check(CLI::ExistingFile);
  det->add_option("-o,--output", dopt->output, "Detections JSON")->required();
  det->add_option("--apply-ply", dopt->apply_ply, "Write the scene coloured (and labelled) by detection");
  det->add_option("--sensor", dopt->sensor, "Sensor position x,y,z (default: scene.json next to the scene, else 0,0,0)");
  add_common_flags(*det, common);
  det->callback([dopt, &common] { run_detect(*dopt, common); });

  auto eo = std::make_shared<EvalOptions>();
  auto* ev = sub->add_subcommand("eval", "Recognition rate / precision / time on simulated bins. Example: rpk recognize eval --scenes 10");
  ev->add_option("--scenes", eo->scenes, "Number of bins (seeds first-seed ...)")->check(CLI::Range(1, 1000))->capture_default_str();
  ev->add_option("--first-seed", eo->first_seed, "First seed")->capture_default_str();
  ev->add_option("--parts", eo->part_count, "Parts per bin (0 = preset)")->check(CLI::Range(0, 100));
  ev->add_option("--types", eo->types, "Part types, comma-separated (default: whole catalogue)")->delimiter(',')->allow_extra_args(false);
  ev->add_option("--preset", eo->preset, "Bin preset")->capture_default_str();
  ev->add_option("-o,--output", eo->output, "Write the summary JSON here");
  add_common_flags(*ev, common);
  ev->callback([eo, &common] { run_eval(*eo, common); });
});

}  // namespace
}  // namespace rpk::cli
