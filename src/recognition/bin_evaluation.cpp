// Recognition benchmark on simulated bins (thesis seed 003, chapter 2 experiments): recognition rate by
// ADD / ADD-S < 10 % of the diameter (Hinterstoisser et al. 2012) over instances with visibility > 50 % of
// what one view can show, precision over detections, detection time per scene per model, and per-instance
// records for recognition rate against occlusion. The detector is a callback (vector pairs by default).
#include <algorithm>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>
#include "rpk/core/error.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/recognition/bin_evaluation.hpp"
#include "rpk/sim/bin_scene.hpp"
#include "rpk/sim/mesh_tools.hpp"

namespace rpk::recognition {

bool is_symmetric_part(const std::string& type) {
  // The pipe elbow: half a turn about the bisector of its bend swaps its two open ends
  // (PoseError.PipeElbowHalfTurnIsASymmetry).
  static const std::set<std::string> sym{"hex_nut", "thin_nut", "washer", "shaft", "stepped_shaft", "hex_bolt", "flange", "pipe_elbow"};
  return sym.count(type) > 0;
}

namespace {

struct EvalModel {
  PointCloud points;  // surface samples of the catalogue mesh (model frame)
  double diameter = 0.0;
};

// Default detector: vector-pair models trained once per part type, cached across scenes.
BinDetector vector_pair_detector(const BinEvaluationSettings& s, double* train_seconds) {
  auto cache = std::make_shared<std::map<std::string, VectorPairModel>>();
  return [s, cache, train_seconds](const PointCloud& scene, const Vector3f& sensor, const std::vector<sim::PartModel>& parts) {
    std::vector<VectorPairModel> models;
    for (const auto& pm : parts) {
      if (!cache->count(pm.name)) {
        Timer t;
        cache->emplace(pm.name, train_vector_pair_model(pm.mesh, pm.name, s.train));
        *train_seconds += t.seconds();
      }
      models.push_back(cache->at(pm.name));
    }
    DetectSettings ds = s.detect;
    ds.sensor_position = sensor;
    return detect_vector_pairs(scene, models, ds);
  };
}

}  // namespace

BinEvaluationResult evaluate_on_bins(const BinEvaluationSettings& s) {
  if (s.scenes < 1) throw InvalidArgument("evaluate_on_bins: scenes must be >= 1");
  BinEvaluationResult out;
  const BinDetector detector = s.detector ? s.detector : vector_pair_detector(s, &out.train_seconds);
  std::map<std::string, EvalModel> eval_models;
  for (int k = 0; k < s.scenes; ++k) {
    sim::BinSettings bs = sim::bin_preset(s.preset);
    if (!s.part_types.empty()) bs.part_types = s.part_types;
    if (s.part_count > 0) bs.part_count = s.part_count;
    bs.seed = s.first_seed + std::uint64_t(k);
    bs.parallel = s.detect.parallel;
    const sim::BinScene scene = sim::simulate_bin(bs);
    for (const auto& pm : scene.models)
      if (!eval_models.count(pm.name)) {
        EvalModel em;
        em.points = sim::sample_surface(pm.mesh, 1000, 7);
        em.diameter = bounding_box(em.points).diagonal();
        eval_models.emplace(pm.name, std::move(em));
      }
    const Vector3f sensor = scene.T_scene_scanner.translation().cast<float>();
    const DetectResult r = detector(scene.scan.cloud, sensor, scene.models);
    out.total_detect_seconds += r.seconds;
    out.model_runs += int(scene.models.size());
    // Match detections to instances.
    const std::size_t first_instance = out.instance_records.size();
    for (const auto& part : scene.parts) {
      InstanceRecord ir;
      ir.seed = bs.seed;
      ir.type = part.type;
      ir.instance_id = part.instance_id;
      ir.visibility = part.visibility;
      out.instance_records.push_back(ir);
    }
    // Each instance is claimed by at most one detection, the best-scored first (as in the PPF and
    // BOP evaluations): a second detection of a part already claimed is a false positive.
    std::vector<std::size_t> by_score(r.detections.size());
    std::iota(by_score.begin(), by_score.end(), std::size_t(0));
    std::stable_sort(by_score.begin(), by_score.end(),
                     [&](std::size_t a, std::size_t b) { return r.detections[a].score > r.detections[b].score; });
    std::vector<DetectionRecord> records(r.detections.size());
    std::vector<char> claimed(scene.parts.size(), 0);
    int correct = 0;
    for (std::size_t k : by_score) {
      const Detection& d = r.detections[k];
      DetectionRecord& dr = records[k];
      dr.seed = bs.seed;
      dr.type = d.model;
      dr.score = d.score;
      dr.visibility = d.visibility;
      const auto em = eval_models.find(d.model);
      if (em == eval_models.end()) continue;
      std::size_t claim = scene.parts.size();
      double claim_error = s.add_threshold;
      for (std::size_t i = 0; i < scene.parts.size(); ++i) {
        const auto& part = scene.parts[i];
        if (part.type != d.model) continue;
        const double err = (is_symmetric_part(part.type) ? adds_error(em->second.points, d.T_scene_model, part.T_scene_model)
                                                         : add_error(em->second.points, d.T_scene_model, part.T_scene_model)) /
                           em->second.diameter;
        auto& ir = out.instance_records[first_instance + i];
        ir.error = std::min(ir.error, err);
        if (err < dr.error) {
          dr.error = err;
          dr.instance_visibility = part.visibility;
        }
        if (err < claim_error && !claimed[i]) {
          claim = i;
          claim_error = err;
        }
      }
      if (claim == scene.parts.size()) continue;
      claimed[claim] = 1;
      out.instance_records[first_instance + claim].found = true;
      dr.correct = true;
      ++correct;
    }
    for (auto& dr : records) out.detection_records.push_back(std::move(dr));
    int inst = 0, hit = 0;
    for (std::size_t i = first_instance; i < out.instance_records.size(); ++i)
      if (out.instance_records[i].visibility > s.min_visibility) {
        ++inst;
        hit += out.instance_records[i].found;
      }
    out.instances += inst;
    out.found += hit;
    out.detections += int(r.detections.size());
    out.correct_detections += correct;
    std::ostringstream line;
    line << "seed " << bs.seed << ": " << hit << "/" << inst << " visible instances found, " << correct << "/"
         << r.detections.size() << " detections correct, " << r.seconds << " s for " << scene.models.size() << " models";
    out.per_scene.push_back(line.str());
  }
  return out;
}

}  // namespace rpk::recognition
