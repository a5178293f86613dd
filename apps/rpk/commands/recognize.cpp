// rpk recognize train|detect|eval|strategy: 3D vector-pair recognition for bin picking (thesis seed 003,
// ch. 2), with the PPF baseline (Drost et al. 2010) selectable by --method ppf, GRF matching for
// plane-like parts (ch. 3) by --method grf and per-model strategy switching (GRF or vector pairs by the
// dominant-normal rate) by --method auto; `strategy` prints each model's rate and choice.
// train: mesh -> VectorPairTrainSettings -> train_vector_pair_model -> .rpkm (or --method ppf: train_ppf_model
// -> .rpkp); detect: .rpkm + scene -> detect_vector_pairs -> detections.json (+ coloured PLY), or with
// --method ppf: .rpkp models, or mesh / cloud models trained at detect time -> detect_ppf; eval: simulated bins -> evaluate_on_bins (PPF via BinDetector).
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "cli_arguments.hpp"
#include "command.hpp"
#include "json_output.hpp"
#include "rpk/core/error.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/io/atomic_file.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/recognition/bin_evaluation.hpp"
#include "rpk/recognition/grf_detector.hpp"
#include "rpk/recognition/grf_strategy.hpp"
#include "rpk/recognition/grf_switching.hpp"
#include "rpk/recognition/ppf_detector.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/recognition/vector_pair_model.hpp"
#include "rpk/search/kd_tree.hpp"
#include "rpk/sim/parts.hpp"

namespace rpk::cli {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct TrainOptions {
  std::string input, output, name, method = "vp";
  double l1 = 0.0, l2 = 0.0, theta_deg = 90.0, weight = 0.5;
  int viewpoints = 80;
};

// --verify / --no-verification: explicit on / off for either method; neither = the method's default
// (vector pairs: on, PPF baseline: off, as in the library settings).
struct VerificationFlags {
  bool verify = false, no_verification = false;
  double weight = -1.0;  // --verification-weight; < 0: each detector's default
  bool resolve(bool method_default) const { return verify ? true : no_verification ? false : method_default; }
  /// The verification weight w to use, given a detector's default.
  double weight_or(double method_default) const { return weight >= 0.0 ? weight : method_default; }
  double min_visibility = -1.0;  // --min-reported-visibility; < 0: each detector's default
  double min_visibility_or(double method_default) const { return min_visibility >= 0.0 ? min_visibility : method_default; }
};

struct DetectOptions {
  std::vector<std::string> models;
  std::string scene, output, apply_ply, sensor, method = "vp";
  VerificationFlags verification;
};

struct StrategyOptions {
  std::vector<std::string> models;
  double threshold = recognition::DominantNormalSettings{}.grf_threshold;
};

struct EvalOptions {
  int scenes = 10;
  int first_seed = 1;
  int part_count = 0;
  std::vector<std::string> types;
  std::string preset = "small", output, method = "vp";
  VerificationFlags verification;
};

bool has_extension(const std::string& path, const std::string& wanted) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == wanted;
}
bool has_rpkm_extension(const std::string& path) { return has_extension(path, ".rpkm"); }
bool has_rpkp_extension(const std::string& path) { return has_extension(path, ".rpkp"); }

// Model geometry needed after detection (colouring): points in the model frame and the diameter.
struct ModelGeometry {
  PointCloud cloud;
  double diameter = 0.0;
};

