#pragma once
// Closed-form least-squares alignment of corresponding point sets (Umeyama 1991, "Least-squares
// estimation of transformation parameters between two point patterns"): rotation, translation and
// optionally a uniform scale, minimizing sum_i w_i |dst_i - (s R src_i + t)|^2. Kabsch without scale.
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rpk {

struct SimilarityTransform3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;
  /// The rigid part as an isometry (scale dropped).
  Eigen::Isometry3d rigid() const;
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return scale * (rotation * p) + translation; }
};

struct SimilarityTransform2 {
  Eigen::Matrix2d rotation = Eigen::Matrix2d::Identity();
  Eigen::Vector2d translation = Eigen::Vector2d::Zero();
  double scale = 1.0;
};

/// dst ~ s R src + t. Returns nullopt with fewer than 3 (3D) / 2 (2D) pairs or a degenerate
/// (collinear / coincident) configuration. Weights, when given, must match the point count.
std::optional<SimilarityTransform3> umeyama(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                                            bool with_scale = false, const std::vector<double>* weights = nullptr);
std::optional<SimilarityTransform2> umeyama(const std::vector<Eigen::Vector2d>& src, const std::vector<Eigen::Vector2d>& dst,
                                            bool with_scale = false, const std::vector<double>* weights = nullptr);
/// Same on borrowed arrays (no copies: RANSAC calls this on a few points per hypothesis). Empty
/// `weights` = all ones.
std::optional<SimilarityTransform3> umeyama(std::span<const Eigen::Vector3d> src, std::span<const Eigen::Vector3d> dst,
                                            bool with_scale = false, std::span<const double> weights = {});

}  // namespace rpk
