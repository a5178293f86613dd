// Strategy switching between GRF matching and vector pairs per model (thesis seed 003, chapter 3,
// Table 3.2): both detectors on one scene, detections merged (see grf_switching.hpp).
#include <algorithm>
#include <limits>
#include <numeric>
#include "internal/bin_structure.hpp"
#include "internal/detection_selection.hpp"
#include "internal/explained_points.hpp"
#include "rpk/core/error.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/recognition/grf_switching.hpp"

namespace rpk::recognition {

DetectResult merge_detect_results(const std::vector<DetectResult>& parts, const std::vector<int>& index_offsets,
                                  const Vector3f& sensor) {
  if (parts.size() != index_offsets.size())
    throw InvalidArgument("merge_detect_results: " + std::to_string(parts.size()) + " results but " +
                          std::to_string(index_offsets.size()) + " index offsets");
  DetectResult out;
  std::string messages;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const DetectResult& r = parts[k];
    for (Detection d : r.detections) {
      d.model_index += index_offsets[k];
      out.detections.push_back(std::move(d));
    }
    out.scene_points = std::max(out.scene_points, r.scene_points);
    out.plane_points_removed = std::max(out.plane_points_removed, r.plane_points_removed);
    if (!out.floor.allFinite()) out.floor = r.floor;
    internal::add_search_counters(out, r);
    out.candidates_verified += r.candidates_verified;
    out.verification_seconds += r.verification_seconds;
    out.seconds += r.seconds;
    if (!r.detections.empty() || out.detections.empty()) messages += (messages.empty() ? "" : "; ") + r.message;
  }
  std::stable_sort(out.detections.begin(), out.detections.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
  out.pick_order.resize(out.detections.size());
  std::iota(out.pick_order.begin(), out.pick_order.end(), 0);
  auto range = [&](int i) { return (out.detections[std::size_t(i)].T_scene_model.translation().cast<float>() - sensor).norm(); };
  std::stable_sort(out.pick_order.begin(), out.pick_order.end(), [&](int a, int b) {
    const double va = out.detections[std::size_t(a)].visibility, vb = out.detections[std::size_t(b)].visibility;
    if (va != vb) return va > vb;
    return range(a) < range(b);
  });
  out.message = out.detections.empty() ? (messages.empty() ? "no detections" : messages)
                                        : std::to_string(out.detections.size()) + " detection(s)";
  return out;
}

namespace {

// Smallest and largest diameter over both lists (at least one model).
std::pair<double, double> diameter_range(const SwitchingModels& models) {
  double dmin = std::numeric_limits<double>::max(), dmax = 0.0;
  for (const auto& m : models.grf) dmin = std::min(dmin, m.diameter), dmax = std::max(dmax, m.diameter);
  for (const auto& m : models.vector_pairs) dmin = std::min(dmin, m.diameter), dmax = std::max(dmax, m.diameter);
  return {dmin, dmax};
}

// Verification scene of the joint selection: voxel grid of the smallest model's scene_voxel, normals toward
// the sensor.
PointCloud verification_cloud(const PointCloud& scene, const SwitchingModels& models, const SwitchingSettings& s) {
  VoxelDownsampleSettings vs;
  vs.voxel_size = float(s.grf.scene_voxel * diameter_range(models).first);
  vs.num_threads = s.num_threads;
  PointCloud cloud;
  cloud.positions = voxel_downsample(remove_non_finite(scene), vs).cloud.positions;
  NormalSettings ns;
  ns.k = s.grf.normal_neighbors;
  ns.viewpoint = s.sensor_position;
  ns.compute_curvature = false;
  ns.num_threads = s.num_threads;
  estimate_normals(cloud, ns);
  std::vector<std::size_t> valid;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.normals[i].allFinite()) valid.push_back(i);
  return select(cloud, valid);
}

}  // namespace

