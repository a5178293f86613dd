#pragma once
// Scene points explained by accepted detections: those within a gate of a detected model's surface. Under
// strategy switching the vector-pair detector runs on what the GRF detections leave, and a second look runs
// on what the first one's verified detections leave, so reference points, votes and support are not spent
// on parts already found (internal use).
#include <vector>
#include "rpk/core/point_cloud.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"

namespace rpk::recognition::internal {

/// The models detections refer to, indexed by Detection::model_index: clouds and diameters.
struct ExplainingModels {
  std::vector<const PointCloud*> clouds;
  std::vector<double> diameters;
  /// Appends models with `cloud` and `diameter` (VectorPairModel, GrfModel); they must outlive this.
  template <class Model>
  void add(const std::vector<Model>& models) {
    for (const auto& m : models) {
      clouds.push_back(&m.cloud);
      diameters.push_back(m.diameter);
    }
  }
};

/// `scene` without its points within `gate_fraction` x the model diameter of the surface (the model
/// cloud at the detection's pose) of any detection.
PointCloud without_explained_points(const PointCloud& scene, const std::vector<Detection>& detections,
                                    const ExplainingModels& models, double gate_fraction);

/// Appends to `to` the detections of `from`, model_index shifted by index_offset, that have at least
/// support_fraction x their model's points supported (a second look's candidates).
void append_well_supported(const std::vector<Detection>& from, int index_offset, const ExplainingModels& models,
                           double support_fraction, std::vector<Detection>& to);

}  // namespace rpk::recognition::internal
