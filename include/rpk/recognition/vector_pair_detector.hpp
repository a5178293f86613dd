#pragma once
// Detection of trained vector-pair models in a scene cloud (thesis seed 003, chapter 2): curvature-reduced
// scene points S* (Eq. 2.8), triplet search on spheres of radius l1, l2, hash lookup of the quantized
// descriptor, pose from two orthonormal frames (Eq. 2.9-2.10), translation voting + rotation clustering,
// visibility-aware alignment score counting only model points that face the sensor (Eq. 2.15-2.17),
// ICP refinement and non-maximum suppression.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>
#include "rpk/core/parallel.hpp"
#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/recognition/vector_pair_model.hpp"

namespace rpk::recognition {

struct DetectSettings {
  Vector3f sensor_position = Vector3f::Zero();  ///< [scene unit] sensor centre (normals and facing test)
  double scene_voxel = 0.025;     ///< scene voxel, fraction of the smallest model diameter
  int normal_neighbors = 15;
  double min_curvature = 0.0;       ///< S* (Eq. 2.8): surface variation lambda0 / sum at least this ...
  double curvature_fraction = 0.5;  ///< ... and within this top fraction of scene points by curvature
  int max_reference_points = 300;   ///< P points used (evenly strided over S*), at least ...
  /// ... this x (scene points / smallest model's points), at most 4 x max_reference_points. 300 points leave
  /// a hex nut in a bin of 15 parts with a handful or none; scenes of up to 300 / 90 = 3.3 parts' worth
  /// (the bunny scans, the milk carton, small bins) keep 300. 0 = always max_reference_points.
  double reference_points_per_model_area = 90.0;
  int candidates_per_shell = 20;   ///< Q1 scene candidates per P
  int q2_per_q1 = 1;                ///< Q2 candidates (at angle theta) per (P, Q1)
  double max_occurrence = 0.25;     ///< model pairs with Ph(v) / max Ph above this are not matched (Eq. 2.7)
  bool weight_by_bucket = false;    ///< vote weight 1 / bucket size (else 1 per hash hit)
  int max_bucket = 16;              ///< model pairs per descriptor key at most (frequent keys thinned evenly)
  double translation_cell = 0.125;  ///< voting cell, fraction of the diameter
  /// Heaviest translation cells (with neighbours) passed to rotation clustering, times the hypotheses per
  /// model over max_hypotheses (below): a bin of 15 parts gets up to 160. With 40 the votes of flanges
  /// lying flat between the others never reached clustering (vector pairs alone, medium bins: 81 of 109).
  int voting_cells = 40;
  double rotation_cluster = 0.35;   ///< [rad] rotation clustering radius
  /// [fraction of the diameter] a model whose cloud, turned about a principal axis, stays within this of
  /// itself is a solid of revolution (internal/rotation_symmetry.hpp): its votes are turned about the axis
  /// to one canonical pose before clustering. 0 = off.
  double symmetry_tolerance = 0.03;
  /// A refined pose of a model with an axis of revolution is slid along the axis to where the most of its
  /// points are supported (internal::RefinementSettings::axis): ICP does not hold a cylinder along its axis.
  bool axial_search = true;
  /// With axial_search, every model with an axis of revolution is also tried on the scene axis of every
  /// candidate of such a model, either way along it (internal/axis_seeds.hpp): a stepped shaft whose own
  /// matches lay a step off or end for end, or missed it, is found on the axis of the shaft matched on it.
  bool axis_seeds = true;
  /// Likewise a flat model (its thinnest principal axis under a quarter of its widest, in standard deviation:
  /// the flange) is slid within its plane (internal::RefinementSettings::plane_normal).
  bool planar_search = true;
  int max_hypotheses = 25;          ///< clusters verified per model, at least ...
  /// ... this x (scene points / model points) (both on the scene's voxel grid: how many parts' worth of
  /// surface the scene holds), at most 4 x max_hypotheses. A bin of 15 parts needs more clusters per model
  /// than a scene of one or two; 0 = always max_hypotheses. Strategy switching, for bins, takes 15
  /// (SwitchingSettings::vector_pairs); 15 here cost the milk carton 0.052 -> 0.066 s, under 5x PCL's time.
  double hypotheses_per_model_area = 5.0;
  int max_hypotheses_per_location = 3;  ///< clusters kept whose centres lie within location_radius of each other
  double location_radius = 0.25;    ///< fraction of the diameter
  double inlier_distance = 2.0;     ///< support gate in scene voxels
  double inlier_normal_angle = 0.6; ///< [rad] support normal gate
  int icp_iterations = 15;           ///< coarse-stage ICP iterations (wrong poses slide along planes and never converge; 30 gave the same detections)
  double icp_start_distance = 0.1;  ///< ICP gate at the first iteration, fraction of the diameter (at least 3 scene voxels) ...
  double icp_distance_shrink = 0.85;  ///< ... times this per iteration, down to 3 scene voxels
  int icp_coarse_points = 150;      ///< ICP first on this many facing model points, then 3 iterations on up to 400 (0 = all at once)
  bool icp_point_to_plane = true;   ///< else point-to-point (does not slide along flat, L-shaped faces)
  double min_score = 0.35;          ///< supported / facing model points to accept
  int min_support = 25;             ///< supported model points to accept, and at least ...
  /// ... this x the model's points. Hex nuts on the few visible pixels of flanges that are almost hidden
  /// (visibility 0.09-0.12, never detected themselves) had 10-12 % of their points supported, true ones with
  /// visibility above 0.25 at least ~20 %. 0 = min_support alone.
  double min_support_fraction = 0.15;
  /// Cluster poses with fewer than this x min_support points supported (at twice the gate) are dropped
  /// before ICP; 0 = refine every cluster (coarse cluster poses, 0.2-0.3 D off, often converge under ICP).
  double initial_support_fraction = 0.0;
  double nms_distance = 0.4;        ///< [fraction of the smaller diameter] centre distance of duplicates (without verification)
  bool remove_dominant_plane = true;  ///< drop bin structure (floor, rims reaching the outline, walls) before matching
  double plane_distance = 1.0;      ///< plane inlier gate in scene voxels
  double plane_min_fraction = 0.02; ///< planes with fewer inliers (share of the scene) end the search
  double plane_min_extent = 1.5;    ///< the floor must span more than this x the largest diameter (internal/bin_structure.hpp)
  int max_planes = 8;               ///< RANSAC planes examined
  bool verify_hypotheses = true;    ///< choose the consistent, collision-free subset (hypothesis_verification.hpp)
  double verification_weight = 0.3; ///< w of the verification cost (collision vs scene consistency)
  /// Verified detections that show less of their model than this (share of its points on the measured
  /// surface, HypothesisVerificationResult::visibility) are not reported: a part that hidden cannot be
  /// picked, and its pose rests on a few patches (30-part bins: 21 of 66 wrong detections, none of a part
  /// above the evaluation's visibility 0.25). 0 = report all. Without verification there is no estimate.
  double min_reported_visibility = 0.15;
  /// As GrfDetectSettings::max_flush_hidden_share. Off here: with vector pairs alone on medium bins, 0.2 cost
  /// 1-3 visible parts in 60 bins (the joint selection of strategy switching takes the GRF detector's setting).
  double max_flush_hidden_share = std::numeric_limits<double>::infinity();
  /// Second look, with verification on: in a scene of more than second_look_parts parts' worth of the smallest
  /// model (scene points / model points on the scene's grid), the scene points within this x the diameter of
  /// a verified first-pass detection's surface are left out and the vector pairs run again on the rest. Its
  /// candidates need second_look_support x their model's points supported (0.1 let hex nuts on the uncovered
  /// rims of flanges through); verification then chooses among both passes' candidates. In a bin of 15 parts,
  /// flanges lying flat between others were outvoted in the first pass. Scenes of up to 4 parts' worth (small
  /// bins, the bunny scans, the milk carton) keep one pass. 0 = one pass.
  double second_look_gate = 0.05;
  double second_look_parts = 4.0;
  double second_look_support = 0.15;
  std::uint64_t seed = 1;           ///< RANSAC and annealing seed
  /// Bin floor known from another detector's grid as (n, d), n toward the sensor: its points are the floor
  /// (strategy switching passes the GRF detector's). NaN = find it. On the hex nut's 1 mm grid a bin of 30
  /// parts offers sloping heaps as planes before its floor, which was never found.
  Eigen::Vector4f floor = Eigen::Vector4f::Constant(std::numeric_limits<float>::quiet_NaN());
  double unit_ratio_limit = 100.0;  ///< scene / model size ratio beyond this: InvalidArgument (units)
  ParallelSettings parallel;
};

struct Detection {
  std::string model;
  int model_index = 0;
  Isometry3d T_scene_model = Isometry3d::Identity();
  double score = 0.0;          ///< supported / facing model points after ICP (Eq. 2.15-2.17)
  int support = 0;             ///< supported model points
  int votes = 0;               ///< pair matches in the winning cluster
  /// estimate of the share of the part the sensor sees: with verification its model points on the measured
  /// surface (HypothesisVerificationResult::visibility, as the simulator's ground truth counts); without, = score
  double visibility = 0.0;
  double icp_rmse = 0.0;       ///< [scene unit]
  Isometry3d T_scene_model_initial = Isometry3d::Identity();  ///< cluster pose before ICP refinement
  int explained_pixels = 0;    ///< scene range-image pixels explained (hypothesis verification; 0 when off)
};

struct DetectResult {
  std::vector<Detection> detections;  ///< after NMS, best score first
  std::vector<int> pick_order;        ///< indices into detections, most exposed (visibility, height) first
  std::size_t scene_points = 0;       ///< after downsampling
  std::size_t reference_points = 0;   ///< |S*| used
  std::size_t plane_points_removed = 0;  ///< bin structure (floor, wall) points dropped
  /// The bin floor found with the bin structure: n . p + d = 0 as (n, d), n toward the sensor; NaN = none.
  Eigen::Vector4f floor = Eigen::Vector4f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::size_t triplets = 0;           ///< scene triplets (P, Q1, Q2) described, over all models
  std::size_t matches = 0;            ///< hash hits over all models
  std::size_t candidates_verified = 0;  ///< hypotheses given to verification (0 when off)
  double verification_seconds = 0.0;
  /// [s] where the time went (vector pairs and PPF): downsampling, bin structure and normals; triplet / pair
  /// search, hash lookup and voting; pose clustering; ICP refinement and scoring (verification above)
  double preparation_seconds = 0.0, matching_seconds = 0.0, clustering_seconds = 0.0, refinement_seconds = 0.0;
  double seconds = 0.0;
  std::string message;                ///< e.g. "no detections: ..."
};

/// Throws InvalidArgument on an empty scene, no models, or scene/model sizes that differ by more than
/// unit_ratio_limit (mismatched units, e.g. model in mm and scene in m).
DetectResult detect_vector_pairs(const PointCloud& scene, const std::vector<VectorPairModel>& models,
                                 const DetectSettings& settings = {});

/// Average distance of model points under two poses (ADD), and the symmetric variant (ADD-S: nearest point).
double add_error(const PointCloud& model, const Isometry3d& T_est, const Isometry3d& T_gt);
double adds_error(const PointCloud& model, const Isometry3d& T_est, const Isometry3d& T_gt);

}  // namespace rpk::recognition
