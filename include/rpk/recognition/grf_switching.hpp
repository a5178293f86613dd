#pragma once
// Strategy switching (thesis seed 003, chapter 3, Table 3.2): each model is recognised by GRF matching
// when it is plane-like (dominant-normal rate at or above the threshold, grf_strategy.hpp) and by vector
// pairs otherwise; the two detectors run on the same scene and their detections are merged.
#include <vector>
#include "rpk/core/point_cloud.hpp"
#include "rpk/recognition/grf_detector.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/recognition/vector_pair_model.hpp"

namespace rpk::recognition {

/// Models split by strategy. In the merged result, Detection::model_index is the index in `grf` for GRF
/// detections and grf.size() + the index in `vector_pairs` for vector-pair detections.
struct SwitchingModels {
  std::vector<GrfModel> grf;
  std::vector<VectorPairModel> vector_pairs;
  /// GRF models of vector-pair parts with a large flat face (nuts). Lying on that face a part shows nothing
  /// else, which vector pairs cannot match, and another part's face may look the same (a washer's ring is a
  /// flat nut's top face). Their matches only compete in a last verification: a reported detection that loses
  /// to one of another part colliding with it is dropped. They are never reported.
  std::vector<GrfModel> face_only;
};

struct SwitchingSettings {
  GrfDetectSettings grf;
  /// The vector pairs' settings, with 15 clusters per part's worth of scene surface
  /// (DetectSettings::hypotheses_per_model_area, 5 by default). A part in a bin shows a third of its surface
  /// or less, so a part's worth is about three parts: 15 pipe elbows in a medium bin are 5.2 parts' worth, and
  /// at 5 (26 clusters) 19 of 77 visible ones in seeds 1-10 had no cluster near them (recall 0.753); at 15, 0.974.
  DetectSettings vector_pairs = [] {
    DetectSettings d;
    d.hypotheses_per_model_area = 15.0;
    return d;
  }();
  Vector3f sensor_position = Vector3f::Zero();  ///< [scene unit] copied into both detectors' settings
  int num_threads = 0;                          ///< idem (0 = all)
  /// [fraction of the diameter] With joint verification, scene points this close to the surface of a GRF
  /// detection that verification accepts on its own are left out of the vector-pair detector's scene: its
  /// reference points, votes and support then go to what is still unexplained. 0 = the whole scene.
  double explained_gate = 0.03;
  /// The joint selection's report filter (GrfDetectSettings::max_flush_hidden_share, which GRF alone keeps at
  /// 0.15). A shaft or a hex bolt lying inside a pipe elbow that was not chosen hides 0.05-0.12 of its explained
  /// pixels behind the pipe's wall, flush with its own face; true shafts, bolts and stepped shafts at most 0.033
  /// (medium bins of the whole catalogue, seeds 1-40 and 51-80). True hex nuts and pipe elbows reach 0.07-0.2
  /// (a part of the same height beside them), and the few above 0.05 go unreported.
  double max_flush_hidden_share = 0.05;
};

/// Runs detect_grf for the GRF models and detect_vector_pairs for the others (an empty list is skipped)
/// and merges: detections by score (highest first), pick order by visibility then distance to the sensor,
/// counters and times summed. With both lists and verification on, the detectors skip their own
/// verification and NMS: one joint verification (with the bin floor test) chooses among all candidates,
/// then NMS. The vector pairs' second look (DetectSettings::second_look_gate, in every scene here) then runs
/// both detectors on what the joint selection leaves unexplained and verifies all candidates once more.
/// Throws InvalidArgument when both lists are empty, else as the detectors do.
DetectResult detect_with_strategy_switching(const PointCloud& scene, const SwitchingModels& models,
                                            const SwitchingSettings& settings = {});

/// Merges per-strategy results (the detectors' own model_index values are shifted by `index_offsets`).
DetectResult merge_detect_results(const std::vector<DetectResult>& parts, const std::vector<int>& index_offsets,
                                  const Vector3f& sensor_position);

}  // namespace rpk::recognition
