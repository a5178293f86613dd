// Visibility-aware support (thesis seed 003, Eq. 2.15-2.17) and ICP refinement of one pose hypothesis,
// shared by detect_vector_pairs and detect_ppf (see hypothesis_refinement.hpp).
#include "hypothesis_refinement.hpp"
#include <cmath>
#include "rpk/core/parallel.hpp"

namespace rpk::recognition::internal {

Support facing_support(const PointCloud& model, const Isometry3d& T, const KdTree& tree, const PointCloud& scene,
                       const SupportSettings& s, std::vector<std::size_t>* facing_idx) {
  Support out;
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Vector3f t = T.translation().cast<float>();
  const float gate2 = s.gate * s.gate;
  for (std::size_t i = 0; i < model.size(); ++i) {
    const Vector3f p = R * model.positions[i] + t;
    const Vector3f n = R * model.normals[i];
    if (n.dot((s.sensor_position - p).normalized()) <= 0.1f) continue;  // Eq. (2.16): back-facing points are not expected
    ++out.facing;
    if (facing_idx) facing_idx->push_back(i);
    Neighbor nb;
    if (!tree.nearest(p, nb) || nb.squared_distance > gate2) continue;
    const float c = scene.normals[nb.index].dot(n);
    if ((s.ignore_normal_sign ? std::abs(c) : c) >= s.cos_normal) ++out.supported;  // Eq. (2.17)
  }
  return out;
}

bool refine_hypothesis(const PointCloud& model, const Isometry3d& T0, const ScoringScene& scene, const RefinementSettings& s,
                       Detection& out) {
  std::vector<std::size_t> facing;
  SupportSettings wide = s.support;
  wide.gate *= 2.0f;
  const Support s0 = facing_support(model, T0, scene.tree, scene.cloud, wide, &facing);
  if (s0.supported < int(s.initial_support_fraction * double(s.min_support)) || facing.size() < 6) return false;
  registration::IcpSettings is = s.icp;
  is.initial_guess = T0;
  is.num_threads = 1;
  const auto icp = registration::icp(select(model, facing), scene.target, is);
  Isometry3d T = is_finite(icp.T_target_source) ? orthonormalized(icp.T_target_source) : T0;
  Support s1 = facing_support(model, T, scene.tree, scene.cloud, s.support);
  if (s.keep_initial_if_better) {
    // ICP may slide a part along a flat face; keep the initial pose when it is supported better.
    const Support s_init = facing_support(model, T0, scene.tree, scene.cloud, s.support);
    if (s_init.supported > s1.supported) {
      T = T0;
      s1 = s_init;
    }
  }
  const double score = s1.facing > 0 ? double(s1.supported) / double(s1.facing) : 0.0;
  if (score < s.min_score || s1.supported < s.min_support) return false;
  out.T_scene_model = T;
  out.T_scene_model_initial = T0;
  out.support = s1.supported;
  out.score = score;
  out.visibility = score;
  out.icp_rmse = icp.rmse;
  return true;
}

std::vector<Detection> refine_hypotheses(const PointCloud& model, const std::string& name, int model_index,
                                         const std::vector<Hypothesis>& hypotheses, const ScoringScene& scene,
                                         const RefinementSettings& settings, int num_threads) {
  std::vector<Detection> dets(hypotheses.size());
  std::vector<char> ok(hypotheses.size(), 0);
  parallel_for(
      hypotheses.size(),
      [&](std::size_t b, std::size_t e) {
        for (std::size_t h = b; h < e; ++h) {
          if (!refine_hypothesis(model, hypotheses[h].T_scene_model, scene, settings, dets[h])) continue;
          dets[h].model = name;
          dets[h].model_index = model_index;
          dets[h].votes = hypotheses[h].votes;
          ok[h] = 1;
        }
      },
      ParallelSettings{num_threads, 1});
  std::vector<Detection> out;
  for (std::size_t h = 0; h < dets.size(); ++h)
    if (ok[h]) out.push_back(dets[h]);
  return out;
}

}  // namespace rpk::recognition::internal
