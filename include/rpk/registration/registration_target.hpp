#pragma once
// RegistrationTarget: the target-side preprocessing of ICP (k-d tree, normals, per-point covariances,
// colour gradients, the pixel grid of an organized cloud) computed once and reused across calls, e.g. by
// frame-to-model tracking. Covariances follow Segal et al. 2009 ("Generalized-ICP", RSS): the local PCA
// covariance with its eigenvalues replaced by (epsilon, 1, 1). Colour gradients follow Park, Zhou and
// Koltun 2017 ("Colored point cloud registration revisited", ICCV), Eq. (10): the gradient of the
// intensity in each point's tangent plane, fitted by least squares over its neighbours.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "rpk/core/camera.hpp"
#include "rpk/core/point_cloud.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::registration {

struct RegistrationTargetSettings {
  bool need_normals = false;          ///< point-to-plane, symmetric, coloured, degeneracy analysis
  bool need_covariances = false;      ///< generalized ICP
  bool need_color_gradients = false;  ///< coloured ICP (needs colours)
  bool estimate_normals = false;      ///< compute normals when needed and absent; false: throw if absent
  int normal_neighbors = 20;          ///< k for normal estimation and colour-gradient fits
  int covariance_neighbors = 20;      ///< k for GICP covariances
  double covariance_epsilon = 1e-3;   ///< smallest regularized eigenvalue (unitless, others are 1)
  std::optional<PinholeCamera> camera;  ///< intrinsics of an organized target (projective association)
  int num_threads = 0;                ///< 0 = all
};

class RegistrationTarget {
 public:
  /// Copies the finite points of `cloud` and computes what `settings` asks for. Throws InvalidArgument on
  /// an empty cloud, non-finite points in an unorganized cloud, or missing normals / colours that are
  /// needed and may not be estimated. Organized clouds may hold NaN points (invalid pixels).
  explicit RegistrationTarget(const PointCloud& cloud, const RegistrationTargetSettings& settings = {});
  ~RegistrationTarget();
  RegistrationTarget(RegistrationTarget&&) noexcept;
  RegistrationTarget& operator=(RegistrationTarget&&) noexcept;

  /// The finite target points (with the attributes that were given or computed).
  const PointCloud& cloud() const { return cloud_; }
  const KdTree& tree() const { return *tree_; }
  std::size_t size() const { return cloud_.size(); }
  bool has_normals() const { return cloud_.has_normals(); }
  bool has_covariances() const { return !covariances_.empty(); }
  bool has_color_gradients() const { return !color_gradients_.empty(); }
  /// Regularized GICP covariances, one per point (empty when not computed).
  const std::vector<Eigen::Matrix3f>& covariances() const { return covariances_; }
  /// Per-point intensity (mean of RGB) and its tangent-plane gradient (empty when not computed).
  const std::vector<float>& intensities() const { return intensities_; }
  const std::vector<Eigen::Vector3f>& color_gradients() const { return color_gradients_; }
  /// Organized targets with a camera: index into cloud() per pixel (v * width + u), -1 = no point.
  bool has_pixel_grid() const { return !pixel_to_index_.empty(); }
  const std::vector<std::int32_t>& pixel_to_index() const { return pixel_to_index_; }
  const std::optional<PinholeCamera>& camera() const { return camera_; }
  const RegistrationTargetSettings& settings() const { return settings_; }

 private:
  PointCloud cloud_;
  std::unique_ptr<KdTree> tree_;
  std::vector<Eigen::Matrix3f> covariances_;
  std::vector<float> intensities_;
  std::vector<Eigen::Vector3f> color_gradients_;
  std::vector<std::int32_t> pixel_to_index_;
  std::optional<PinholeCamera> camera_;
  RegistrationTargetSettings settings_;
};

/// GICP covariances of `cloud` (Segal 2009): k-NN PCA with eigenvalues replaced by (epsilon, 1, 1).
/// `normals_out`, when given, receives the smallest-eigenvalue directions.
std::vector<Eigen::Matrix3f> gicp_covariances(const PointCloud& cloud, const KdTree& tree, int k, double epsilon,
                                              int num_threads, std::vector<Eigen::Vector3f>* normals_out = nullptr);

/// Intensity gradients in the tangent planes (Park 2017, Eq. (10)); needs colours and normals.
std::vector<Eigen::Vector3f> color_gradients(const PointCloud& cloud, const KdTree& tree, const std::vector<float>& intensity,
                                             int k, int num_threads);

/// Per-point intensity of a coloured cloud: (r + g + b) / 3.
std::vector<float> color_intensities(const PointCloud& cloud);

}  // namespace rpk::registration
