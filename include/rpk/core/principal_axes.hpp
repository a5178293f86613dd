#pragma once
// Principal axes of a point set: its mean and the eigen decomposition of its covariance. Shared by the model
// checks of training (how flat a model is) and the rotational-symmetry test of recognition.
#include "rpk/core/point_cloud.hpp"

namespace rpk {

struct PrincipalAxes {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d variances = Eigen::Vector3d::Zero();  ///< ascending, >= 0
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();   ///< unit columns, in the order of `variances`
};

/// Of the cloud's positions; an empty cloud gives the defaults.
PrincipalAxes principal_axes(const PointCloud& cloud);

}  // namespace rpk
