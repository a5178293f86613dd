#pragma once
// Trained 3D vector-pair models for bin-picking recognition (Akizuki, thesis seed 003, chapter 2):
// a vector pair is three model points P, Q1, Q2 with |PQ1| = l1, |PQ2| = l2 and angle theta between
// PQ1 and PQ2; its descriptor is the three angles between each point's normal and the normal of the
// plane P Q1 Q2 (Eq. 2.1). Training ranks all pairs by the integrated score
// I(v) = w Obs(v) + (1 - w)(1 - Ph(v)) (Eq. 2.28) and keeps the best, spread over the model.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>
#include "rpk/core/parallel.hpp"
#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/core/triangle_mesh.hpp"

namespace rpk::recognition {

struct VectorPairTrainSettings {
  double l1 = 0.0;              ///< [model unit] |PQ1|; 0 = l1_fraction * diameter
  double l2 = 0.0;              ///< [model unit] |PQ2|; 0 = l2_fraction * diameter
  double l1_fraction = 0.45;    ///< of the model diameter (thesis: 24 mm on ~40-50 mm parts)
  double l2_fraction = 0.30;    ///< of the model diameter (thesis: 15 mm)
  double theta = 1.5707963267948966;  ///< [rad] angle between PQ1 and PQ2
  double angle_step = 0.3490658504;   ///< [rad] descriptor quantization (20 deg)
  double shell_tolerance = 0.05;      ///< shell half-width as a fraction of the diameter (0.03 loses sparse scans)
  double theta_tolerance = 0.1;       ///< [rad] accepted |angle(PQ1, PQ2) - theta|
  int surface_samples = 4000;   ///< uniform surface samples of the mesh
  double model_voxel = 0.02;    ///< voxel of the stored model cloud, fraction of the diameter
  double curvature_fraction = 1.0;  ///< keep this top fraction of points by curvature as P candidates
  int max_reference_points = 3000;  ///< P candidates (evenly strided after the curvature reduction)
  int candidates_per_shell = 8;     ///< Q1 / Q2 candidates examined per P
  int viewpoints = 80;          ///< observability views on a Fibonacci sphere (Eq. 2.27)
  double weight = 0.5;          ///< w of Eq. (2.28)
  int max_pairs = 10000;         ///< pairs kept after selection
  int max_pairs_per_cell = 600; ///< spread-out selection: pairs per P grid cell of diameter / 8
  int min_points = 100;         ///< fewer model points: InvalidArgument
  double flatness_limit = 0.01; ///< sqrt(smallest / largest PCA eigenvalue) below this: degenerate (flat)
  std::uint64_t seed = 1;
  ParallelSettings parallel;
};

/// One selected pair: positions and normals of P, Q1, Q2 in the model frame.
struct VectorPair {
  std::array<Vector3f, 3> points;
  std::array<Vector3f, 3> normals;
  std::uint32_t key = 0;      ///< quantized descriptor (a_P + B a_Q1 + B^2 a_Q2)
  float observability = 0.0f; ///< Obs(v) (Eq. 2.27)
  float occurrence = 0.0f;    ///< Ph(v) normalized by the most frequent bin (Eq. 2.7)
  float score = 0.0f;         ///< I(v) (Eq. 2.28)
};

struct VectorPairModel {
  static constexpr std::uint32_t kVersion = 1;
  std::string name;
  double diameter = 0.0;       ///< [model unit] bounding-box diagonal of the model cloud
  double l1 = 0.0, l2 = 0.0;   ///< [model unit]
  double theta = 0.0;          ///< [rad]
  double angle_step = 0.0;     ///< [rad]
  double shell_tolerance = 0.0;   ///< fraction of the diameter
  double theta_tolerance = 0.0;   ///< [rad]
  Vector3f centroid = Vector3f::Zero();
  PointCloud cloud;            ///< downsampled model points with outward normals (scoring, ICP)
  std::vector<float> point_observability;  ///< per cloud point, fraction of views that see it
  std::vector<VectorPair> pairs;
  std::size_t enumerated_pairs = 0;  ///< before selection
  int bins() const;            ///< quantization bins per angle
};

/// Quantized descriptor key of a triplet (Eq. 2.1); returns false when P, Q1, Q2 are collinear.
bool vector_pair_key(const std::array<Vector3f, 3>& p, const std::array<Vector3f, 3>& n, double angle_step,
                     std::uint32_t& key, std::array<float, 3>* angles = nullptr);

/// Model from a closed mesh (surface sampled, normals from the triangles, made outward).
/// Throws InvalidArgument for empty / flat (degenerate) / too small models.
VectorPairModel train_vector_pair_model(const TriangleMesh& mesh, const std::string& name,
                                        const VectorPairTrainSettings& settings = {});
/// Model from a cloud with outward normals (no observability rendering: Obs = 1).
VectorPairModel train_vector_pair_model(const PointCloud& cloud, const std::string& name,
                                        const VectorPairTrainSettings& settings = {});

/// `.rpkm`: binary, magic "RPKM", version, little-endian payload. Atomic write.
void write_vector_pair_model(const std::filesystem::path& path, const VectorPairModel& model);
/// Throws IoError / ParseError on a missing, truncated, corrupt or other-version file.
VectorPairModel read_vector_pair_model(const std::filesystem::path& path);

}  // namespace rpk::recognition