// `--method ppf`: the PPF model (Drost et al. 2010) of a mesh or cloud -> .rpkp.
void run_train_ppf(const TrainOptions& o, const CommonOptions& common) {
  recognition::PpfTrainSettings s;
  s.parallel.num_threads = common.threads;
  const std::string name = o.name.empty() ? std::filesystem::path(o.input).stem().string() : o.name;
  const io::FileFormatInfo info = io::describe_file(o.input);
  const recognition::PpfModel m = info.is_mesh ? recognition::train_ppf_model(io::read_mesh(o.input), name, s)
                                               : recognition::train_ppf_model(io::read_point_cloud(o.input), name, s);
  recognition::write_ppf_model(o.output, m);
  if (common.json) {
    print_json({{"model", name}, {"method", "ppf"}, {"output", o.output}, {"diameter", m.diameter}, {"points", m.cloud.size()},
                {"pairs", m.pairs()}, {"version", recognition::PpfModel::kVersion}});
  } else if (!common.quiet) {
    std::printf("wrote %s: PPF model '%s', diameter %.4g, %zu points, %zu pairs\n", o.output.c_str(), name.c_str(), m.diameter,
                m.cloud.size(), m.pairs());
  }
}

void run_train(const TrainOptions& o, const CommonOptions& common) {
  if (o.method == "ppf") return run_train_ppf(o, common);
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
// The models --method grf / auto trains for one part (strategy switching, grf_strategy.hpp): GRF for a
// plane-like part (every part under grf), vector pairs for the others and, under auto, for a plane-like solid
// of revolution too; under auto a GRF face-only model for a vector-pair part with a large flat face.
struct SwitchingRoles {
  bool grf = false, vector_pairs = false, face_only = false;
};

SwitchingRoles switching_roles(const recognition::DominantNormalResult& rate, bool all_grf) {
  SwitchingRoles r;
  r.grf = all_grf || rate.use_grf;
  r.vector_pairs = !r.grf || (!all_grf && rate.also_vector_pairs);
  r.face_only = !r.grf && rate.face_only_grf;
  return r;
}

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
  std::vector<ModelGeometry> models;
  const PointCloud scene = io::read_point_cloud(o.scene);
  const Eigen::Vector3f sensor = sensor_for(o);
  recognition::DetectResult r;
  bool verified = false;
  double weight = 0.0;  // verification weight w used
  double min_visibility = 0.0;  // min_reported_visibility used
  double train_seconds = 0.0;
  nlohmann::json strategies = nlohmann::json::array();
  if (o.method == "grf" || o.method == "auto") {
    // Meshes trained at detect time: GRF for every model (grf), or per model by the dominant-normal
    // rate (auto: plane-like -> GRF, else vector pairs; a .rpkm is a vector-pair model as it is).
    recognition::SwitchingModels sm;
    std::vector<ModelGeometry> vp_geometry;
    recognition::VectorPairTrainSettings vts;
    vts.parallel.num_threads = common.threads;
    for (const auto& p : o.models) {
      const std::string name = std::filesystem::path(p).stem().string();
      if (has_rpkp_extension(p))
        throw InvalidArgument("--model " + p + ": a .rpkp file is a trained PPF model; use --method ppf");
      if (has_rpkm_extension(p)) {
        if (o.method == "grf")
          throw InvalidArgument("--model " + p + ": a .rpkm file is a trained vector-pair model; --method grf trains from a mesh "
                                "(PLY/STL/OBJ), or use --method auto / vp");
        sm.vector_pairs.push_back(recognition::read_vector_pair_model(p));
        vp_geometry.push_back({sm.vector_pairs.back().cloud, sm.vector_pairs.back().diameter});
        strategies.push_back({{"model", name}, {"strategy", "vp"}, {"dominant_normal_rate", nullptr}});
        continue;
      }
      const io::FileFormatInfo info = io::describe_file(p);
      if (!info.is_mesh)
        throw InvalidArgument("--model " + p + ": --method " + o.method + " needs a mesh (PLY/STL/OBJ with faces): the dominant "
                              "normals and face edges come from its triangles");
      Timer t;
      const TriangleMesh mesh = io::read_mesh(p);
      const recognition::DominantNormalResult rate = recognition::dominant_normal_rate(mesh);
      const SwitchingRoles roles = switching_roles(rate, o.method == "grf");
      if (roles.grf) {
        sm.grf.push_back(recognition::train_grf_model(mesh, name));
        models.push_back({sm.grf.back().cloud, sm.grf.back().diameter});
      }
      if (roles.vector_pairs) {
        sm.vector_pairs.push_back(recognition::train_vector_pair_model(mesh, name, vts));
        vp_geometry.push_back({sm.vector_pairs.back().cloud, sm.vector_pairs.back().diameter});
      }
      if (roles.face_only) sm.face_only.push_back(recognition::train_grf_model(mesh, name));
      train_seconds += t.seconds();
      strategies.push_back({{"model", name},
                            {"strategy", roles.grf ? "grf" : "vp"},
                            {"dominant_normal_rate", rate.rate},
                            {"face_matches", roles.face_only},
                            {"also_vector_pairs", roles.grf && roles.vector_pairs}});
    }
    models.insert(models.end(), vp_geometry.begin(), vp_geometry.end());  // model_index: GRF models first, then vector pairs
    recognition::SwitchingSettings s;
    s.sensor_position = sensor;
    s.num_threads = common.threads;
    verified = s.grf.verify_hypotheses = s.vector_pairs.verify_hypotheses = o.verification.resolve(s.grf.verify_hypotheses);
    weight = s.grf.verification_weight = s.vector_pairs.verification_weight = o.verification.weight_or(s.grf.verification_weight);
    min_visibility = s.grf.min_reported_visibility = s.vector_pairs.min_reported_visibility =
        o.verification.min_visibility_or(s.grf.min_reported_visibility);
    r = recognition::detect_with_strategy_switching(scene, sm, s);
  } else if (o.method == "ppf") {
    std::vector<recognition::PpfModel> ppf;
    recognition::PpfTrainSettings ts;
    ts.parallel.num_threads = common.threads;
    for (const auto& p : o.models) {
      if (has_rpkm_extension(p))
        throw InvalidArgument("--model " + p + ": a .rpkm file is a trained vector-pair model; --method ppf reads a .rpkp (`rpk recognize "
                              "train --method ppf`) or trains from a mesh or cloud file (PLY/STL/OBJ/PCD), or use --method vp");
      if (has_rpkp_extension(p)) {  // trained by `rpk recognize train --method ppf`
        ppf.push_back(recognition::read_ppf_model(p));
        models.push_back({ppf.back().cloud, ppf.back().diameter});
        continue;
      }
      const io::FileFormatInfo info = io::describe_file(p);
      const std::string name = std::filesystem::path(p).stem().string();
      Timer t;
      ppf.push_back(info.is_mesh ? recognition::train_ppf_model(io::read_mesh(p), name, ts)
                                 : recognition::train_ppf_model(io::read_point_cloud(p), name, ts));
      train_seconds += t.seconds();
      models.push_back({ppf.back().cloud, ppf.back().diameter});
    }
    recognition::PpfDetectSettings s;
    s.sensor_position = sensor;
    verified = s.verify_hypotheses = o.verification.resolve(s.verify_hypotheses);
    weight = s.verification_weight = o.verification.weight_or(s.verification_weight);
    min_visibility = s.min_reported_visibility = o.verification.min_visibility_or(s.min_reported_visibility);
    s.parallel.num_threads = common.threads;
    r = recognition::detect_ppf(scene, ppf, s);
  } else {
    std::vector<recognition::VectorPairModel> vp;
    for (const auto& p : o.models) {
      if (has_rpkp_extension(p))
        throw InvalidArgument("--model " + p + ": a .rpkp file is a trained PPF model; use --method ppf (vp needs a .rpkm)");
      if (!has_rpkm_extension(p)) {
        bool is_geometry = false;
        try {
          io::describe_file(p);
          is_geometry = true;
        } catch (const Error&) {
        }
        if (is_geometry)
          throw InvalidArgument("--model " + p + ": --method vp needs a trained .rpkm model; run `rpk recognize train " + p +
                                " -o " + std::filesystem::path(p).stem().string() + ".rpkm` first (or use --method ppf)");
      }
      vp.push_back(recognition::read_vector_pair_model(p));
      models.push_back({vp.back().cloud, vp.back().diameter});
    }
    recognition::DetectSettings s;
    s.sensor_position = sensor;
    verified = s.verify_hypotheses = o.verification.resolve(s.verify_hypotheses);
    weight = s.verification_weight = o.verification.weight_or(s.verification_weight);
    min_visibility = s.min_reported_visibility = o.verification.min_visibility_or(s.min_reported_visibility);
    s.parallel.num_threads = common.threads;
    r = recognition::detect_vector_pairs(scene, vp, s);
  }
  nlohmann::json dets = nlohmann::json::array();
  for (const auto& d : r.detections)
    dets.push_back({{"model", d.model}, {"T_scene_model", matrix_json(d.T_scene_model.matrix())}, {"score", d.score},
                    {"support", d.support}, {"votes", d.votes}, {"visibility", d.visibility}, {"icp_rmse", d.icp_rmse},
                    {"explained_pixels", d.explained_pixels}});
  const nlohmann::json out{{"scene", o.scene},
                           {"method", o.method},
                           {"verification", verified},
                           {"verification_weight", weight},
                           {"min_reported_visibility", min_visibility},
                           {"strategies", strategies},
                           {"sensor_position", {sensor.x(), sensor.y(), sensor.z()}},
                           {"detections", dets},
                           {"pick_order", r.pick_order},
                           {"message", r.message},
                           {"train_seconds", train_seconds},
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
  bool verified = false;
  double weight = 0.0;  // verification weight w used
  double min_visibility = 0.0;  // min_reported_visibility used
  // PPF: one model per part type, trained once from the catalogue mesh (cached across scenes).
  auto callback_train_seconds = std::make_shared<double>(0.0);
  if (o.method == "ppf") {
    recognition::PpfDetectSettings ds;
    ds.parallel.num_threads = common.threads;
    verified = ds.verify_hypotheses = o.verification.resolve(ds.verify_hypotheses);
    weight = ds.verification_weight = o.verification.weight_or(ds.verification_weight);
    min_visibility = ds.min_reported_visibility = o.verification.min_visibility_or(ds.min_reported_visibility);
    recognition::PpfTrainSettings ts;
    ts.parallel.num_threads = common.threads;
    auto cache = std::make_shared<std::map<std::string, recognition::PpfModel>>();
    s.detector = [ds, ts, cache, callback_train_seconds](const PointCloud& scene, const Eigen::Vector3f& sensor,
                                                    const std::vector<sim::PartModel>& parts) {
      std::vector<recognition::PpfModel> models;
      for (const auto& pm : parts) {
        if (!cache->count(pm.name)) {
          Timer t;
          cache->emplace(pm.name, recognition::train_ppf_model(pm.mesh, pm.name, ts));
          *callback_train_seconds += t.seconds();
        }
        models.push_back(cache->at(pm.name));
      }
      recognition::PpfDetectSettings d = ds;
      d.sensor_position = sensor;
      return recognition::detect_ppf(scene, models, d);
    };
  } else if (o.method == "grf" || o.method == "auto") {
    // One model per part type, trained once from the catalogue mesh: GRF (grf), or GRF when the part is
    // plane-like and vector pairs otherwise (auto, strategy switching).
    recognition::SwitchingSettings ss;
    ss.num_threads = common.threads;
    verified = ss.grf.verify_hypotheses = ss.vector_pairs.verify_hypotheses = o.verification.resolve(ss.grf.verify_hypotheses);
    weight = ss.grf.verification_weight = ss.vector_pairs.verification_weight = o.verification.weight_or(ss.grf.verification_weight);
    min_visibility = ss.grf.min_reported_visibility = ss.vector_pairs.min_reported_visibility =
        o.verification.min_visibility_or(ss.grf.min_reported_visibility);
    ss.vector_pairs.parallel.num_threads = common.threads;
    struct CachedModel {
      SwitchingRoles roles;
      recognition::GrfModel grf_model;  // for roles.grf or roles.face_only
      recognition::VectorPairModel vp_model;
    };
    auto cache = std::make_shared<std::map<std::string, CachedModel>>();
    const bool all_grf = o.method == "grf";
    const recognition::VectorPairTrainSettings vts = s.train;
    s.detector = [ss, vts, all_grf, cache, callback_train_seconds](const PointCloud& scene, const Eigen::Vector3f& sensor,
                                                               const std::vector<sim::PartModel>& parts) {
      recognition::SwitchingModels models;
      for (const auto& pm : parts) {
        if (!cache->count(pm.name)) {
          Timer t;
          CachedModel c;
          c.roles = switching_roles(recognition::dominant_normal_rate(pm.mesh), all_grf);
          if (c.roles.grf || c.roles.face_only) c.grf_model = recognition::train_grf_model(pm.mesh, pm.name);
          if (c.roles.vector_pairs) c.vp_model = recognition::train_vector_pair_model(pm.mesh, pm.name, vts);
          cache->emplace(pm.name, std::move(c));
          *callback_train_seconds += t.seconds();
        }
        const CachedModel& c = cache->at(pm.name);
        if (c.roles.grf) models.grf.push_back(c.grf_model);
        if (c.roles.vector_pairs) models.vector_pairs.push_back(c.vp_model);
        if (c.roles.face_only) models.face_only.push_back(c.grf_model);
      }
      recognition::SwitchingSettings d = ss;
      d.sensor_position = sensor;
      return recognition::detect_with_strategy_switching(scene, models, d);
    };
  } else {
    verified = s.detect.verify_hypotheses = o.verification.resolve(s.detect.verify_hypotheses);
    weight = s.detect.verification_weight = o.verification.weight_or(s.detect.verification_weight);
    min_visibility = s.detect.min_reported_visibility = o.verification.min_visibility_or(s.detect.min_reported_visibility);
  }
  auto r = recognition::evaluate_on_bins(s);
  r.train_seconds += *callback_train_seconds;
  auto finite_or_null = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  nlohmann::json instances = nlohmann::json::array(), detections = nlohmann::json::array();
  for (const auto& ir : r.instance_records)
    instances.push_back({{"seed", ir.seed}, {"type", ir.type}, {"instance_id", ir.instance_id}, {"visibility", ir.visibility},
                         {"found", ir.found}, {"error", finite_or_null(ir.error)}});
  for (const auto& dr : r.detection_records)
    detections.push_back({{"seed", dr.seed}, {"type", dr.type}, {"score", dr.score}, {"correct", dr.correct},
                          {"error", finite_or_null(dr.error)}, {"visibility", dr.visibility},
                          {"instance_visibility", dr.instance_visibility}});
  nlohmann::json out{{"scenes", o.scenes}, {"first_seed", o.first_seed}, {"preset", o.preset}, {"types", o.types},
                     {"method", o.method}, {"verification", verified}, {"verification_weight", weight},
                     {"min_reported_visibility", min_visibility}, {"min_visibility", s.min_visibility},
                     {"add_threshold", s.add_threshold}, {"instances", r.instances}, {"found", r.found},
                     {"recall", r.recall()}, {"detections", r.detections}, {"correct_detections", r.correct_detections},
                     {"precision", r.precision()}, {"seconds_per_scene_per_model", r.seconds_per_scene_per_model()},
                     {"train_seconds", r.train_seconds}, {"per_scene", r.per_scene}};
  if (!o.output.empty()) {
    nlohmann::json full = out;
    full["instance_records"] = instances;
    full["detection_records"] = detections;
    io::write_file_atomically(o.output, [&](std::ostream& os) { os << full.dump(2) << "\n"; });
  }
  if (common.json) print_json(out);
  else if (!common.quiet) {
    for (const auto& l : r.per_scene) std::printf("%s\n", l.c_str());
    std::printf("recall %.3f (%d/%d), precision %.3f (%d/%d), %.3f s per scene per model\n", r.recall(), r.found, r.instances,
                r.precision(), r.correct_detections, r.detections, r.seconds_per_scene_per_model());
  }
}

// `rpk recognize strategy`: dominant-normal rate and GRF / vector-pair choice of each model (default: the sim catalogue).
void run_strategy(const StrategyOptions& o, const CommonOptions& common) {
  recognition::DominantNormalSettings ds;
  ds.grf_threshold = o.threshold;
  std::vector<std::pair<std::string, TriangleMesh>> meshes;
  if (o.models.empty())
    for (auto& pm : sim::builtin_parts()) meshes.emplace_back(pm.name, std::move(pm.mesh));
  for (const auto& p : o.models) meshes.emplace_back(std::filesystem::path(p).stem().string(), io::read_mesh(p));
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& [name, mesh] : meshes) {
    const auto r = recognition::dominant_normal_rate(mesh, ds);
    rows.push_back({{"model", name}, {"dominant_normal_rate", r.rate}, {"normal_clusters", r.clusters.size()},
                    {"strategy", r.use_grf ? "grf" : "vp"}, {"face_matches", r.face_only_grf},
                    {"also_vector_pairs", r.also_vector_pairs}});
    if (!common.json && !common.quiet)
      std::printf("%-14s dominant-normal rate %.3f (%zu normal clusters) -> %s%s\n", name.c_str(), r.rate, r.clusters.size(),
                  r.use_grf ? "grf" : "vp",
                  r.face_only_grf ? " (+ GRF face matches, never reported)" : r.also_vector_pairs ? " (+ vector pairs)" : "");
  }
  if (common.json)
    print_json({{"threshold", o.threshold}, {"dominant_clusters", ds.dominant_clusters}, {"cluster_angle_rad", ds.cluster_angle}, {"models", rows}});
}

