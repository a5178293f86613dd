// Recognition benchmark on simulated bins (thesis seed 003, chapter 2 experiments): recognition rate by
// ADD / ADD-S < 10 % of the diameter over instances with visibility > 50 %, precision over detections,
// and detection time per scene per model.
#include <map>
#include <set>
#include <sstream>
#include "rpk/core/error.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/recognition/bin_evaluation.hpp"
#include "rpk/sim/bin_scene.hpp"

namespace rpk::recognition {

bool is_symmetric_part(const std::string& type) {
  static const std::set<std::string> sym{"hex_nut", "thin_nut", "washer", "shaft", "stepped_shaft", "hex_bolt", "flange"};
  return sym.count(type) > 0;
}

BinEvaluationResult evaluate_on_bins(const BinEvaluationSettings& s) {
  if (s.scenes < 1) throw InvalidArgument("evaluate_on_bins: scenes must be >= 1");
  BinEvaluationResult out;
  std::map<std::string, VectorPairModel> trained;
  for (int k = 0; k < s.scenes; ++k) {
    sim::BinSettings bs = sim::bin_preset(s.preset);
    if (!s.part_types.empty()) bs.part_types = s.part_types;
    if (s.part_count > 0) bs.part_count = s.part_count;
    bs.seed = s.first_seed + std::uint64_t(k);
    bs.parallel = s.detect.parallel;
    const sim::BinScene scene = sim::simulate_bin(bs);
    std::vector<VectorPairModel> models;
    for (const auto& pm : scene.models) {
      if (!trained.count(pm.name)) {
        Timer t;
        trained.emplace(pm.name, train_vector_pair_model(pm.mesh, pm.name, s.train));
        out.train_seconds += t.seconds();
      }
      models.push_back(trained.at(pm.name));
    }
    DetectSettings ds = s.detect;
    ds.sensor_position = scene.T_scene_scanner.translation().cast<float>();
    const DetectResult r = detect_vector_pairs(scene.scan.cloud, models, ds);
    out.total_detect_seconds += r.seconds;
    out.model_runs += int(models.size());
    // Match detections to instances.
    std::vector<char> found(scene.parts.size(), 0);
    int correct = 0;
    for (const auto& d : r.detections) {
      const VectorPairModel& m = models[std::size_t(d.model_index)];
      bool ok = false;
      for (std::size_t i = 0; i < scene.parts.size(); ++i) {
        const auto& part = scene.parts[i];
        if (part.type != m.name) continue;
        const double err = is_symmetric_part(part.type) ? adds_error(m.cloud, d.T_scene_model, part.T_scene_model)
                                                        : add_error(m.cloud, d.T_scene_model, part.T_scene_model);
        if (err < s.add_threshold * m.diameter) {
          ok = true;
          found[i] = 1;
        }
      }
      correct += ok;
    }
    int inst = 0, hit = 0;
    for (std::size_t i = 0; i < scene.parts.size(); ++i)
      if (scene.parts[i].visibility > s.min_visibility) {
        ++inst;
        hit += found[i];
      }
    out.instances += inst;
    out.found += hit;
    out.detections += int(r.detections.size());
    out.correct_detections += correct;
    std::ostringstream line;
    line << "seed " << bs.seed << ": " << hit << "/" << inst << " visible instances found, " << correct << "/"
         << r.detections.size() << " detections correct, " << r.seconds << " s for " << models.size() << " models";
    out.per_scene.push_back(line.str());
  }
  return out;
}

}  // namespace rpk::recognition
