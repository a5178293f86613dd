// Vector-pair matching (thesis seed 003, chapter 2, section on matching): scene normals and curvature,
// high-curvature reference points S* (Eq. 2.8), Q1 / Q2 on spheres of radius l1, l2 around each P (k-d
// tree shell search) at angle theta, descriptor hash lookup, pose from two orthonormal frames
// (Eq. 2.9-2.10), translation voting grid and rotation clustering, visibility-aware alignment score over
// model points facing the sensor (Eq. 2.15-2.17), ICP refinement (rpk::registration::icp), NMS.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <tuple>
#include <unordered_map>
#include "internal/scene_preparation.hpp"
#include "internal/axis_seeds.hpp"
#include "internal/bin_structure.hpp"
#include "internal/detection_selection.hpp"
#include "internal/explained_points.hpp"
#include "internal/hypothesis_refinement.hpp"
#include "internal/pair_frame.hpp"
#include "internal/pose_clustering.hpp"
#include "internal/pose_cluster_parts.hpp"
#include "internal/rotation_symmetry.hpp"
#include "internal/sphere_shell.hpp"
#include "internal/strided_indices.hpp"
#include "rpk/core/error.hpp"
#include "rpk/core/principal_axes.hpp"
#include "rpk/core/random.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/recognition/hypothesis_verification.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/registration/icp.hpp"
#include "rpk/registration/registration_target.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition {
namespace {

using internal::strided_indices;

// Hash table key -> model pair indices (exact descriptor bin). Pairs whose descriptor is frequent on the
// model (Ph(v) relative to the most frequent bin above max_occurrence; e.g. three coplanar normals on a
// flat face) are left out: a scene triplet on any flat patch matches them at every in-plane offset and
// their votes pile up between neighbouring parts. Buckets of frequent (non-distinctive)
// keys are thinned evenly to at most `max_bucket` pairs; each vote then weighs 1 / bucket size, so one
// scene triplet casts one unit of weight in total whatever its key's frequency.
std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> build_hash(const VectorPairModel& m, int max_bucket,
                                                                        double max_occurrence) {
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> h;
  for (std::size_t i = 0; i < m.pairs.size(); ++i) {
    if (double(m.pairs[i].occurrence) > max_occurrence) continue;  // not distinctive (Eq. 2.7)
    std::uint32_t key;
    if (vector_pair_key(m.pairs[i].points, m.pairs[i].normals, m.angle_step, key)) h[key].push_back(std::uint32_t(i));
  }
  if (max_bucket > 0)
    for (auto& [k, v] : h) {
      if (v.size() <= std::size_t(max_bucket)) continue;
      std::vector<std::uint32_t> thin;
      for (std::size_t i : strided_indices(v.size(), std::size_t(max_bucket))) thin.push_back(v[i]);
      v = std::move(thin);
    }
  return h;
}

// How many parts' worth of surface the scene holds for model cloud m (both on the scene's voxel grid).
double parts_worth(const PointCloud& scene, const PointCloud& model_cloud) {
  return double(scene.size()) / double(std::max<std::size_t>(1, model_cloud.size()));
}

// A count that grows with the scene: per_part x parts' worth, at least `base`, at most 4 x base.
std::size_t grown_with_scene(int base, double per_part, double parts) {
  return std::size_t(std::lround(std::clamp(per_part * parts, double(base), 4.0 * double(base))));
}

// A vote in compact form: pose of the model's centroid frame in the scene.
struct CompactVote {
  Eigen::Vector3f t;
  Eigen::Quaternionf q;
  float weight;
};

// What one matching pass leaves for the caller to select from: the scene it matched against (voxel grid, bin
// structure removed, normals toward the sensor) and its refined candidates.
struct MatchingPass {
  PointCloud scene;
  std::vector<Detection> candidates;
};

// What the matching passes need of each model's shape, found once per detect call.
struct ModelShape {
  /// Axis of revolution (DetectSettings::symmetry_tolerance), through the origin of its centroid frame's
  /// coordinates (the frame votes are poses of); none when it has none or the test is off.
  std::optional<internal::SymmetryAxis> axis;
  /// Normal of a flat model's plane (model frame; DetectSettings::planar_search), for a model without an axis.
  std::optional<Eigen::Vector3d> plane_normal;
  double slide_reach = 0.0;  ///< internal::RefinementSettings::slide_reach for the axis or the plane
};

std::vector<ModelShape> model_shapes(const std::vector<VectorPairModel>& models, const DetectSettings& s) {
  std::vector<ModelShape> out;
  for (const auto& m : models) {
    ModelShape shape;
    if (s.symmetry_tolerance > 0.0) shape.axis = internal::rotation_symmetry_axis(m.cloud, float(s.symmetry_tolerance * m.diameter));
    const PrincipalAxes pa = principal_axes(m.cloud);
    if (shape.axis) {
      double lo = std::numeric_limits<double>::max(), hi = -lo;
      for (const auto& p : m.cloud.positions) {
        const double along = shape.axis->direction.dot(p.cast<double>());
        lo = std::min(lo, along);
        hi = std::max(hi, along);
      }
      shape.slide_reach = 0.5 * (hi - lo);
      shape.axis->point -= m.centroid.cast<double>();
    } else if (pa.variances(0) < 0.0625 * pa.variances(2)) {
      shape.plane_normal = pa.axes.col(0);
      double radius = 0.0;
      for (const auto& p : m.cloud.positions) radius = std::max(radius, (p.cast<double>() - pa.mean).norm());
      shape.slide_reach = 0.25 * radius;
    }
    out.push_back(shape);
  }
  return out;
}

// Candidates of every model with an axis of revolution on the axes of all such candidates so far
// (internal/axis_seeds.hpp; DetectSettings::axis_seeds), refined like the matched ones (`refinements`).
void add_axis_seeded_candidates(const std::vector<VectorPairModel>& models, const std::vector<ModelShape>& shapes,
                                const internal::ScoringScene& scene, const std::vector<internal::RefinementSettings>& refinements,
                                const DetectSettings& s, std::vector<Detection>& candidates) {
  std::vector<internal::SymmetryAxis> model_frame_axes(models.size());
  std::vector<const internal::SymmetryAxis*> axes(models.size(), nullptr);
  double shortest = std::numeric_limits<double>::max();
  for (std::size_t mi = 0; mi < models.size(); ++mi) {
    if (!shapes[mi].axis) continue;
    model_frame_axes[mi] = *shapes[mi].axis;
    model_frame_axes[mi].point += models[mi].centroid.cast<double>();
    axes[mi] = &model_frame_axes[mi];
    shortest = std::min(shortest, shapes[mi].slide_reach);
  }
  if (shortest == std::numeric_limits<double>::max()) return;
  internal::AxisLineSettings ls;
  ls.max_distance = refinements[0].support.gate;
  ls.max_along = shortest;  // half the shortest such part: one part's candidates a step apart are one line
  const std::vector<internal::AxisLine> lines = internal::candidate_axis_lines(candidates, axes, ls);
  for (std::size_t mi = 0; mi < models.size(); ++mi) {
    if (!axes[mi]) continue;
    const VectorPairModel& m = models[mi];
    internal::SupportSettings wide = refinements[mi].support;
    wide.gate *= 2.0f;
    // About as many facing points as ICP's coarse stage takes: about half of a part faces the sensor.
    const std::size_t k = s.icp_coarse_points > 0 ? 2 * std::size_t(s.icp_coarse_points) : m.cloud.size();
    const PointCloud points = select(m.cloud, internal::strided_indices(m.cloud.size(), k));
    // The line may pass anywhere through the part: the slide reaches its whole extent each way.
    const auto hypotheses = internal::axis_seed_hypotheses(points, *axes[mi], 2.0 * shapes[mi].slide_reach, lines, scene, wide);
    for (auto& d : internal::refine_hypotheses(m.cloud, m.name, int(mi), hypotheses, scene, refinements[mi], s.parallel.num_threads))
      candidates.push_back(std::move(d));
  }
}

// One matching pass (`shapes`: model_shapes of the models). With `pass`, the candidates and the scene go there
// unselected; else they are selected (verification, NMS, pick list) into the result.
DetectResult detect_once(const PointCloud& scene_in, const std::vector<VectorPairModel>& models, const DetectSettings& s,
                         const std::vector<ModelShape>& shapes, MatchingPass* pass) {
  Timer timer;
  if (models.empty()) throw InvalidArgument("detect: no models given");
  const PointCloud finite = remove_non_finite(scene_in);
  if (finite.size() < 10) throw InvalidArgument("detect: scene has " + std::to_string(finite.size()) + " finite points (need >= 10)");
  double dmin = models[0].diameter, dmax = 0.0;
  for (const auto& m : models) {
    dmax = std::max(dmax, m.diameter);
    if (m.pairs.empty() || m.cloud.empty()) throw InvalidArgument("detect: model '" + m.name + "' has no pairs or points");
    dmin = std::min(dmin, m.diameter);
  }
  // Units: a scene much smaller or larger than every model is almost always mm vs m.
  const double scene_size = bounding_box(finite).diagonal();
  for (const auto& m : models) internal::check_scene_units("detect", scene_size, m.name, m.diameter, s.unit_ratio_limit);
  DetectResult result;
  VoxelDownsampleSettings vs;
  vs.voxel_size = float(s.scene_voxel * dmin);
  vs.num_threads = s.parallel.num_threads;
  PointCloud scene = voxel_downsample(finite, vs).cloud;
  scene.labels.clear();
  if (s.remove_dominant_plane && scene.size() >= 10) {
    // Bin structure: the floor plane, planar regions reaching the scene outline (rims) and walls touching
    // them; parts lying flat are kept whatever their size (internal/bin_structure.hpp).
    result.plane_points_removed = internal::remove_bin_structure_from(scene, s, vs.voxel_size, dmax, &result.floor);
  }
  if (scene.size() < 10) {
    result.message = "no detections: scene has too few points after downsampling";
    return result;
  }
  const KdTree tree = build_kd_tree(scene);
  NormalSettings ns;
  ns.k = s.normal_neighbors;
  ns.orientation = NormalOrientation::toward_viewpoint;
  ns.viewpoint = s.sensor_position;
  ns.num_threads = s.parallel.num_threads;
  estimate_normals(scene, tree, ns);
  std::vector<char> valid(scene.size());
  for (std::size_t i = 0; i < scene.size(); ++i) valid[i] = scene.normals[i].allFinite();
  result.scene_points = scene.size();

  // S*: high-curvature points (Eq. 2.8), then evenly strided.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < scene.size(); ++i)
    if (valid[i] && std::isfinite(scene.curvatures[i]) && scene.curvatures[i] >= s.min_curvature) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scene.curvatures[a] > scene.curvatures[b]; });
  order.resize(std::size_t(s.curvature_fraction * double(order.size())));
  std::sort(order.begin(), order.end());
  // A scene of many parts gets more reference points, so that the smallest part still gets enough of them
  // (DetectSettings::reference_points_per_model_area).
  double most_parts_worth = 0.0;
  for (const auto& m : models) most_parts_worth = std::max(most_parts_worth, parts_worth(scene, m.cloud));
  const std::size_t reference_points =
      grown_with_scene(s.max_reference_points, s.reference_points_per_model_area, most_parts_worth);
  std::vector<std::size_t> refs;
  for (std::size_t i : strided_indices(order.size(), reference_points)) refs.push_back(order[i]);
  result.reference_points = refs.size();

  registration::RegistrationTargetSettings rts;
  rts.need_normals = true;
  rts.num_threads = s.parallel.num_threads;
  const registration::RegistrationTarget target(scene, rts);
  const internal::ScoringScene scoring_scene{scene, tree, target};
  internal::RefinementSettings refinement = internal::refinement_settings_from(s, vs.voxel_size);
  refinement.support.ignore_normal_sign = true;
  if (!s.icp_point_to_plane) refinement.icp.cost = registration::IcpCost::point_to_point;
  refinement.icp.max_correspondence_distance = 3.0 * vs.voxel_size;
  refinement.keep_initial_if_better = true;
  refinement.initial_support_fraction = s.initial_support_fraction;
  refinement.coarse_points = s.icp_coarse_points;

  result.preparation_seconds = timer.seconds();
  std::vector<Detection> candidates;
  std::vector<internal::RefinementSettings> refinements(models.size(), refinement);
  for (std::size_t mi = 0; mi < models.size(); ++mi) {
    Timer stage;
    const VectorPairModel& m = models[mi];
    const auto hash = build_hash(m, s.max_bucket, s.max_occurrence);
    std::vector<Isometry3d> model_frames(m.pairs.size(), Isometry3d::Identity());
    for (std::size_t i = 0; i < m.pairs.size(); ++i) internal::pair_frame(m.pairs[i].points, model_frames[i]);
    const float tol = float(m.shell_tolerance * m.diameter);
    const double cell = s.translation_cell * m.diameter;
    const Eigen::Vector3d c_model = m.centroid.cast<double>();
    // Model frame -> centroid frame, so voting cells measure where the part's centre lands.
    std::vector<Isometry3d> model_frames_inv(m.pairs.size());
    for (std::size_t i = 0; i < m.pairs.size(); ++i)
      model_frames_inv[i] = model_frames[i].inverse() * Isometry3d(Eigen::Translation3d(c_model));

    std::vector<std::vector<CompactVote>> per_ref(refs.size());
    std::vector<std::size_t> triplets(refs.size(), 0);
    parallel_for(
        refs.size(),
        [&](std::size_t b, std::size_t e) {
          std::vector<Neighbor> nb;
          std::vector<std::uint32_t> q2ok;
          for (std::size_t r = b; r < e; ++r) {
            const std::size_t ip = refs[r];
            const Vector3f P = scene.positions[ip];
            // One radius search for both shells (the neighbours come sorted, so each shell keeps the order
            // its own search would give).
            const auto [q1, q2] = internal::sphere_shells(tree, P, m.l1, m.l2, tol, nb, &valid);
            const float cos_lo = float(std::cos(std::min(3.14159265, m.theta + m.theta_tolerance)));
            const float cos_hi = float(std::cos(std::max(0.0, m.theta - m.theta_tolerance)));
            std::vector<Vector3f> q2dir(q2.size());
            for (std::size_t j = 0; j < q2.size(); ++j) q2dir[j] = (scene.positions[q2[j]] - P).normalized();
            for (std::size_t a : strided_indices(q1.size(), std::size_t(s.candidates_per_shell))) {
              const Vector3f A = (scene.positions[q1[a]] - P).normalized();
              q2ok.clear();
              for (std::size_t j = 0; j < q2.size(); ++j) {
                const float c = A.dot(q2dir[j]);
                if (c >= cos_lo && c <= cos_hi) q2ok.push_back(q2[j]);
              }
              for (std::size_t jj : strided_indices(q2ok.size(), std::size_t(s.q2_per_q1))) {
                const std::uint32_t j = q2ok[jj];
                const std::array<Vector3f, 3> pts{P, scene.positions[q1[a]], scene.positions[j]};
                const std::array<Vector3f, 3> nrm{scene.normals[ip], scene.normals[q1[a]], scene.normals[j]};
                std::uint32_t key;
                if (!vector_pair_key(pts, nrm, m.angle_step, key)) continue;
                ++triplets[r];
                const auto it = hash.find(key);
                if (it == hash.end()) continue;
                Isometry3d Fs;
                if (!internal::pair_frame(pts, Fs)) continue;
                const float w = s.weight_by_bucket ? 1.0f / float(it->second.size()) : 1.0f;
                for (std::uint32_t pi : it->second) {
                  const Isometry3d T = Fs * model_frames_inv[pi];  // Eq. (2.10), centroid frame
                  per_ref[r].push_back({T.translation().cast<float>(), Eigen::Quaternionf(T.linear().cast<float>()), w});
                }
              }
            }
          }
        },
        ParallelSettings{s.parallel.num_threads, 4});
    for (auto t : triplets) result.triplets += t;
    // Translation voting grid (weights summed in reference order: deterministic), then only the votes
    // around the heaviest cells go to rotation clustering.
    std::unordered_map<internal::VoteCell, double, internal::VoteCellHash> cell_weight;
    auto cell_of = [&](const Eigen::Vector3f& t) {
      return internal::VoteCell{int(std::floor(t.x() / cell)), int(std::floor(t.y() / cell)), int(std::floor(t.z() / cell))};
    };
    std::size_t nvotes = 0;
    for (const auto& v : per_ref)
      for (const auto& x : v) {
        cell_weight[cell_of(x.t)] += x.weight;
        ++nvotes;
      }
    result.matches += nvotes;
    std::vector<std::pair<double, internal::VoteCell>> ranked;
    ranked.reserve(cell_weight.size());
    for (const auto& [c, w] : cell_weight) ranked.push_back({w, c});
    std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
      if (a.first != b.first) return a.first > b.first;
      return std::tie(a.second.x, a.second.y, a.second.z) < std::tie(b.second.x, b.second.y, b.second.z);
    });
    std::unordered_map<internal::VoteCell, char, internal::VoteCellHash> keep_cell;
    // More parts' worth of surface in the scene, more clusters to verify (DetectSettings::hypotheses_per_model_area),
    // and as many more translation cells to take them from.
    const std::size_t max_hypotheses = grown_with_scene(s.max_hypotheses, s.hypotheses_per_model_area, parts_worth(scene, m.cloud));
    const std::size_t voting_cells = std::size_t(s.voting_cells) * max_hypotheses / std::size_t(std::max(1, s.max_hypotheses));
    for (std::size_t k = 0; k < std::min(ranked.size(), voting_cells); ++k)
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) keep_cell[{ranked[k].second.x + dx, ranked[k].second.y + dy, ranked[k].second.z + dz}] = 1;
    // A solid of revolution: each vote turned about the axis to one canonical pose of its family, so that one
    // part's votes form one cluster (DetectSettings::symmetry_tolerance).
    const std::optional<internal::SymmetryAxis>& axis = shapes[mi].axis;
    const Eigen::Vector3d sensor = s.sensor_position.cast<double>();
    std::vector<internal::PoseVote> votes;
    for (const auto& v : per_ref)
      for (const auto& x : v)
        if (keep_cell.count(cell_of(x.t))) {
          Isometry3d T = Isometry3d::Identity();
          T.linear() = x.q.cast<double>().normalized().toRotationMatrix();
          T.translation() = x.t.cast<double>();
          if (axis) T = internal::canonical_symmetric_pose(T, *axis, sensor - T.translation());
          votes.push_back({T, x.weight});
        }
    per_ref.clear();
    per_ref.shrink_to_fit();
    result.matching_seconds += stage.seconds();
    stage = Timer();
    internal::PoseClusteringSettings pcs;
    pcs.translation_cell = cell;
    pcs.rotation_radius = s.rotation_cluster;
    pcs.max_clusters = int(max_hypotheses) * 4;
    std::vector<internal::PoseCluster> all_clusters = internal::cluster_poses(votes, pcs, s.parallel.num_threads);
    // At most a few rotations per location: a rotationally symmetric part otherwise fills every slot
    // with rotated copies of itself and hides the other instances.
    std::vector<internal::PoseCluster> clusters;
    for (const auto& c : all_clusters) {
      int near = 0;
      for (const auto& k : clusters)
        near += (k.T_scene_model.translation() - c.T_scene_model.translation()).norm() < s.location_radius * m.diameter;
      if (near >= s.max_hypotheses_per_location) continue;
      clusters.push_back(c);
      if (clusters.size() >= max_hypotheses) break;
    }
    const Isometry3d T_centroid_model = Isometry3d(Eigen::Translation3d(-c_model));
    for (auto& c : clusters) c.T_scene_model = c.T_scene_model * T_centroid_model;
    result.clustering_seconds += stage.seconds();
    stage = Timer();

    // Verify: score, ICP on the facing model points, re-score.
    std::vector<internal::Hypothesis> hypotheses;
    for (const auto& c : clusters) hypotheses.push_back({c.T_scene_model, c.votes});
    // Cluster poses are coarse (often 0.2-0.3 D off): ICP starts with a gate of icp_start_distance x D
    // that shrinks each iteration down to the fixed gate of 3 scene voxels.
    internal::RefinementSettings model_refinement = refinement;
    model_refinement.min_support = std::max(s.min_support, int(std::lround(s.min_support_fraction * double(m.cloud.size()))));
    model_refinement.icp.max_correspondence_distance = std::max(s.icp_start_distance * m.diameter, 3.0 * vs.voxel_size);
    model_refinement.icp.distance_shrink_factor = s.icp_distance_shrink;
    model_refinement.icp.min_correspondence_distance = 3.0 * vs.voxel_size;
    // ICP holds neither a solid of revolution along its axis nor a flat part within its plane: slide searches.
    if (axis && s.axial_search) {
      model_refinement.axis = &axis->direction;
      model_refinement.slide_before_icp = true;
    }
    if (shapes[mi].plane_normal && s.planar_search) model_refinement.plane_normal = &*shapes[mi].plane_normal;
    if (model_refinement.axis || model_refinement.plane_normal) model_refinement.slide_reach = shapes[mi].slide_reach;
    for (auto& d : internal::refine_hypotheses(m.cloud, m.name, int(mi), hypotheses, scoring_scene, model_refinement, s.parallel.num_threads))
      candidates.push_back(std::move(d));
    refinements[mi] = model_refinement;
    result.refinement_seconds += stage.seconds();
  }
  if (s.axis_seeds && s.axial_search) {
    Timer stage;
    add_axis_seeded_candidates(models, shapes, scoring_scene, refinements, s, candidates);
    result.refinement_seconds += stage.seconds();
  }

  if (pass) {
    pass->scene = std::move(scene);
    pass->candidates = std::move(candidates);
    result.seconds = timer.seconds();
    return result;
  }
  // Hypothesis verification (chapter 5) over all models' candidates, then NMS as a safety net, pick list.
  internal::select_detections(scene, std::move(candidates), internal::selection_models(models),
                              internal::selection_settings(s), result);
  internal::set_result_message(result, "no scene triplet matched any model pair", "no hypothesis passed the alignment score");
  result.seconds = timer.seconds();
  return result;
}

}  // namespace