void add_method_flags(CLI::App& cmd, std::string& method, VerificationFlags& v) {
  cmd.add_option("--method", method,
                 "Detector: vp (vector pairs, .rpkm models), ppf (point pair features), grf (global reference frames of "
                 "plane-like parts) or auto (grf for plane-like models, vp for the rest); ppf / grf / auto train from meshes")
      ->check(CLI::IsMember({"vp", "ppf", "grf", "auto"}))
      ->capture_default_str();
  auto* on = cmd.add_flag("--verify", v.verify, "Run hypothesis verification (default: on for vp, grf and auto, off for ppf)");
  auto* off = cmd.add_flag("--no-verification", v.no_verification, "Skip hypothesis verification (NMS only)");
  on->excludes(off);
  cmd.add_option("--verification-weight", v.weight,
                 "w of the verification cost: collisions w, scene consistency 1 - w (default: the detector's, 0.3)")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--min-reported-visibility", v.min_visibility,
                 "With verification: leave out detections showing less than this share of their model (default: the "
                 "detector's, 0.15; 0 = report all)")
      ->check(CLI::Range(0.0, 1.0));
}

const RegisterCommand reg("recognize", [](CLI::App& app, CommonOptions& common) {
  auto* sub = app.add_subcommand("recognize", "Object recognition and 6-DoF pose with 3D vector pairs or PPF (train, detect, eval)");
  sub->require_subcommand(1);
  auto to = std::make_shared<TrainOptions>();
  auto* train = sub->add_subcommand("train", "Train a vector-pair (.rpkm) or PPF (--method ppf, .rpkp) model from a mesh or cloud. "
                                             "Example: rpk recognize train part.stl -o part.rpkm");
  train->add_option("model", to->input, "Model mesh (.ply/.stl/.obj) or cloud with outward normals")->required()->check(CLI::ExistingFile);
  train->add_option("-o,--output", to->output, "Output model: .rpkm (vp) or .rpkp (ppf)")->required();
  train->add_option("--method", to->method, "Model kind: vp (vector pairs) or ppf (point pair features)")
      ->check(CLI::IsMember({"vp", "ppf"}))
      ->capture_default_str();
  train->add_option("--name", to->name, "Model name (default: file stem)");
  train->add_option("--l1", to->l1, "|PQ1| in model units (default 0.45 x diameter)")->check(CLI::PositiveNumber);
  train->add_option("--l2", to->l2, "|PQ2| in model units (default 0.30 x diameter)")->check(CLI::PositiveNumber);
  train->add_option("--theta", to->theta_deg, "Angle between PQ1 and PQ2 [deg]")->check(CLI::Range(5.0, 175.0))->capture_default_str();
  train->add_option("--weight", to->weight, "w of I(v) = w Obs + (1 - w)(1 - Ph)")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  train->add_option("--viewpoints", to->viewpoints, "Observability views")->check(CLI::Range(0, 2000))->capture_default_str();
  add_common_flags(*train, common);
  train->callback([to, &common] { run_train(*to, common); });

  auto dopt = std::make_shared<DetectOptions>();
  auto* det = sub->add_subcommand("detect", "Detect models in a scene (vp: trained .rpkm; ppf: mesh or cloud). Example: rpk recognize detect --model a.rpkm scene.ply -o det.json");
  det->add_option("--model", dopt->models, "Model (repeatable): trained .rpkm for vp; trained .rpkp, mesh or cloud (PLY/STL/OBJ/PCD) for ppf; mesh for grf; mesh or .rpkm for auto")->required()->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)->allow_extra_args(false)->check(CLI::ExistingFile);
  det->add_option("scene", dopt->scene, "Scene point cloud")->required()->check(CLI::ExistingFile);
  det->add_option("-o,--output", dopt->output, "Detections JSON")->required();
  det->add_option("--apply-ply", dopt->apply_ply, "Write the scene coloured (and labelled) by detection");
  det->add_option("--sensor", dopt->sensor, "Sensor position x,y,z (default: scene.json next to the scene, else 0,0,0)");
  add_method_flags(*det, dopt->method, dopt->verification);
  add_common_flags(*det, common);
  det->callback([dopt, &common] { run_detect(*dopt, common); });

  auto eo = std::make_shared<EvalOptions>();
  auto* ev = sub->add_subcommand("eval", "Recognition rate / precision / time on simulated bins. Example: rpk recognize eval --scenes 10");
  ev->add_option("--scenes", eo->scenes, "Number of bins (seeds first-seed ...)")->check(CLI::Range(1, 1000))->capture_default_str();
  ev->add_option("--first-seed", eo->first_seed, "First seed")->capture_default_str();
  ev->add_option("--parts", eo->part_count, "Parts per bin (0 = preset)")->check(CLI::Range(0, 100));
  ev->add_option("--types", eo->types, "Part types, comma-separated (default: whole catalogue)")->delimiter(',')->allow_extra_args(false);
  ev->add_option("--preset", eo->preset, "Bin preset")->capture_default_str();
  ev->add_option("-o,--output", eo->output, "Write the summary JSON (with per-instance and per-detection records) here");
  add_method_flags(*ev, eo->method, eo->verification);
  add_common_flags(*ev, common);
  ev->callback([eo, &common] { run_eval(*eo, common); });

  auto so = std::make_shared<StrategyOptions>();
  auto* st = sub->add_subcommand("strategy", "Dominant-normal rate and GRF / vector-pair choice per model (default: the sim parts). Example: rpk recognize strategy part.stl");
  st->add_option("model", so->models, "Model meshes (default: rpk's simulated parts catalogue)")->check(CLI::ExistingFile);
  st->add_option("--threshold", so->threshold, "Rate at or above which GRF matching is chosen")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  add_common_flags(*st, common);
  st->callback([so, &common] { run_strategy(*so, common); });
});

}  // namespace
}  // namespace rpk::cli
