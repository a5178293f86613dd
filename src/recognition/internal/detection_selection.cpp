// Floor test, hypothesis verification, non-maximum suppression and pick list shared by detect_vector_pairs,
// detect_ppf and detect_grf (see detection_selection.hpp).
#include "detection_selection.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "rpk/recognition/hypothesis_verification.hpp"

namespace rpk::recognition::internal {

std::vector<int> without_colliding(const std::vector<Detection>& candidates, const std::vector<int>& accepted,
                                   const std::vector<std::pair<int, int>>& colliding) {
  std::vector<int> order = accepted;
  auto rank = [&](int i) { return candidates[std::size_t(i)].score * candidates[std::size_t(i)].support; };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return rank(a) > rank(b); });
  std::vector<std::vector<int>> hits(candidates.size());
  for (const auto& [a, b] : colliding) {
    hits[std::size_t(a)].push_back(b);
    hits[std::size_t(b)].push_back(a);
  }
  std::vector<char> kept(candidates.size(), 0);
  for (int i : order) {
    bool hit = false;
    for (int j : hits[std::size_t(i)]) hit = hit || kept[std::size_t(j)];
    kept[std::size_t(i)] = !hit;
  }
  std::vector<int> out;
  for (int i : accepted)
    if (kept[std::size_t(i)]) out.push_back(i);
  return out;
}

namespace {

void drop_below_floor(std::vector<Detection>& candidates, const std::vector<SelectionModel>& models, const SelectionSettings& s) {
  if (s.floor.allFinite())
    std::erase_if(candidates, [&](const Detection& d) {
      const SelectionModel& m = models[std::size_t(d.model_index)];
      return depth_below_plane(*m.cloud, d.T_scene_model, s.floor) > s.floor_penetration * m.diameter;
    });
}

HypothesisVerificationResult verify(const PointCloud& scene, const std::vector<Detection>& candidates,
                                    const std::vector<SelectionModel>& models, const SelectionSettings& s) {
  std::vector<PointCloud> clouds;
  for (const auto& m : models) clouds.push_back(*m.cloud);
  HypothesisVerificationSettings hv;
  hv.sensor_position = s.sensor_position;
  hv.weight = s.verification_weight;
  hv.seed = s.seed;
  hv.floor = s.floor;
  hv.floor_penetration = s.floor_penetration;
  hv.background = s.background;
  return verify_hypotheses(scene, candidates, clouds, hv);
}

}  // namespace

void select_detections(const PointCloud& scene, std::vector<Detection> candidates, const std::vector<SelectionModel>& models,
                       const SelectionSettings& s, DetectResult& result, std::vector<Detection>* unreported) {
  // Physically impossible poses first, so they neither win the NMS below nor enter verification.
  drop_below_floor(candidates, models, s);
  if (s.verify_hypotheses && !candidates.empty()) {
    const HypothesisVerificationResult v = verify(scene, candidates, models, s);
    std::vector<Detection> kept;
    const std::vector<int> accepted = without_colliding(candidates, v.accepted, v.colliding);
    for (int i : accepted) {
      Detection d = candidates[std::size_t(i)];
      d.explained_pixels = v.explained_pixels[std::size_t(i)];
      d.visibility = v.visibility[std::size_t(i)];
      // Not reported, after the collision rule (where they still rank): barely visible parts, and parts
      // whose hidden side lies behind a surface flush with their visible face.
      const bool reported = d.visibility >= s.min_reported_visibility &&
                            double(v.flush_hidden_pixels[std::size_t(i)]) <= s.max_flush_hidden_share * double(d.explained_pixels);
      if (reported) kept.push_back(d);
      else if (unreported) unreported->push_back(d);
    }
    result.candidates_verified = candidates.size();
    result.verification_seconds = v.seconds;
    candidates = std::move(kept);
  }
  // NMS, without verification only: best score x support first; drop candidates centred near an accepted
  // one. After verification, which weighs overlapping candidates by their shared pixels and collisions (and
  // keeps the better of two colliding ones), it dropped true parts lying on each other: 12 of 42 misses in
  // 60 bins of 30 parts.
  std::stable_sort(candidates.begin(), candidates.end(), [](const Detection& a, const Detection& b) {
    const double qa = a.score * a.support, qb = b.score * b.support;
    return qa != qb ? qa > qb : a.support > b.support;
  });
  auto centre = [&](const Detection& d) {
    return Eigen::Vector3d(d.T_scene_model * models[std::size_t(d.model_index)].centroid.cast<double>());
  };
  result.detections.clear();
  for (const auto& c : candidates) {
    const double dc = models[std::size_t(c.model_index)].diameter;
    bool dup = false;
    for (const auto& a : result.detections) {
      const double da = models[std::size_t(a.model_index)].diameter;
      if (!s.verify_hypotheses && (centre(c) - centre(a)).norm() < s.nms_distance * std::min(dc, da)) {
        dup = true;
        break;
      }
    }
    if (!dup) result.detections.push_back(c);
  }
  // Pick list: most exposed first (visibility), then nearer the sensor.
  result.pick_order.resize(result.detections.size());
  std::iota(result.pick_order.begin(), result.pick_order.end(), 0);
  const Eigen::Vector3d sensor = s.sensor_position.cast<double>();
  std::stable_sort(result.pick_order.begin(), result.pick_order.end(), [&](int a, int b) {
    const auto& da = result.detections[std::size_t(a)];
    const auto& db = result.detections[std::size_t(b)];
    if (std::abs(da.visibility - db.visibility) > 0.05) return da.visibility > db.visibility;
    return (centre(da) - sensor).norm() < (centre(db) - sensor).norm();
  });
}