DetectResult detect_with_strategy_switching(const PointCloud& scene, const SwitchingModels& models, const SwitchingSettings& s) {
  Timer timer;
  if (models.grf.empty() && models.vector_pairs.empty()) throw InvalidArgument("detect_with_strategy_switching: no models given");
  // With both strategies, hypothesis verification runs once over the candidates of both (chapter 5), so
  // a vector-pair candidate on a plate that GRF explains better is rejected, as within one detector.
  const bool joint = !models.grf.empty() && !models.vector_pairs.empty() && s.grf.verify_hypotheses;
  std::vector<DetectResult> parts;
  std::vector<int> offsets;
  GrfDetectSettings g = s.grf;
  g.sensor_position = s.sensor_position;
  g.parallel.num_threads = s.num_threads;
  // Joint verification also does the non-maximum suppression: a detector's own NMS ranks by score x
  // support, which prefers a bracket turned end for end (its base face alone, fewer facing points) over
  // the true pose 0.34 D away, and drops the true pose before verification can compare the two.
  if (joint) {
    g.verify_hypotheses = false;
    g.nms_distance = 0.0;
  }
  if (!models.grf.empty()) {
    parts.push_back(detect_grf(scene, models.grf, g));
    offsets.push_back(0);
  }
  if (models.vector_pairs.empty()) return merge_detect_results(parts, offsets, s.sensor_position);

  DetectSettings v = s.vector_pairs;
  v.sensor_position = s.sensor_position;
  // The floor from the GRF detector's coarser grid: on the hex nut's grid sloping heaps of a full bin
  // are found as planes before the floor.
  if (!parts.empty() && !v.floor.allFinite()) v.floor = parts.front().floor;
  v.parallel.num_threads = s.num_threads;
  if (!joint) {
    parts.push_back(detect_vector_pairs(scene, models.vector_pairs, v));
    offsets.push_back(int(models.grf.size()));
    return merge_detect_results(parts, offsets, s.sensor_position);
  }
  v.verify_hypotheses = false;
  v.nms_distance = 0.0;
  const PointCloud grid = verification_cloud(scene, models, s);
  // The bin structure on the verification grid (floor: the GRF detector's when it found one) is background:
  // it sets the depth for the conflict test but is evidence for no part.
  const auto [dmin, dmax] = diameter_range(models);
  GrfDetectSettings structure_settings = s.grf;
  structure_settings.sensor_position = s.sensor_position;
  internal::BinStructureSettings bss = internal::bin_structure_settings_from(structure_settings, float(s.grf.scene_voxel * dmin), dmax);
  bss.known_floor = parts.front().floor;
  const internal::BinStructureResult bin = internal::remove_bin_structure(grid, bss);
  const bool has_structure = bin.floor_plane >= 0 && bin.removed > 0;
  const PointCloud cloud = has_structure ? select(grid, bin.keep) : grid;
  PointCloud background;
  if (has_structure) {
    std::vector<std::size_t> structure;
    for (std::size_t i = 0, k = 0; i < grid.size(); ++i) {
      if (k < bin.keep.size() && bin.keep[k] == i) ++k;
      else structure.push_back(i);
    }
    background = select(grid, structure);
  }
  std::vector<internal::SelectionModel> selection = internal::selection_models(models.grf);
  internal::SelectionSettings ss = internal::selection_settings(s.grf);
  ss.max_flush_hidden_share = s.max_flush_hidden_share;
  ss.background = &background;
  // Every part verification accepts, however hidden, counts as explaining the scene where the detectors
  // look again; only the final selection applies the report filters. Dropped early, the barely visible
  // parts let the vector pairs put hex nuts on their visible patches.
  ss.sensor_position = s.sensor_position;
  ss.floor_penetration = s.grf.floor_penetration;
  // The vector pairs look where the GRF detections that verification accepts on their own leave the scene
  // unexplained (SwitchingSettings::explained_gate). All GRF candidates still go to the joint verification.
  const PointCloud* vp_scene = &scene;
  PointCloud unexplained;
  if (s.explained_gate > 0.0 && !parts.front().detections.empty()) {
    DetectResult grf_only;
    std::vector<Detection> grf_hidden;
    ss.floor = parts.front().floor;
    internal::select_detections(cloud, parts.front().detections, selection, ss, grf_only, &grf_hidden);
    parts.front().verification_seconds += grf_only.verification_seconds;
    internal::ExplainingModels grf_models;
    grf_models.add(models.grf);
    unexplained = internal::without_explained_points(remove_non_finite(scene), internal::all_accepted(grf_only, grf_hidden), grf_models,
                                                     s.explained_gate);
    if (unexplained.size() >= 10) vp_scene = &unexplained;
  }
  parts.push_back(detect_vector_pairs(*vp_scene, models.vector_pairs, v));
  offsets.push_back(int(models.grf.size()));
  DetectResult merged = merge_detect_results(parts, offsets, s.sensor_position);
  if (merged.detections.empty()) return merged;
  // The bin floor (physically impossible poses below it are rejected): the one the GRF detector found on
  // its grid, else the vector-pair detector's (merged.floor), else one found here. On the verification grid
  // (the smallest model's voxel, 1 mm with a hex nut) a medium bin whose floor is mostly covered by flat
  // flanges (seed 32) gave the rim plane, 0.1 m up, as the floor (GRF's grid: the floor): every candidate
  // lay below it.
  const Eigen::Vector4f floor = merged.floor.allFinite() ? merged.floor : bin.floor;
  for (const auto& m : internal::selection_models(models.vector_pairs)) selection.push_back(m);
  ss.floor = floor;
  DetectResult out = merged;
  out.detections.clear();
  out.pick_order.clear();
  const DetectSettings& look = s.vector_pairs;
  std::vector<Detection> unreported;  // of the last selection
  if (!(look.second_look_gate > 0.0)) {
    internal::select_detections(cloud, std::move(merged.detections), selection, ss, out, &unreported);
  } else {
    // Second look (DetectSettings::second_look_gate): both detectors again on the scene without what the
    // jointly verified detections explain; their candidates need second_look_support x their model's points
    // supported, and one more joint verification chooses among all.
    std::vector<Detection> all = merged.detections;
    std::vector<Detection> hidden;
    internal::select_detections(cloud, std::move(merged.detections), selection, ss, out, &hidden);
    internal::ExplainingModels all_models;
    all_models.add(models.grf);
    all_models.add(models.vector_pairs);
    const std::vector<Detection> explaining = internal::all_accepted(out, hidden);
    const PointCloud rest = explaining.empty() ? PointCloud{}
                                               : internal::without_explained_points(remove_non_finite(scene), explaining, all_models,
                                                                                    look.second_look_gate);
    if (rest.size() >= 10) {
      auto add_supported = [&](const DetectResult& r, int offset) {
        internal::append_well_supported(r.detections, offset, all_models, look.second_look_support, all);
        internal::add_search_counters(out, r);
      };
      add_supported(detect_grf(rest, models.grf, g), 0);
      v.floor = floor;
      add_supported(detect_vector_pairs(rest, models.vector_pairs, v), int(models.grf.size()));
      out.detections.clear();
      out.pick_order.clear();
      const double first_verification = out.verification_seconds;
      hidden.clear();
      internal::select_detections(cloud, std::move(all), selection, ss, out, &hidden);
      out.verification_seconds += first_verification;
    }
    unreported = std::move(hidden);
  }
  if (!models.face_only.empty() && !out.detections.empty()) {
    DetectResult faces = detect_grf(scene, models.face_only, g);
    const int offset = int(selection.size());
    for (auto& d : faces.detections) d.model_index += offset;
    for (const auto& m : internal::selection_models(models.face_only)) selection.push_back(m);
    internal::veto_by_face_matches(cloud, out, unreported, std::move(faces.detections), selection, ss);
  }
  out.message = out.detections.empty() ? "no detections: no candidate passed the joint hypothesis verification"
                                       : std::to_string(out.detections.size()) + " detection(s)";
  out.seconds = timer.seconds();
  return out;
}

}  // namespace rpk::recognition
