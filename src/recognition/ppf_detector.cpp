// PPF detection (Drost, Ulrich, Navab and Ilic 2010, "Model globally, match locally", CVPR, Sec. 3.3-3.4):
// the scene is sampled at the model's tau_d, every k-th sampled point is a reference point s_r; each pair
// (s_r, s_i) looks up its quantized feature in the model hash table and every hit (m_r, alpha_m) votes for
// (m_r, alpha = alpha_m - alpha_s) in a 2D accumulator of s_r. The peaks give
// T_scene_model = T_s_g^-1 R_x(alpha) T_m_g (Eq. 2), which are clustered with the shared pose clustering,
// refined by ICP (rpk::registration::icp) and scored by the support of the sensor-facing model points
// (as the vector-pair detector does, thesis seed 003 Eq. 2.15-2.17). Bin structure removal, hypothesis
// refinement / support and the final selection (verification, NMS, pick list) are the vector-pair
// detector's (src/recognition/internal). Parallel over reference points; the votes are merged in
// reference order, so the result does not depend on the thread count.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>
#include "internal/scene_preparation.hpp"
#include "internal/bin_structure.hpp"
#include "internal/detection_selection.hpp"
#include "internal/hypothesis_refinement.hpp"
#include "internal/pose_clustering.hpp"
#include "internal/strided_indices.hpp"
#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/recognition/hypothesis_verification.hpp"
#include "rpk/recognition/ppf_detector.hpp"
#include "rpk/registration/icp.hpp"
#include "rpk/registration/registration_target.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition {
namespace {

// Votes of one model: the accumulator peaks of every reference point (Sec. 3.3).
std::vector<internal::PoseVote> vote(const PpfModel& m, const PointCloud& samples, const KdTree& tree,
                                     const std::vector<std::size_t>& refs, const PpfDetectSettings& s, std::size_t& hits) {
  const int A = m.angle_bins;
  const float two_pi = float(2.0 * std::numbers::pi), pi = float(std::numbers::pi);
  const float alpha_step = two_pi / float(A);
  const std::size_t nm = m.cloud.size();
  std::vector<Isometry3d> T_mg(nm);
  for (std::size_t i = 0; i < nm; ++i) T_mg[i] = ppf_local_frame(m.cloud.positions[i], m.cloud.normals[i]);
  const int peaks = std::max(1, s.peaks_per_reference);

  std::vector<std::vector<internal::PoseVote>> per_ref(refs.size());
  std::vector<std::size_t> per_ref_hits(refs.size(), 0);
  parallel_for(
      refs.size(),
      [&](std::size_t b, std::size_t e) {
        std::vector<std::uint32_t> acc(nm * std::size_t(A));
        std::vector<Neighbor> nb;
        for (std::size_t r = b; r < e; ++r) {
          std::fill(acc.begin(), acc.end(), 0u);
          const std::size_t ir = refs[r];
          const Vector3f& pr = samples.positions[ir];
          const Vector3f& nr = samples.normals[ir];
          const Isometry3d T_sg = ppf_local_frame(pr, nr);
          const Eigen::Matrix3f R = T_sg.linear().cast<float>();
          const Vector3f t = T_sg.translation().cast<float>();
          tree.radius(pr, float(m.diameter), nb);
          std::size_t h = 0;
          for (const Neighbor& q : nb) {
            if (q.index == ir) continue;
            PpfFeature f;
            std::uint32_t key;
            if (!ppf_feature(pr, nr, samples.positions[q.index], samples.normals[q.index], f)) continue;
            if (!m.quantization.key(f, key)) continue;
            const std::uint32_t lo = m.offsets[key], hi = m.offsets[key + 1];
            if (lo == hi) continue;
            const float alpha_s = ppf_alpha(R, t, samples.positions[q.index]);
            for (std::uint32_t k = lo; k < hi; ++k) {
              float alpha = m.entries[k].alpha - alpha_s;  // Sec. 3.3: alpha = alpha_m - alpha_s
              if (alpha < -pi) alpha += two_pi;
              if (alpha >= pi) alpha -= two_pi;
              const int bin = std::clamp(int((alpha + pi) / alpha_step), 0, A - 1);
              ++acc[std::size_t(m.entries[k].point) * std::size_t(A) + std::size_t(bin)];
            }
            h += hi - lo;
          }
          per_ref_hits[r] = h;
          if (h == 0) continue;
          // Best `peaks` cells (ties: lower index), kept when within peak_ratio of the best.
          std::vector<std::pair<std::uint32_t, std::size_t>> top;  // (votes, cell), sorted desc
          for (std::size_t c = 0; c < acc.size(); ++c) {
            const std::uint32_t v = acc[c];
            if (v == 0 || (top.size() == std::size_t(peaks) && v <= top.back().first)) continue;
            auto it = std::find_if(top.begin(), top.end(), [&](const auto& x) { return v > x.first; });
            top.insert(it, {v, c});
            if (top.size() > std::size_t(peaks)) top.pop_back();
          }
          const double floor_votes = s.peak_ratio * double(top.front().first);
          for (const auto& [v, c] : top) {
            if (double(v) < floor_votes) break;
            const std::size_t mr = c / std::size_t(A);
            const double alpha = -std::numbers::pi + (double(c % std::size_t(A)) + 0.5) * double(alpha_step);
            const Isometry3d Rx(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
            per_ref[r].push_back({T_sg.inverse() * Rx * T_mg[mr], float(v)});  // Eq. (2)
          }
        }
      },
      ParallelSettings{s.parallel.num_threads, 4});
  std::vector<internal::PoseVote> votes;
  for (std::size_t r = 0; r < refs.size(); ++r) {
    hits += per_ref_hits[r];
    votes.insert(votes.end(), per_ref[r].begin(), per_ref[r].end());
  }
  return votes;
}

}  // namespace

DetectResult detect_ppf(const PointCloud& scene_in, const std::vector<PpfModel>& models, const PpfDetectSettings& s) {
  Timer timer;
  if (models.empty()) throw InvalidArgument("detect_ppf: no models given");
  if (s.reference_stride < 1) throw InvalidArgument("detect_ppf: reference_stride must be >= 1");
  if (!(s.scene_voxel > 0.0)) throw InvalidArgument("detect_ppf: scene_voxel must be > 0");
  const PointCloud finite = remove_non_finite(scene_in);
  if (finite.size() < 10)
    throw InvalidArgument("detect_ppf: scene has " + std::to_string(finite.size()) + " finite points (need >= 10)");
  double dmin = models[0].diameter, dmax = 0.0;
  for (const auto& m : models) {
    dmax = std::max(dmax, m.diameter);
    if (m.cloud.empty() || m.entries.empty() || m.offsets.size() != std::size_t(m.quantization.key_count()) + 1 ||
        m.angle_bins < 1 || !(m.diameter > 0.0))
      throw InvalidArgument("detect_ppf: model '" + m.name + "' is not trained (no points or hash table)");
    dmin = std::min(dmin, m.diameter);
  }
  const double scene_size = bounding_box(finite).diagonal();
  for (const auto& m : models) internal::check_scene_units("detect_ppf", scene_size, m.name, m.diameter, s.unit_ratio_limit);
  DetectResult result;

  // Verification cloud: voxel-downsampled, floor removed, normals toward the sensor.
  VoxelDownsampleSettings vs;
  vs.voxel_size = float(s.scene_voxel * dmin);
  vs.num_threads = s.parallel.num_threads;
  PointCloud scene;
  scene.positions = voxel_downsample(finite, vs).cloud.positions;
  if (s.remove_dominant_plane) {
    // Bin structure (floor, walls) as in the vector-pair detector: large connected planar regions.
    result.plane_points_removed = internal::remove_bin_structure_from(scene, s, vs.voxel_size, dmax, &result.floor);
  }
  if (scene.size() < 10) {
    result.message = "no detections: scene has too few points near any model (after downsampling and floor removal)";
    result.seconds = timer.seconds();
    return result;
  }
  internal::estimate_scene_normals(scene, s.normal_neighbors, s.sensor_position, false, s.parallel.num_threads);
  if (scene.size() < 10) {
    result.message = "no detections: scene has too few points with a surface normal";
    result.seconds = timer.seconds();
    return result;
  }
  result.scene_points = scene.size();
  const KdTree tree = build_kd_tree(scene);
  registration::RegistrationTargetSettings rts;
  rts.need_normals = true;
  rts.num_threads = s.parallel.num_threads;
  const registration::RegistrationTarget target(scene, rts);
  const internal::ScoringScene scoring_scene{scene, tree, target};
  internal::RefinementSettings refinement = internal::refinement_settings_from(s, vs.voxel_size);
  refinement.icp.distance_shrink_factor = 0.85;
  refinement.icp.min_correspondence_distance = 1.5 * vs.voxel_size;

  result.preparation_seconds = timer.seconds();
  std::vector<Detection> candidates;
  for (std::size_t mi = 0; mi < models.size(); ++mi) {
    Timer stage;
    const PpfModel& m = models[mi];
    // Scene sampled at the model's tau_d (Sec. 3.3), normals averaged from the verification cloud.
    VoxelDownsampleSettings ms;
    ms.voxel_size = m.quantization.distance_step;
    ms.num_threads = s.parallel.num_threads;
    const PointCloud coarse = voxel_downsample(scene, ms).cloud;
    PointCloud samples;
    for (std::size_t i = 0; i < coarse.size(); ++i) {
      const Vector3f n = coarse.normals[i];
      if (!n.allFinite() || n.norm() < 0.3f) continue;
      samples.positions.push_back(coarse.positions[i]);
      samples.normals.push_back(n.normalized());
    }
    if (samples.size() < 3) continue;
    const KdTree sample_tree = build_kd_tree(samples);
    std::vector<std::size_t> refs;
    for (std::size_t i = 0; i < samples.size(); i += std::size_t(s.reference_stride)) refs.push_back(i);
    if (s.max_reference_points > 0) {
      std::vector<std::size_t> capped;
      for (std::size_t k : internal::strided_indices(refs.size(), std::size_t(s.max_reference_points))) capped.push_back(refs[k]);
      refs.swap(capped);
    }
    result.reference_points += refs.size();
    std::size_t hits = 0;
    std::vector<internal::PoseVote> votes = vote(m, samples, sample_tree, refs, s, hits);
    result.matches += hits;
    result.matching_seconds += stage.seconds();
    stage = Timer();
    // Cluster poses of the model centroid (so rotation differences do not spread translations).
    const Isometry3d to_centroid(Eigen::Translation3d(m.centroid.cast<double>()));
    for (auto& v : votes) v.T_scene_model = v.T_scene_model * to_centroid;
    internal::PoseClusteringSettings cs;
    cs.translation_cell = s.cluster_translation * m.diameter;
    cs.rotation_radius = s.cluster_rotation;
    cs.max_clusters = s.max_hypotheses;
    std::vector<internal::PoseCluster> clusters = internal::cluster_poses(votes, cs);
    for (auto& c : clusters) c.T_scene_model = c.T_scene_model * to_centroid.inverse();
    result.clustering_seconds += stage.seconds();
    stage = Timer();

    internal::RefinementSettings rs = refinement;
    rs.icp.max_correspondence_distance = std::max(0.1 * m.diameter, 3.0 * vs.voxel_size);
    std::vector<internal::Hypothesis> hypotheses;
    for (const auto& c : clusters) hypotheses.push_back({c.T_scene_model, int(c.weight)});
    for (auto& d : internal::refine_hypotheses(m.cloud, m.name, int(mi), hypotheses, scoring_scene, rs, s.parallel.num_threads))
      candidates.push_back(std::move(d));
    result.refinement_seconds += stage.seconds();
  }

  // Optional hypothesis verification (thesis seed 003, chapter 5) over all models' candidates, NMS, pick list.
  internal::select_detections(scene, std::move(candidates), internal::selection_models(models),
                              internal::selection_settings(s), result);
  internal::set_result_message(result, "no scene point pair matched any model feature", "no pose hypothesis passed the support score");
  result.seconds = timer.seconds();
  return result;
}

}  // namespace rpk::recognition
