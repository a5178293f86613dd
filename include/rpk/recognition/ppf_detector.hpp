#pragma once
// Point pair feature (PPF) recognition baseline, Drost, Ulrich, Navab and Ilic 2010 ("Model globally,
// match locally: efficient and robust 3D object recognition", CVPR). The model is a hash table from the
// quantized feature F = (|d|, angle(n1, d), angle(n2, d), angle(n1, n2)) of every ordered model point pair
// to (first point, alpha_m). In the scene every k-th downsampled point is a reference point; its pairs
// vote in a 2D accumulator over (model point, alpha) (Sec. 3.3), the peaks give poses, which are clustered
// (shared pose clustering, Sec. 3.4), refined by ICP (rpk::registration::icp) and scored by sensor-facing
// support as in the vector-pair detector. Returns the same DetectResult as detect_vector_pairs.
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>
#include "rpk/core/parallel.hpp"
#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/core/triangle_mesh.hpp"
#include "rpk/recognition/ppf_feature.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"

namespace rpk::recognition {

struct PpfTrainSettings {
  double distance_fraction = 0.05;  ///< tau_d: sampling and distance step, fraction of the diameter
  int angle_bins = 30;              ///< n_angle: angle step 2 pi / angle_bins
  int surface_samples = 8000;       ///< uniform surface samples of a mesh before the tau_d sampling
  int normal_neighbors = 15;        ///< cloud without normals: k of the PCA normals
  int min_points = 100;             ///< fewer input points: InvalidArgument
  int min_model_points = 20;        ///< fewer points after the tau_d sampling: InvalidArgument
  double flatness_limit = 0.01;     ///< sqrt(smallest / largest PCA eigenvalue) below this: degenerate (flat)
  std::uint64_t seed = 1;           ///< surface sampling seed
  ParallelSettings parallel;
};

/// One hash entry: the first point of a model pair and its alpha_m [rad].
struct PpfEntry {
  std::uint32_t point = 0;
  float alpha = 0.0f;
};

struct PpfModel {
  static constexpr std::uint32_t kVersion = 1;  ///< `.rpkp` file format version
  std::string name;
  double diameter = 0.0;          ///< [model unit] bounding-box diagonal of the model points
  double distance_fraction = 0.0; ///< tau_d used
  int angle_bins = 0;             ///< n_angle used
  PpfQuantization quantization;
  Vector3f centroid = Vector3f::Zero();  ///< [model unit] mean of the model points
  PointCloud cloud;               ///< tau_d-sampled model points with outward unit normals (model frame)
  /// Hash table, dense over quantization.key_count(): entries of key k are entries[offsets[k] .. offsets[k+1]).
  std::vector<std::uint32_t> offsets;
  std::vector<PpfEntry> entries;
  std::size_t pairs() const { return entries.size(); }
};

/// Model from a mesh (oriented outward, surface-sampled with triangle normals, tau_d-sampled).
/// Throws InvalidArgument for empty / too small / flat (degenerate) models.
PpfModel train_ppf_model(const TriangleMesh& mesh, const std::string& name, const PpfTrainSettings& settings = {});
/// Model from a cloud; normals are used when present (assumed outward), else estimated by PCA, made
/// consistent and flipped to point away from the centroid. Same errors as the mesh version.
PpfModel train_ppf_model(const PointCloud& cloud, const std::string& name, const PpfTrainSettings& settings = {});

/// `.rpkp`: binary, magic "RPKP", version (PpfModel::kVersion), little-endian payload (parameters,
/// quantization, model points with normals, hash table), end marker. Atomic write (rpk::io::AtomicFile).
void write_ppf_model(const std::filesystem::path& path, const PpfModel& model);
/// Throws IoError on a missing / unreadable file and ParseError naming the file on a wrong magic, another
/// version, a truncated or an inconsistent file (hash table offsets, point indices).
PpfModel read_ppf_model(const std::filesystem::path& path);

struct PpfDetectSettings {
  Vector3f sensor_position = Vector3f::Zero();  ///< [scene unit] sensor centre (normal orientation, facing test)
  double scene_voxel = 0.025;       ///< verification cloud voxel, fraction of the smallest model diameter
  int normal_neighbors = 15;        ///< k of the scene PCA normals (on the verification cloud)
  int reference_stride = 5;         ///< every k-th tau_d-sampled scene point is a reference point (1/5)
  int max_reference_points = 0;     ///< cap after striding (evenly re-strided); 0 = no cap
  int peaks_per_reference = 3;      ///< accumulator peaks turned into pose votes per reference point ...
  double peak_ratio = 0.9;          ///< ... when they hold at least this fraction of the best peak's votes
  double cluster_translation = 0.1; ///< pose clustering translation radius, fraction of the diameter
  double cluster_rotation = 0.35;   ///< [rad] pose clustering rotation radius
  int max_hypotheses = 15;          ///< clusters verified (ICP + support) per model
  double inlier_distance = 2.0;     ///< support gate in verification voxels
  double inlier_normal_angle = 0.6; ///< [rad] support normal gate
  int icp_iterations = 30;
  double min_score = 0.35;          ///< supported / facing model points to accept
  int min_support = 25;             ///< supported model points to accept
  double nms_distance = 0.4;        ///< [fraction of the smaller diameter] centre distance of duplicates (without verification)
  bool remove_dominant_plane = true;  ///< drop bin structure (floor, walls: large RANSAC planes) before matching
  double plane_distance = 1.0;      ///< plane inlier gate in verification voxels
  double plane_min_fraction = 0.02; ///< planes with fewer inliers (share of the scene) end the search
  double plane_min_extent = 1.5;    ///< the floor must span more than this x the largest diameter (internal/bin_structure.hpp)
  int max_planes = 8;               ///< RANSAC planes examined
  /// Choose the consistent, collision-free subset of candidates (hypothesis_verification.hpp). Off by
  /// default so the baseline stays Drost's method plus ICP and support scoring.
  bool verify_hypotheses = false;
  double verification_weight = 0.3; ///< w of the verification cost (collision vs scene consistency)
  double min_reported_visibility = 0.15;  ///< as DetectSettings::min_reported_visibility
  /// as GrfDetectSettings::max_flush_hidden_share; off here, as for the vector pairs alone
  double max_flush_hidden_share = std::numeric_limits<double>::infinity();
  std::uint64_t seed = 1;           ///< RANSAC and annealing seed
  double unit_ratio_limit = 100.0;  ///< scene / model size ratio beyond this: InvalidArgument (units)
  ParallelSettings parallel;
};

/// Throws InvalidArgument on an empty scene, no models, an untrained model, or scene / model sizes that
/// differ by more than unit_ratio_limit (mismatched units). A scene without the object gives no
/// detections and a message.
DetectResult detect_ppf(const PointCloud& scene, const std::vector<PpfModel>& models, const PpfDetectSettings& settings = {});

}  // namespace rpk::recognition
