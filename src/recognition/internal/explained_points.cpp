#include "explained_points.hpp"

#include "rpk/core/error.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition::internal {

PointCloud without_explained_points(const PointCloud& scene, const std::vector<Detection>& detections,
                                    const ExplainingModels& models, double gate_fraction) {
  const auto& model_clouds = models.clouds;
  const auto& diameters = models.diameters;
  std::vector<char> explained(scene.size(), 0);
  for (const auto& d : detections) {
    const std::size_t mi = std::size_t(d.model_index);
    if (d.model_index < 0 || mi >= model_clouds.size() || mi >= diameters.size() || !model_clouds[mi])
      throw InvalidArgument("without_explained_points: detection model_index " + std::to_string(d.model_index) + " out of range");
    const PointCloud& m = *model_clouds[mi];
    if (m.empty()) continue;
    std::vector<Vector3f> posed(m.size());
    const Eigen::Matrix3f R = d.T_scene_model.linear().cast<float>();
    const Vector3f t = d.T_scene_model.translation().cast<float>();
    Vector3f c = Vector3f::Zero();
    for (std::size_t k = 0; k < m.size(); ++k) c += posed[k] = R * m.positions[k] + t;
    c /= float(m.size());
    float reach = 0.0f;
    for (const auto& p : posed) reach = std::max(reach, (p - c).norm());
    const float gate = float(gate_fraction * diameters[mi]);
    reach += gate;
    const KdTree tree(std::move(posed), KdTreeSettings{16, 1});
    Neighbor nb;
    for (std::size_t i = 0; i < scene.size(); ++i) {
      if (explained[i] || (scene.positions[i] - c).squaredNorm() > reach * reach) continue;
      if (tree.nearest(scene.positions[i], nb) && nb.squared_distance <= gate * gate) explained[i] = 1;
    }
  }
  std::vector<std::size_t> keep;
  keep.reserve(scene.size());
  for (std::size_t i = 0; i < scene.size(); ++i)
    if (!explained[i]) keep.push_back(i);
  return select(scene, keep);
}

void append_well_supported(const std::vector<Detection>& from, int index_offset, const ExplainingModels& models,
                           double support_fraction, std::vector<Detection>& to) {
  for (Detection d : from) {
    d.model_index += index_offset;
    const std::size_t mi = std::size_t(d.model_index);
    if (d.model_index < 0 || mi >= models.clouds.size() || !models.clouds[mi])
      throw InvalidArgument("append_well_supported: detection model_index " + std::to_string(d.model_index) + " out of range");
    if (double(d.support) >= support_fraction * double(models.clouds[mi]->size())) to.push_back(std::move(d));
  }
}

}  // namespace rpk::recognition::internal
