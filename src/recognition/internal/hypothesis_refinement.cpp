// Visibility-aware support (thesis seed 003, Eq. 2.15-2.17) and ICP refinement of one pose hypothesis,
// shared by detect_vector_pairs and detect_ppf (see hypothesis_refinement.hpp).
#include "hypothesis_refinement.hpp"
#include <cmath>
#include <optional>
#include "rpk/core/parallel.hpp"
#include "strided_indices.hpp"

namespace rpk::recognition::internal {

std::vector<std::size_t> facing_indices(const PointCloud& model, const Isometry3d& T, const Vector3f& sensor_position) {
  std::vector<std::size_t> out;
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Vector3f t = T.translation().cast<float>();
  for (std::size_t i = 0; i < model.size(); ++i)
    if (faces_sensor(R * model.positions[i] + t, R * model.normals[i], sensor_position)) out.push_back(i);
  return out;
}

Support facing_support(const PointCloud& model, const Isometry3d& T, const KdTree& tree, const PointCloud& scene,
                       const SupportSettings& s, std::vector<std::size_t>* facing_idx) {
  Support out;
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Vector3f t = T.translation().cast<float>();
  for (std::size_t i = 0; i < model.size(); ++i) {
    const Vector3f p = R * model.positions[i] + t;
    const Vector3f n = R * model.normals[i];
    if (!faces_sensor(p, n, s.sensor_position)) continue;
    ++out.facing;
    if (facing_idx) facing_idx->push_back(i);
    Neighbor nb;  // searched within the gate only: a far-off model point (wrong pose) costs no more than a near one
    if (tree.hybrid(p, s.gate, 1, &nb) == 0) continue;
    const float c = scene.normals[nb.index].dot(n);
    if ((s.ignore_normal_sign ? std::abs(c) : c) >= s.cos_normal) ++out.supported;  // Eq. (2.17)
  }
  return out;
}

Isometry3d slid_along_axis(const PointCloud& points, const Isometry3d& T, const Eigen::Vector3d& axis, double reach,
                           const ScoringScene& scene, const SupportSettings& s) {
  int best = facing_support(points, T, scene.tree, scene.cloud, s).supported;
  Isometry3d slid = T;
  for (double d = -reach; d <= reach; d += s.gate) {
    if (std::abs(d) < 0.5 * s.gate) continue;
    const Isometry3d Td = T * Eigen::Translation3d(d * axis);
    const int n = facing_support(points, Td, scene.tree, scene.cloud, s).supported;
    if (n > best) best = n, slid = Td;
  }
  return slid;
}

namespace {

// T moved within the plane normal to `normal` (model frame) to the offset where `points` are supported most:
// a grid of 3 gates up to `reach` each way, then one of 1 gate over 3 gates around the best; T itself when no
// offset does better.
Isometry3d slid_in_plane(const PointCloud& points, const Isometry3d& T, const Eigen::Vector3d& normal, double reach,
                         const ScoringScene& scene, const SupportSettings& s) {
  const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
  int best = facing_support(points, T, scene.tree, scene.cloud, s).supported;
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  auto search = [&](Eigen::Vector3d centre, double half, double step) {
    for (double a = -half; a <= half + 1e-12; a += step)
      for (double b = -half; b <= half + 1e-12; b += step) {
        const Eigen::Vector3d o = centre + a * u + b * v;
        if (o.isApprox(at)) continue;
        const int n = facing_support(points, T * Eigen::Translation3d(o), scene.tree, scene.cloud, s).supported;
        if (n > best) best = n, at = o;
      }
  };
  search(Eigen::Vector3d::Zero(), reach, 3.0 * s.gate);
  search(at, 3.0 * s.gate, s.gate);
  return T * Eigen::Translation3d(at);
}

}  // namespace

bool refine_hypothesis(const PointCloud& model, const Isometry3d& T0, const ScoringScene& scene, const RefinementSettings& s,
                       Detection& out) {
  std::vector<std::size_t> facing;
  if (s.initial_support_fraction > 0.0) {
    SupportSettings wide = s.support;
    wide.gate *= 2.0f;
    const Support s0 = facing_support(model, T0, scene.tree, scene.cloud, wide, &facing);
    if (s0.supported < int(s.initial_support_fraction * double(s.min_support))) return false;
  } else {
    facing = facing_indices(model, T0, s.support.sensor_position);
  }
  if (facing.size() < 6) return false;
  auto evenly = [&](std::size_t k) {
    if (k == 0 || facing.size() <= k) return facing;
    std::vector<std::size_t> sub;
    for (std::size_t i : strided_indices(facing.size(), k)) sub.push_back(facing[i]);
    return sub;
  };
  registration::IcpSettings is = s.icp;
  is.initial_guess = T0;
  is.num_threads = 1;
  const PointCloud coarse = select(model, evenly(std::size_t(std::max(0, s.coarse_points))));
  if (s.slide_before_icp && s.axis && s.slide_reach > 0.0 && s.support.gate > 0.0f) {
    // A coarse pose a step off ICP only tilts further off; slid first, ICP starts on the right step.
    SupportSettings wide = s.support;
    wide.gate *= 2.0f;
    is.initial_guess = slid_along_axis(coarse, T0, *s.axis, s.slide_reach, scene, wide);
  }
  const bool two_stage = coarse.size() < facing.size();
  // The gate after k iterations of the schedule.
  auto gate_after = [&](int k) {
    return std::max(is.min_correspondence_distance, is.max_correspondence_distance * std::pow(is.distance_shrink_factor, k));
  };
  auto coarse_score_low = [&](const Isometry3d& T) {
    const Support mid = facing_support(coarse, T, scene.tree, scene.cloud, s.support);
    return double(mid.supported) < s.coarse_reject_fraction * s.min_score * double(mid.facing);
  };
  registration::IcpSettings first = is;
  if (two_stage) first.max_iterations = std::min(is.max_iterations, std::max(1, s.coarse_check_iterations));
  auto icp = registration::icp(coarse, scene.target, first);
  Isometry3d T = is_finite(icp.T_target_source) ? orthonormalized(icp.T_target_source) : T0;
  if (two_stage) {
    if (!icp.converged && first.max_iterations < is.max_iterations) {
      // Most wrong hypotheses are plain after a few iterations; the rest of the schedule is for the others.
      if (coarse_score_low(T)) return false;
      registration::IcpSettings rest = is;
      rest.initial_guess = T;
      rest.max_iterations = is.max_iterations - first.max_iterations;
      rest.max_correspondence_distance = gate_after(first.max_iterations);
      icp = registration::icp(coarse, scene.target, rest);
      if (is_finite(icp.T_target_source)) T = orthonormalized(icp.T_target_source);
    }
  }
  // fine_iterations at the final gate on at most fine_points facing points, from `from`: T when it converges.
  std::optional<PointCloud> fine_points;
  auto refine_finely = [&](const Isometry3d& from) {
    if (!fine_points) fine_points = select(model, evenly(std::size_t(std::max(0, s.fine_points))));
    registration::IcpSettings fine = is;
    fine.initial_guess = from;
    fine.max_correspondence_distance = gate_after(is.max_iterations);
    fine.distance_shrink_factor = 1.0;
    fine.max_iterations = s.fine_iterations;
    const auto r = registration::icp(*fine_points, scene.target, fine);
    if (is_finite(r.T_target_source)) {
      T = orthonormalized(r.T_target_source);
      icp = r;
    }
  };
  if (two_stage) {
    if (coarse_score_low(T)) return false;
    refine_finely(T);
  }
  if (s.slide_reach > 0.0 && (s.axis || s.plane_normal) && s.support.gate > 0.0f) {
    const Isometry3d slid = s.axis ? slid_along_axis(coarse, T, *s.axis, s.slide_reach, scene, s.support)
                                   : slid_in_plane(coarse, T, *s.plane_normal, s.slide_reach, scene, s.support);
    if (!slid.isApprox(T)) refine_finely(slid);
  }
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
