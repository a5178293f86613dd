#pragma once
// Crop box: keep the points inside an (optionally posed) box, or outside it with invert.
#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

#include "rpk/core/point_cloud.hpp"

namespace rpk {

struct CropBoxSettings {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(-1.0f);  ///< [m] box corner in the box frame
  Eigen::Vector3f max = Eigen::Vector3f::Constant(1.0f);   ///< [m] box corner in the box frame
  Eigen::Isometry3d T_cloud_box = Eigen::Isometry3d::Identity();  ///< pose of the box frame in the cloud frame
  bool invert = false;  ///< keep the points outside instead
};

struct CropResult {
  PointCloud cloud;
  std::vector<std::size_t> kept_indices;  ///< input index of each output point, ascending
  std::size_t num_input = 0;
  std::size_t num_non_finite = 0;  ///< NaN / Inf input points, never kept
};

/// Boundary points (on a face) count as inside. Throws InvalidArgument if min > max on an axis.
CropResult crop_box(const PointCloud& cloud, const CropBoxSettings& settings);

}  // namespace rpk
