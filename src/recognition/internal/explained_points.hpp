#pragma once
// Scene points explained by accepted detections: those within a gate of a detected model's surface. Under
// strategy switching the vector-pair detector runs on what the GRF detections leave, so its reference
// points, votes and support are not spent on parts already found (internal use).
#include <vector>
#include "rpk/core/point_cloud.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"

namespace rpk::recognition::internal {

/// `scene` without its points within `gate_fraction` x the model diameter of the surface (the model
/// cloud at the detection's pose) of any detection; `model_clouds` and `diameters` are indexed by
/// Detection::model_index.
PointCloud without_explained_points(const PointCloud& scene, const std::vector<Detection>& detections,
                                    const std::vector<const PointCloud*>& model_clouds, const std::vector<double>& diameters,
                                    double gate_fraction);

}  // namespace rpk::recognition::internal