DetectResult detect_vector_pairs(const PointCloud& scene_in, const std::vector<VectorPairModel>& models,
                                 const DetectSettings& s) {
  const auto shapes = model_shapes(models, s);
  if (!s.verify_hypotheses || !(s.second_look_gate > 0.0)) return detect_once(scene_in, models, s, shapes, nullptr);
  Timer timer;
  MatchingPass first;
  DetectResult result = detect_once(scene_in, models, s, shapes, &first);
  if (first.scene.size() < 10) return result;  // too few points after downsampling: the message says so
  const std::vector<internal::SelectionModel> selection = internal::selection_models(models);
  const internal::SelectionSettings ss = internal::selection_settings(s);
  double most_parts_worth = 0.0;
  for (const auto& m : models) most_parts_worth = std::max(most_parts_worth, parts_worth(first.scene, m.cloud));
  // A second look (DetectSettings::second_look_gate) where the scene holds many parts: the vector pairs
  // again on the scene without what the verified first-pass detections explain.
  if (!first.candidates.empty() && most_parts_worth > s.second_look_parts) {
    DetectResult first_pass;
    std::vector<Detection> hidden;
    internal::select_detections(first.scene, first.candidates, selection, ss, first_pass, &hidden);
    const std::vector<Detection> accepted = internal::all_accepted(first_pass, hidden);
    internal::ExplainingModels explaining;
    explaining.add(models);
    const PointCloud rest = internal::without_explained_points(remove_non_finite(scene_in), accepted, explaining, s.second_look_gate);
    result.verification_seconds += first_pass.verification_seconds;
    if (rest.size() >= 10 && !accepted.empty()) {
      DetectSettings again = s;
      if (!again.floor.allFinite()) again.floor = result.floor;
      MatchingPass second;
      const DetectResult r = detect_once(rest, models, again, shapes, &second);
      internal::append_well_supported(second.candidates, 0, explaining, s.second_look_support, first.candidates);
      internal::add_search_counters(result, r);
    }
  }
  const double first_verification = result.verification_seconds;
  internal::select_detections(first.scene, std::move(first.candidates), selection, ss, result);
  result.verification_seconds += first_verification;
  internal::set_result_message(result, "no scene triplet matched any model pair", "no hypothesis passed the alignment score");
  result.seconds = timer.seconds();
  return result;
}

}  // namespace rpk::recognition
