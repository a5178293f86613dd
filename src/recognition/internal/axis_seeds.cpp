// Axis lines of candidates and hypotheses placed on them (see axis_seeds.hpp).
#include "axis_seeds.hpp"
#include <algorithm>
#include <cmath>
#include <numeric>

namespace rpk::recognition::internal {

std::vector<AxisLine> candidate_axis_lines(const std::vector<Detection>& candidates,
                                           const std::vector<const SymmetryAxis*>& model_axes, const AxisLineSettings& s) {
  std::vector<AxisLine> all;
  for (const auto& d : candidates) {
    if (d.model_index < 0 || std::size_t(d.model_index) >= model_axes.size() || !model_axes[std::size_t(d.model_index)]) continue;
    const SymmetryAxis& a = *model_axes[std::size_t(d.model_index)];
    all.push_back({d.T_scene_model * a.point, (d.T_scene_model.linear() * a.direction).normalized(), d.score});
  }
  std::vector<std::size_t> order(all.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return all[i].score > all[j].score; });
  const double cos_max = std::cos(s.max_angle);
  std::vector<AxisLine> kept;
  for (std::size_t i : order) {
    const AxisLine& l = all[i];
    const bool same = std::any_of(kept.begin(), kept.end(), [&](const AxisLine& k) {
      if (std::abs(k.direction.dot(l.direction)) < cos_max) return false;
      const Eigen::Vector3d d = l.point - k.point;
      const double along = d.dot(k.direction);
      return (d - along * k.direction).norm() <= s.max_distance && std::abs(along) <= s.max_along;
    });
    if (!same) kept.push_back(l);
  }
  return kept;
}

std::vector<Hypothesis> axis_seed_hypotheses(const PointCloud& points, const SymmetryAxis& axis, double reach,
                                             const std::vector<AxisLine>& lines, const ScoringScene& scene,
                                             const SupportSettings& support) {
  std::vector<Hypothesis> out;
  const Eigen::Vector3d a = axis.direction.normalized();
  for (const auto& l : lines)
    for (double sign : {1.0, -1.0}) {
      // Any turn taking the model's axis onto the line will do: the model is the same about it.
      Isometry3d T = Isometry3d::Identity();
      T.linear() = Eigen::Quaterniond::FromTwoVectors(a, sign * l.direction).toRotationMatrix();
      T.translation() = l.point - T.linear() * axis.point;
      out.push_back({slid_along_axis(points, T, a, reach, scene, support), 0});
    }
  return out;
}

}  // namespace rpk::recognition::internal
