#pragma once
// Pinhole camera with optional Brown-Conrady distortion (k1, k2, p1, p2, k3, as in OpenCV), and the
// two conversions every RGB-D system needs: depth image -> cloud, and cloud -> pixels.
// ICL-NUIM's TUM-layout files use a negative fy; that is allowed here and handled by the math.
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "rpk/core/image.hpp"
#include "rpk/core/point_cloud.hpp"

namespace rpk {

struct PinholeCamera {
  int width = 640;
  int height = 480;
  double fx = 525.0;  ///< [px]
  double fy = 525.0;  ///< [px], may be negative (ICL-NUIM)
  double cx = 319.5;  ///< [px]
  double cy = 239.5;  ///< [px]
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;  ///< distortion, OpenCV order

  bool has_distortion() const { return k1 != 0.0 || k2 != 0.0 || p1 != 0.0 || p2 != 0.0 || k3 != 0.0; }
  /// Throws InvalidArgument on non-positive size, zero or non-finite focal length.
  void validate() const;

  /// Pixel of a camera-frame point (z forward); nullopt behind the camera. Applies distortion.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_camera) const;
  /// Camera-frame point at metric depth z along pixel (u, v). Removes distortion (iteratively).
  Eigen::Vector3d back_project(double u, double v, double z) const;
  /// Normalized image coordinates of a distorted pixel (undistortion by fixed-point iteration).
  Eigen::Vector2d undistort_normalized(double u, double v) const;

  /// Common presets.
  static PinholeCamera tum_fr1();   ///< TUM fr1 (freiburg1) RGB intrinsics
  static PinholeCamera tum_fr2();   ///< TUM fr2
  static PinholeCamera tum_fr3();   ///< TUM fr3
  static PinholeCamera icl_nuim();  ///< ICL-NUIM in TUM layout (fy = -480)
  static PinholeCamera kinect_default();  ///< 525 / 525 / 319.5 / 239.5
};

struct BackProjectSettings {
  double depth_scale = 5000.0;  ///< raw units per metre (TUM / ICL: 5000, Redwood: 1000)
  double min_depth = 0.0;       ///< [m] closer returns are dropped
  double max_depth = 10.0;      ///< [m] farther returns are dropped
  bool organized = false;       ///< keep the image grid: invalid pixels become NaN points
  int stride = 1;               ///< take every stride-th pixel in u and v
};

/// Depth image (raw 16-bit) to a camera-frame cloud. Colours are attached when `color` is given
/// and has the depth image's size (registered RGB-D).
PointCloud back_project(const DepthImage16& depth, const PinholeCamera& camera, const BackProjectSettings& settings = {},
                        const ColorImage* color = nullptr);
/// Metric depth image to a camera-frame cloud.
PointCloud back_project(const DepthImage& depth_m, const PinholeCamera& camera, const BackProjectSettings& settings = {},
                        const ColorImage* color = nullptr);

struct ProjectedPoint {
  std::size_t index;  ///< index in the cloud
  double u, v;        ///< [px]
  double depth;       ///< [m] z in the camera frame
};

/// Project cloud points (given in the world frame) into a camera at T_camera_world; keeps points in
/// front of the camera that land inside the image.
std::vector<ProjectedPoint> project(const PointCloud& cloud_world, const PinholeCamera& camera,
                                    const Eigen::Isometry3d& T_camera_world = Eigen::Isometry3d::Identity());

}  // namespace rpk
