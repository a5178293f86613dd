#pragma once
// Final selection of detections shared by the vector-pair detector and the PPF baseline: candidates
// reaching below the bin floor dropped (when the floor is known), optional hypothesis verification (thesis
// seed 003, chapter 5) over all models' candidates, non-maximum suppression by centre distance, and the
// pick list (most exposed first, then nearer the sensor).
#include <limits>
#include <vector>
#include "rpk/core/point_cloud.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"

namespace rpk::recognition::internal {

/// What selection needs of each model (indexed by Detection::model_index).
struct SelectionModel {
  const PointCloud* cloud = nullptr;     ///< model points with outward normals (verification)
  Vector3f centroid = Vector3f::Zero();  ///< [model unit]
  double diameter = 0.0;
};

struct SelectionSettings {
  bool verify_hypotheses = true;
  double verification_weight = 0.3;
  std::uint64_t seed = 1;
  Vector3f sensor_position = Vector3f::Zero();
  double nms_distance = 0.4;  ///< [fraction of the smaller diameter] without verification only
  double min_reported_visibility = 0.0;  ///< verified detections showing less of their model are not reported
  /// verified detections with more flush-hidden pixels (HypothesisVerificationResult) than this share of
  /// their explained pixels are not reported; infinity = no test
  double max_flush_hidden_share = std::numeric_limits<double>::infinity();
  /// Bin floor (n, d), n toward the parts (BinStructureResult::floor); NaN = unknown: no floor test
  Eigen::Vector4f floor = Eigen::Vector4f::Constant(std::numeric_limits<float>::quiet_NaN());
  double floor_penetration = 0.1;  ///< [fraction of the model diameter] candidates deeper below the floor are dropped
  const PointCloud* background = nullptr;  ///< bin structure left out of the scene (HypothesisVerificationSettings)
};

/// Of the accepted candidates (indices, ascending), those that collide with no better-ranked accepted one
/// (score x support). Verification weighs a collision against the pixels each part explains, and can keep
/// both; two parts cannot fill one space. Held-out medium bins, vector pairs alone: wrong flange poses
/// beside true ones and duplicates went (precision 0.941 -> 0.962). It also drops a second pose of one part
/// (a flange slid 8-17 mm in its plane by point-to-plane ICP, an L-bracket with its legs swapped).
std::vector<int> without_colliding(const std::vector<Detection>& candidates, const std::vector<int>& accepted,
                                   const std::vector<std::pair<int, int>>& colliding);

/// Fills result.detections, result.pick_order and (when verifying) candidates_verified and
/// verification_seconds. `scene` has normals toward the sensor. Accepted detections that the report filters
/// (min_reported_visibility, max_flush_hidden_share) leave out go to `unreported` when given: where a
/// detector looks again, every accepted part, however hidden, explains the scene.
void select_detections(const PointCloud& scene, std::vector<Detection> candidates, const std::vector<SelectionModel>& models,
                       const SelectionSettings& settings, DetectResult& result, std::vector<Detection>* unreported = nullptr);

/// Face-only matches (SwitchingModels::face_only) against the selection in `result`: one more verification
/// of every accepted detection (reported, then `unreported`) and `face_candidates` (model_index into
/// `models`). A reported detection that it rejects while it accepts a colliding face candidate of another
/// part is dropped from result.detections and the pick list; face candidates are never reported.
void veto_by_face_matches(const PointCloud& scene, DetectResult& result, const std::vector<Detection>& unreported,
                          std::vector<Detection> face_candidates, const std::vector<SelectionModel>& models,
                          const SelectionSettings& settings);

/// result.detections followed by `unreported`: every detection verification accepted.
std::vector<Detection> all_accepted(const DetectResult& result, const std::vector<Detection>& unreported);

/// result.message once selection is done: the detection count, or why there is none (`no_match` when no
/// scene feature matched any model, `no_support` when no hypothesis passed the score).
void set_result_message(DetectResult& result, const char* no_match, const char* no_support);

/// Adds the search counters of `from` (reference points, triplets, matches and the stage times before
/// verification) to `into`: one scene searched in several runs (strategies, second looks).
void add_search_counters(DetectResult& into, const DetectResult& from);

/// SelectionModel of each model (VectorPairModel, PpfModel: cloud, centroid, diameter); `models` must outlive the result.
template <class Model>
std::vector<SelectionModel> selection_models(const std::vector<Model>& models) {
  std::vector<SelectionModel> out;
  for (const auto& m : models) out.push_back({&m.cloud, m.centroid, m.diameter});
  return out;
}

/// SelectionSettings from a detector's settings (DetectSettings, PpfDetectSettings: same field names).
template <class DetectorSettings>
SelectionSettings selection_settings(const DetectorSettings& s) {
  SelectionSettings out;
  out.verify_hypotheses = s.verify_hypotheses;
  out.verification_weight = s.verification_weight;
  out.seed = s.seed;
  out.sensor_position = s.sensor_position;
  out.nms_distance = s.nms_distance;
  out.min_reported_visibility = s.min_reported_visibility;
  out.max_flush_hidden_share = s.max_flush_hidden_share;
  return out;
}

}  // namespace rpk::recognition::internal
