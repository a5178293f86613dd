#pragma once
// Scoring and ICP refinement of one pose hypothesis, shared by the vector-pair detector (thesis seed 003,
// visibility-aware alignment, Eq. 2.15-2.17) and the PPF baseline: only model points whose normal faces
// the sensor are expected in the scene; a facing point is supported when a scene point lies within the
// gate with a compatible normal. Refinement: support at twice the gate, point-to-plane / point-to-point
// ICP (rpk::registration::icp) of the facing model points, support again.
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>
#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/registration/icp.hpp"
#include "rpk/registration/registration_target.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition::internal {

struct Support {
  int facing = 0;     ///< model points facing the sensor (Eq. 2.16)
  int supported = 0;  ///< of those, confirmed by a scene point
};

struct SupportSettings {
  Vector3f sensor_position = Vector3f::Zero();  ///< [scene unit]
  float gate = 0.0f;                 ///< [scene unit] scene point distance
  float cos_normal = 0.8f;           ///< normal agreement cos(angle) at least this ...
  bool ignore_normal_sign = false;   ///< ... on |n_scene . n_model| (else the signed dot product)
};

/// Eq. (2.16): a model point at p with normal n (scene frame) is expected in the scene only when it faces
/// the sensor; back-facing and grazing points are not.
inline bool faces_sensor(const Vector3f& p, const Vector3f& n, const Vector3f& sensor_position) {
  return n.dot((sensor_position - p).normalized()) > 0.1f;
}

/// Indices of the model points (outward normals, model frame) that face the sensor at pose T.
std::vector<std::size_t> facing_indices(const PointCloud& model, const Isometry3d& T, const Vector3f& sensor_position);

/// Support of `model` (points with outward normals, model frame) at pose T. Appends the facing model
/// point indices to facing_idx when given. `tree` is built over `scene`, which has normals.
Support facing_support(const PointCloud& model, const Isometry3d& T, const KdTree& tree, const PointCloud& scene,
                       const SupportSettings& settings, std::vector<std::size_t>* facing_idx = nullptr);

/// The scene a hypothesis is scored and refined against.
struct ScoringScene {
  const PointCloud& cloud;  ///< with normals toward the sensor
  const KdTree& tree;       ///< over cloud
  const registration::RegistrationTarget& target;  ///< over cloud, with normals
};

struct RefinementSettings {
  SupportSettings support;
  registration::IcpSettings icp;     ///< initial_guess and num_threads are set per hypothesis
  bool keep_initial_if_better = false;  ///< keep T0 when it is supported better than the ICP result
  double min_score = 0.35;           ///< supported / facing to accept
  int min_support = 25;              ///< supported points to accept
  /// Before ICP, T0 needs this share of min_support within twice the gate. Coarse cluster poses (vector
  /// pairs: often 0.2-0.3 D off) still converge under ICP, so that detector sets 0 (ICP always runs).
  double initial_support_fraction = 0.5;
  /// Coarse-to-fine ICP: the gate schedule runs on at most coarse_points evenly strided facing points (a
  /// hundred or two fix a coarse pose as well as all of them), then fine_iterations at the final gate on
  /// at most fine_points. 0 = one ICP on every facing point.
  int coarse_points = 0;
  int coarse_check_iterations = 8;  ///< the coarse score is checked after this many iterations too
  int fine_points = 400;
  int fine_iterations = 3;
  /// After coarse_check_iterations and between the stages, a hypothesis whose coarse points score below
  /// this share of min_score is dropped: later iterations move a pose by a fraction of the gate and do not
  /// double its support.
  double coarse_reject_fraction = 0.5;
  /// Unit axis of revolution of the model (model frame), or null. Where a solid of revolution is a plain
  /// cylinder ICP does not hold it along its axis, and cluster poses of a stepped shaft lay a step (12-25 mm)
  /// off. After ICP the pose is slid along the axis, up to slide_reach each way in steps of the support
  /// gate, to the offset with the most supported points, and ICP runs once more from there.
  const Eigen::Vector3d* axis = nullptr;
  /// Unit normal of a flat model's plane (model frame), or null (used when `axis` is null). On a flat face
  /// ICP does not hold a part within its plane either: vector-pair poses of flanges stayed 3-40 mm off in
  /// their plane, with 7-16 % of their points on the part. The pose is slid within that plane, coarse then
  /// fine, to the offset with the most supported points, and ICP runs once more from there.
  const Eigen::Vector3d* plane_normal = nullptr;
  /// [model unit] how far the slide reaches each way (along the axis, or along both directions of the plane);
  /// 0 = no slide. Per model: half its extent along the axis, a quarter of its radius in the plane.
  double slide_reach = 0.0;
  /// With `axis`, T0 is slid along it too (support gate x 2) before ICP. Cluster poses of stepped shafts lay
  /// a step off and 2-5 degrees tilted; ICP from there tilted them further (a step edge pulls the axis) and
  /// the slide after ICP, along the tilted axis, found no better offset.
  bool slide_before_icp = false;
};

/// What every detector derives from its own settings (inlier_distance in scene voxels, inlier_normal_angle,
/// icp_iterations, min_score, min_support, sensor_position): support gate and normal test, ICP iterations,
/// point-to-plane cost, acceptance. Gate schedule and the rest are each detector's.
template <class DetectorSettings>
RefinementSettings refinement_settings_from(const DetectorSettings& s, float voxel_size) {
  RefinementSettings r;
  r.support.sensor_position = s.sensor_position;
  r.support.gate = float(s.inlier_distance * voxel_size);
  r.support.cos_normal = float(std::cos(s.inlier_normal_angle));
  r.icp.cost = registration::IcpCost::point_to_plane;
  r.icp.max_iterations = s.icp_iterations;
  // A pose is judged at 0.1 D; moving it by a hundredth of a voxel changes nothing but the time.
  r.icp.translation_tolerance = 0.01 * voxel_size;
  r.icp.rotation_tolerance = 1e-4;
  r.min_score = s.min_score;
  r.min_support = s.min_support;
  return r;
}

/// Scores T0 (gate x 2), refines it by ICP on the facing model points and scores again. Fills
/// T_scene_model, T_scene_model_initial, support, score, visibility (= score) and icp_rmse of `out`;
/// returns false (out untouched otherwise) when the hypothesis is rejected.
bool refine_hypothesis(const PointCloud& model, const Isometry3d& T0, const ScoringScene& scene,
                       const RefinementSettings& settings, Detection& out);

/// T moved along the model's `axis` (model frame) to the offset where `points` (model frame) are supported
/// most under `s`: offsets up to `reach` each way, one support gate apart; T itself when no offset does better.
Isometry3d slid_along_axis(const PointCloud& points, const Isometry3d& T, const Eigen::Vector3d& axis, double reach,
                           const ScoringScene& scene, const SupportSettings& s);

/// A clustered pose of one model and the votes behind it.
struct Hypothesis {
  Isometry3d T_scene_model = Isometry3d::Identity();
  int votes = 0;
};

/// refine_hypothesis for every hypothesis (in parallel, one ICP per task); the accepted ones as
/// detections of model `name` / `model_index`, in hypothesis order (independent of the thread count).
std::vector<Detection> refine_hypotheses(const PointCloud& model, const std::string& name, int model_index,
                                         const std::vector<Hypothesis>& hypotheses, const ScoringScene& scene,
                                         const RefinementSettings& settings, int num_threads);

}  // namespace rpk::recognition::internal
