// Pose errors for recognition benchmarks: ADD (mean distance of corresponding model points under the two
// poses) and ADD-S (mean distance to the nearest model point, for symmetric parts); Hinterstoisser et al.
// 2012, "Model based training, detection and pose estimation of texture-less 3D objects".
#include "rpk/core/error.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition {

double add_error(const PointCloud& model, const Isometry3d& T_est, const Isometry3d& T_gt) {
  if (model.empty()) throw InvalidArgument("add_error: empty model");
  double sum = 0.0;
  for (const auto& p : model.positions) sum += (T_est * p.cast<double>() - T_gt * p.cast<double>()).norm();
  return sum / double(model.size());
}

double adds_error(const PointCloud& model, const Isometry3d& T_est, const Isometry3d& T_gt) {
  if (model.empty()) throw InvalidArgument("adds_error: empty model");
  std::vector<Vector3f> gt;
  gt.reserve(model.size());
  for (const auto& p : model.positions) gt.push_back((T_gt * p.cast<double>()).cast<float>());
  const KdTree tree(std::move(gt));
  double sum = 0.0;
  for (const auto& p : model.positions) {
    Neighbor nb;
    tree.nearest((T_est * p.cast<double>()).cast<float>(), nb);
    sum += std::sqrt(double(nb.squared_distance));
  }
  return sum / double(model.size());
}

}  // namespace rpk::recognition
