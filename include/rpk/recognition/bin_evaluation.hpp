#pragma once
// Recognition benchmark on rpk's simulated bins: for each seed, simulate a bin, detect every part type
// present with vector-pair models trained from the catalogue meshes, and match detections to ground
// truth by ADD (or ADD-S for rotationally symmetric parts) below a fraction of the model diameter.
#include <string>
#include <vector>
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/recognition/vector_pair_model.hpp"

namespace rpk::recognition {

struct BinEvaluationSettings {
  std::string preset = "small";     ///< sim bin preset
  std::vector<std::string> part_types;  ///< empty = preset / catalogue default
  int part_count = 0;               ///< 0 = preset's count
  int scenes = 10;
  std::uint64_t first_seed = 1;
  double add_threshold = 0.1;       ///< fraction of the diameter
  /// Instances counted in recall. sim's visibility is the fraction of the WHOLE surface the scanner sees
  /// (at most ~0.5 from one side), so 0.25 here is "more than half of what a single view can show".
  double min_visibility = 0.25;
  VectorPairTrainSettings train;
  DetectSettings detect;            ///< sensor_position is set from each scene's scanner
};

struct BinEvaluationResult {
  int instances = 0;            ///< ground-truth instances with visibility > min_visibility
  int found = 0;                ///< of those, matched by a correct detection
  int detections = 0;           ///< all detections
  int correct_detections = 0;   ///< detections matching some instance (any visibility) within the threshold
  double recall() const { return instances ? double(found) / instances : 0.0; }
  double precision() const { return detections ? double(correct_detections) / detections : 0.0; }
  double total_detect_seconds = 0.0;   ///< over all scenes
  int model_runs = 0;                  ///< scene x model detections run
  double seconds_per_scene_per_model() const { return model_runs ? total_detect_seconds / model_runs : 0.0; }
  double train_seconds = 0.0;
  std::vector<std::string> per_scene;  ///< one line per scene
};

/// True for parts whose shape is (nearly) rotationally symmetric, evaluated with ADD-S.
bool is_symmetric_part(const std::string& type);

BinEvaluationResult evaluate_on_bins(const BinEvaluationSettings& settings = {});

}  // namespace rpk::recognition
