#pragma once
// Global-reference-frame (GRF) matching for plane-like parts (thesis seed 003, chapter 3). Training: the
// model's large planar faces (clusters of dominant normals, split by plane offset) with the directions of
// their boundary line segments. Detection: the scene's planar patches with their boundary edge directions
// (grf_patches.hpp); each (scene patch, model face, edge-direction pair) gives the frame alignment
// R = F_scene F_model^T of the two GRFs (edge, normal x edge, normal), the plane offsets fix the
// translation along the normal and the patch's extent along the two in-plane axes (aligned at either end
// or centred, so a partly occluded face still lands on its visible edges) fixes the rest. The poses are
// clustered, refined by ICP and selected with the code shared with the vector-pair and PPF detectors
// (src/recognition/internal). Returns the same DetectResult as detect_vector_pairs.
#include <cstdint>
#include <string>
#include <vector>
#include "rpk/core/parallel.hpp"
#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/core/triangle_mesh.hpp"
#include "rpk/recognition/grf_patches.hpp"
#include "rpk/recognition/grf_strategy.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"

namespace rpk::recognition {

struct GrfTrainSettings {
  DominantNormalSettings normals;   ///< normal clusters (faces) and the dominant-normal rate
  double min_face_fraction = 0.15;  ///< faces smaller than this x the largest face are not used
  int max_faces = 6;                ///< largest planar faces kept
  double offset_gap = 0.02;         ///< triangles of one normal cluster on planes further apart than this x diameter are separate faces
  LineDirectionSettings directions; ///< face edge-direction histogram
  double model_voxel = 0.025;       ///< refinement points: voxel of the surface samples, fraction of the diameter
  int surface_samples = 8000;       ///< surface samples before the voxel grid
  int min_model_points = 30;        ///< fewer refinement points: InvalidArgument
  double flatness_limit = 0.01;     ///< sqrt(smallest / largest PCA eigenvalue) below this: degenerate (flat)
  std::uint64_t seed = 1;
};

/// One planar face of the model (model frame).
struct GrfFace {
  Vector3f normal = Vector3f::UnitZ();    ///< outward unit normal
  float offset = 0.0f;                    ///< normal . x on the face
  double area = 0.0;                      ///< [model unit^2]
  std::vector<Vector3f> edge_directions;  ///< dominant boundary line directions, strongest first (may be empty)
  std::vector<Vector3f> vertices;         ///< corners of the face's triangles (extent of the face)
};

struct GrfModel {
  std::string name;
  double diameter = 0.0;                  ///< [model unit] bounding-box diagonal
  Vector3f centroid = Vector3f::Zero();   ///< [model unit] mean of the refinement points
  double dominant_normal_rate = 0.0;      ///< grf_strategy.hpp
  PointCloud cloud;                       ///< refinement points with outward unit normals
  std::vector<GrfFace> faces;             ///< largest first
};

/// Model from a mesh (oriented outward). Throws InvalidArgument for an empty / too small mesh, a flat
/// (zero-thickness) mesh, or a model without a planar face (not plane-like: use vector pairs).
GrfModel train_grf_model(const TriangleMesh& mesh, const std::string& name, const GrfTrainSettings& settings = {});

struct GrfDetectSettings {
  Vector3f sensor_position = Vector3f::Zero();  ///< [scene unit] sensor centre (normal orientation, facing test)
  double scene_voxel = 0.025;       ///< scene voxel, fraction of the smallest model diameter
  int normal_neighbors = 15;        ///< k of the scene PCA normals
  PlanarPatchSettings patches;      ///< scene planar patches (spacing is set from scene_voxel)
  double min_patch_area = 0.05;     ///< patches smaller than this x a face's area are not matched to it
  double extent_tolerance = 0.15;   ///< a patch longer than (1 + this) x the face along an axis is not that face
  double full_extent = 0.85;        ///< a patch at least this x the face along an axis is centred, else also end-aligned
  double merged_extent = 2.5;       ///< a patch longer and larger than the face, but at most this x as long along an axis, is
                                    ///< taken for faces of parts side by side merged into one patch: end-aligned only (1 = off)
  int fallback_directions = 6;      ///< a patch or face without edge directions is tried at this many in-plane angles over pi
  double cluster_translation = 0.1; ///< pose clustering translation radius, fraction of the diameter
  double cluster_rotation = 0.35;   ///< [rad] pose clustering rotation radius
  int max_hypotheses = 25;          ///< clusters refined (ICP + support) per model, at least ...
  /// ... this x the scene's planar patches, at most 4 x max_hypotheses. Each patch is a face of at most one
  /// part; a bin of 30 parts (54 patches) left L-brackets unhypothesised with 25. 0 = always max_hypotheses.
  double hypotheses_per_patch = 2.0;
  double duplicate_distance = 0.05; ///< [fraction of the diameter] a cluster whose model points all lie within this of the
                                    ///< model surface under a heavier cluster is a duplicate (a symmetric part's rotated copy)
  double inlier_distance = 2.0;     ///< support gate in scene voxels
  double inlier_normal_angle = 0.6; ///< [rad] support normal gate
  int icp_iterations = 30;
  double icp_start_distance = 0.1;  ///< ICP gate at the first iteration, fraction of the diameter (at least 3 voxels)
  double min_score = 0.35;          ///< supported / facing model points to accept
  int min_support = 25;             ///< supported model points to accept
  double nms_distance = 0.4;        ///< [fraction of the smaller diameter] centre distance of duplicates (without verification)
  bool remove_dominant_plane = true;  ///< drop bin structure (floor, walls: large RANSAC planes) before matching
  double plane_distance = 1.0;      ///< plane inlier gate in scene voxels
  double plane_min_fraction = 0.02; ///< planes with fewer inliers (share of the scene) end the search
  double plane_min_extent = 1.5;    ///< the floor must span more than this x the largest diameter (internal/bin_structure.hpp)
  int max_planes = 8;               ///< RANSAC planes examined
  double floor_penetration = 0.1;   ///< [fraction of the diameter] poses reaching deeper below the bin floor are dropped
  bool verify_hypotheses = true;    ///< choose the consistent, collision-free subset (hypothesis_verification.hpp)
  double verification_weight = 0.3; ///< w of the verification cost (collision vs scene consistency)
  double min_reported_visibility = 0.15;  ///< as DetectSettings::min_reported_visibility
  /// Verified detections with more pixels hidden behind a surface flush with their own visible face
  /// (HypothesisVerificationResult::flush_hidden_pixels) than this share of their explained pixels are not
  /// reported; strategy switching has its own (SwitchingSettings::max_flush_hidden_share). 30-part bins: 6 of
  /// 14 phantom hex nuts above 0.2, one true nut (visibility 0.23). 0.15 since verification closes splat gaps:
  /// a box sunk flush into the floor explains more pixels filled, and its share fell from above 0.25 to 0.18.
  /// Infinity = off.
  double max_flush_hidden_share = 0.15;
  std::uint64_t seed = 1;           ///< RANSAC and annealing seed
  double unit_ratio_limit = 100.0;  ///< scene / model size ratio beyond this: InvalidArgument (units)
  ParallelSettings parallel;
};

/// Throws InvalidArgument on a scene with fewer than 10 finite points, no models, an untrained model, or
/// scene / model sizes that differ by more than unit_ratio_limit (mismatched units). A scene without
/// planar patches gives no detections and a message. DetectResult::triplets counts (patch, face) pairs
/// aligned and `matches` the frame alignments voted.
DetectResult detect_grf(const PointCloud& scene, const std::vector<GrfModel>& models, const GrfDetectSettings& settings = {});

}  // namespace rpk::recognition
