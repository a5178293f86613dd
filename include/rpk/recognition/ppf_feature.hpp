#pragma once
// Point pair feature of Drost, Ulrich, Navab and Ilic 2010 ("Model globally, match locally: efficient and
// robust 3D object recognition", CVPR): for two oriented points (m1, n1), (m2, n2) with d = m2 - m1,
// F = (|d|, angle(n1, d), angle(n2, d), angle(n1, n2)) (Eq. 1), its quantized hash key, and the angle alpha
// that rotates m2 about the x axis of the local frame of (m1, n1) into the half-plane y > 0, z = 0 (Sec. 3.3).
#include <array>
#include <cstdint>
#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"

namespace rpk::recognition {

/// The four components of F (Eq. 1): distance [unit], then three angles [rad] in [0, pi].
struct PpfFeature {
  float distance = 0.0f;
  float angle_n1_d = 0.0f;
  float angle_n2_d = 0.0f;
  float angle_n1_n2 = 0.0f;
};

/// F of (p1, n1), (p2, n2); normals must be unit. Returns false when the points coincide.
bool ppf_feature(const Vector3f& p1, const Vector3f& n1, const Vector3f& p2, const Vector3f& n2, PpfFeature& out);

/// Quantization of F: distance step (tau_d * diameter) and angle step (2 pi / angle_bins).
struct PpfQuantization {
  float distance_step = 0.0f;  ///< [unit]
  float angle_step = 0.0f;     ///< [rad]
  int distance_bins = 0;       ///< keys cover distances up to distance_bins * distance_step
  int angle_bins_half = 0;     ///< bins per angle of [0, pi]
  /// Dense key space size (distance_bins * angle_bins_half^3).
  std::uint32_t key_count() const;
  /// Key of a feature; returns false when the distance is beyond distance_bins.
  bool key(const PpfFeature& f, std::uint32_t& out) const;
};

/// Makes a quantization for a model of `diameter` with tau_d = distance_fraction and `angle_bins` over 2 pi.
PpfQuantization make_ppf_quantization(double diameter, double distance_fraction, int angle_bins);

/// Rigid transform T_g of Sec. 3.3 moving p to the origin and rotating n onto the +x axis.
Isometry3d ppf_local_frame(const Vector3f& p, const Vector3f& n);

/// alpha of the second point: the rotation about x that brings T_g * p2 into the half-plane y > 0, z = 0,
/// in (-pi, pi]. `R_g` / `t_g` are the float rotation and translation of ppf_local_frame(p1, n1).
float ppf_alpha(const Eigen::Matrix3f& R_g, const Vector3f& t_g, const Vector3f& p2);

}  // namespace rpk::recognition
