#pragma once
// Hypotheses of solids of revolution placed on the axes of other candidates. A stepped shaft whose third
// step is hidden or sparsely seen gets few vector-pair matches of its own, and those few lie a step off or
// end for end; but the shaft (its first two steps) or another pose of itself is matched on it, and on that
// axis only the offset along it and the direction are left to find.
#include <vector>
#include "hypothesis_refinement.hpp"
#include "rotation_symmetry.hpp"

namespace rpk::recognition::internal {

/// A line in the scene, and the score of the candidate it came from.
struct AxisLine {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  ///< unit
  double score = 0.0;
};

struct AxisLineSettings {
  double max_angle = 0.09;     ///< [rad] lines closer in direction than this ...
  double max_distance = 0.0;   ///< [scene unit] ... and one's point than this from the other line ...
  double max_along = 0.0;      ///< [scene unit] ... and than this from the other's point along it are one line
};

/// The scene axes of the candidates whose model has an axis of revolution (`model_axes[model_index]`, model
/// frame; null = none), best score first, one per line.
std::vector<AxisLine> candidate_axis_lines(const std::vector<Detection>& candidates,
                                           const std::vector<const SymmetryAxis*>& model_axes, const AxisLineSettings& s);

/// Two hypotheses per line, the model's `axis` (model frame) along it either way, each slid along the line
/// (slid_along_axis with `points` under `support`, up to `reach` each way) to its best-supported offset.
std::vector<Hypothesis> axis_seed_hypotheses(const PointCloud& points, const SymmetryAxis& axis, double reach,
                                             const std::vector<AxisLine>& lines, const ScoringScene& scene,
                                             const SupportSettings& support);

}  // namespace rpk::recognition::internal