void veto_by_face_matches(const PointCloud& scene, DetectResult& result, const std::vector<Detection>& unreported,
                          std::vector<Detection> face_candidates, const std::vector<SelectionModel>& models,
                          const SelectionSettings& s) {
  drop_below_floor(face_candidates, models, s);
  if (face_candidates.empty() || result.detections.empty()) return;
  std::vector<Detection> all = result.detections;
  const std::size_t reported = all.size();
  all.insert(all.end(), unreported.begin(), unreported.end());
  const std::size_t known = all.size();
  all.insert(all.end(), face_candidates.begin(), face_candidates.end());
  const HypothesisVerificationResult v = verify(scene, all, models, s);
  result.verification_seconds += v.seconds;
  std::vector<char> accepted(all.size(), 0), dropped(reported, 0);
  for (int i : v.accepted) accepted[std::size_t(i)] = 1;
  for (const auto& [a, b] : v.colliding)  // a < b: a reported detection against a face candidate
    if (std::size_t(a) < reported && std::size_t(b) >= known && !accepted[std::size_t(a)] && accepted[std::size_t(b)] &&
        all[std::size_t(a)].model != all[std::size_t(b)].model)
      dropped[std::size_t(a)] = 1;
  std::vector<int> renumbered(reported, -1);
  std::vector<Detection> kept;
  for (std::size_t i = 0; i < reported; ++i)
    if (!dropped[i]) {
      renumbered[i] = int(kept.size());
      kept.push_back(result.detections[i]);
    }
  std::vector<int> order;
  for (int i : result.pick_order)
    if (renumbered[std::size_t(i)] >= 0) order.push_back(renumbered[std::size_t(i)]);
  result.detections = std::move(kept);
  result.pick_order = std::move(order);
}

std::vector<Detection> all_accepted(const DetectResult& result, const std::vector<Detection>& unreported) {
  std::vector<Detection> out = result.detections;
  out.insert(out.end(), unreported.begin(), unreported.end());
  return out;
}

void set_result_message(DetectResult& result, const char* no_match, const char* no_support) {
  if (result.detections.empty()) result.message = std::string("no detections: ") + (result.matches == 0 ? no_match : no_support);
  else result.message = std::to_string(result.detections.size()) + " detections";
}

void add_search_counters(DetectResult& into, const DetectResult& from) {
  into.reference_points += from.reference_points;
  into.triplets += from.triplets;
  into.matches += from.matches;
  into.preparation_seconds += from.preparation_seconds;
  into.matching_seconds += from.matching_seconds;
  into.clustering_seconds += from.clustering_seconds;
  into.refinement_seconds += from.refinement_seconds;
}

}  // namespace rpk::recognition::internal
