#pragma once
// Recognition benchmark on rpk's simulated bins: for each seed, simulate a bin, run a detector for the
// part types present (vector pairs by default, any other through BinDetector), and match detections to
// ground truth by ADD (or ADD-S for rotationally symmetric parts) below a fraction of the model diameter.
// Per-instance records (visibility, found, error) give recognition rate against occlusion.
#include <functional>
#include <limits>
#include <string>
#include <vector>
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/recognition/vector_pair_model.hpp"
#include "rpk/sim/parts.hpp"

namespace rpk::recognition {

/// A detector under evaluation: scene cloud (scene frame), sensor position and the catalogue parts present
/// in the bin -> detections whose `model` is the part type name. Called once per scene; `seconds` of the
/// result is the time charged to the detector.
using BinDetector =
    std::function<DetectResult(const PointCloud& scene, const Vector3f& sensor_position, const std::vector<sim::PartModel>& parts)>;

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
  VectorPairTrainSettings train;    ///< used by the default (vector-pair) detector
  DetectSettings detect;            ///< idem; sensor_position is set from each scene's scanner
  BinDetector detector;             ///< empty = vector pairs trained once per part type from the catalogue mesh
};

struct InstanceRecord {
  std::uint64_t seed = 0;
  std::string type;
  int instance_id = 0;
  double visibility = 0.0;  ///< sim's fraction of the whole surface seen by the scanner
  bool found = false;       ///< a detection of this type is within the ADD / ADD-S threshold
  double error = std::numeric_limits<double>::infinity();  ///< best ADD / ADD-S over detections of the type, / diameter
};

struct DetectionRecord {
  std::uint64_t seed = 0;
  std::string type;
  double score = 0.0;
  double visibility = 0.0;  ///< the detector's estimate (Detection::visibility)
  double instance_visibility = 0.0;  ///< ground-truth visibility of the instance of its type with the lowest error
  bool correct = false;   ///< claims an instance (any visibility) within the threshold that no better-scored detection claimed
  double error = std::numeric_limits<double>::infinity();  ///< best error / diameter over instances of the type
};

struct BinEvaluationResult {
  int instances = 0;            ///< ground-truth instances with visibility > min_visibility
  int found = 0;                ///< of those, matched by a correct detection
  int detections = 0;           ///< all detections
  int correct_detections = 0;   ///< detections claiming an instance (any visibility) within the threshold, one per instance
  double recall() const { return instances ? double(found) / instances : 0.0; }
  double precision() const { return detections ? double(correct_detections) / detections : 0.0; }
  double total_detect_seconds = 0.0;   ///< over all scenes
  int model_runs = 0;                  ///< scene x part type present
  double seconds_per_scene_per_model() const { return model_runs ? total_detect_seconds / model_runs : 0.0; }
  double train_seconds = 0.0;
  std::vector<std::string> per_scene;  ///< one line per scene
  std::vector<InstanceRecord> instance_records;    ///< every ground-truth instance (all visibilities)
  std::vector<DetectionRecord> detection_records;  ///< every detection
};

/// True for parts with a rotational symmetry (continuous or discrete: the flange's bolt holes, the pipe
/// elbow's half turn), evaluated with ADD-S.
bool is_symmetric_part(const std::string& type);

BinEvaluationResult evaluate_on_bins(const BinEvaluationSettings& settings = {});

}  // namespace rpk::recognition
