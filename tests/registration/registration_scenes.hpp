#pragma once
// Ground-truthed registration pairs generated in code: a closed bumpy blob (a sphere with radial
// sinusoidal bumps) seen as two partial views cropped by half-spaces, and an organized depth-image
// surface for projective association. Exact normals from the parametrization; colours are a smooth
// function of position. Fixed seeds.
#include <cstdint>

#include "rpk/core/camera.hpp"
#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"

namespace rpk::test {

/// Points on the bumpy blob r(theta, phi) = 1 + 0.12 sin(3 theta) cos(4 phi) + 0.08 cos(5 theta + phi)
/// (scene size ~2 m), with exact outward normals and position-dependent colours, kept where
/// p . view_dir >= -crop (a visibility half-space), plus Gaussian noise of `sigma` [m] on positions.
PointCloud bumpy_blob_view(std::size_t n, const Eigen::Vector3d& view_dir, double crop, double sigma, std::uint64_t seed);

struct RegistrationPair {
  PointCloud source;        ///< in the source frame
  PointCloud target;        ///< in the target frame
  Isometry3d T_target_source;  ///< ground truth
  double scene_size = 2.0;  ///< [m]
};

/// Two partial views of the blob, `angle_deg` apart, the source moved by T_gt^-1.
RegistrationPair blob_pair(std::size_t n_source, std::size_t n_target, double view_angle_deg, double sigma,
                           const Isometry3d& T_target_source, std::uint64_t seed = 7);

/// An organized target: a smooth wavy surface at ~2 m depth seen by `camera` (every pixel valid except a
/// band of NaN pixels), and a source sampled at random sub-pixel positions of the same surface, moved by
/// T_gt^-1 and noised.
RegistrationPair depth_surface_pair(const PinholeCamera& camera, std::size_t n_source, double sigma,
                                    const Isometry3d& T_target_source, std::uint64_t seed = 11);

/// Rotation error [deg] and translation error [m] of `estimate` against `truth`.
double rotation_error_deg(const Isometry3d& estimate, const Isometry3d& truth);
double translation_error(const Isometry3d& estimate, const Isometry3d& truth);

}  // namespace rpk::test
