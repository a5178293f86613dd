#pragma once
// Detection of trained vector-pair models in a scene cloud (thesis seed 003, chapter 2): curvature-reduced
// scene points S* (Eq. 2.8), triplet search on spheres of radius l1, l2, hash lookup of the quantized
// descriptor, pose from two orthonormal frames (Eq. 2.9-2.10), translation voting + rotation clustering,
// visibility-aware alignment score counting only model points that face the sensor (Eq. 2.15-2.17),
// ICP refinement and non-maximum suppression.
#include <cstdint>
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
  int max_reference_points = 1000;  ///< P points used (evenly strided over S*)
  int candidates_per_shell = 40;   ///< Q1 scene candidates per P
  int q2_per_q1 = 4;                ///< Q2 candidates (at angle theta) per (P, Q1)
  double translation_cell = 0.125;  ///< voting cell, fraction of the diameter
  double rotation_cluster = 0.35;   ///< [rad] rotation clustering radius
  int max_hypotheses = 25;          ///< clusters verified per model
  double inlier_distance = 2.0;     ///< support gate in scene voxels
  double inlier_normal_angle = 0.6; ///< [rad] support normal gate
  int icp_iterations = 30;
  double min_score = 0.35;          ///< supported / facing model points to accept
  int min_support = 25;             ///< supported model points to accept
  double nms_distance = 0.4;        ///< [fraction of the smaller diameter] centre distance of duplicates
  bool remove_dominant_plane = true;  ///< drop the bin floor (RANSAC plane) before matching
  double plane_distance = 1.0;      ///< plane inlier gate in scene voxels
  double plane_min_fraction = 0.2;  ///< remove the plane only when it holds this share of the scene
  std::uint64_t seed = 1;           ///< RANSAC seed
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
  double visibility = 0.0;     ///< estimate: fraction of the sensor-facing model points the scene confirms (= score)
  double icp_rmse = 0.0;       ///< [scene unit]
};

struct DetectResult {
  std::vector<Detection> detections;  ///< after NMS, best score first
  std::vector<int> pick_order;        ///< indices into detections, most exposed (visibility, height) first
  std::size_t scene_points = 0;       ///< after downsampling
  std::size_t reference_points = 0;   ///< |S*| used
  std::size_t plane_points_removed = 0;  ///< dominant-plane (floor) points dropped
  std::size_t triplets = 0;           ///< scene triplets (P, Q1, Q2) described, over all models
  std::size_t matches = 0;            ///< hash hits over all models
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
