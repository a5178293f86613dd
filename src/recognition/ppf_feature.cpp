// Point pair feature, its quantized key and the alpha angle (Drost, Ulrich, Navab and Ilic 2010, "Model
// globally, match locally", CVPR: Eq. (1) and Sec. 3.3).
#include "rpk/recognition/ppf_feature.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include "rpk/core/error.hpp"

namespace rpk::recognition {
namespace {

float angle_between(const Vector3f& a, const Vector3f& b) {
  // atan2 of |a x b| and a . b is accurate near 0 and pi, unlike acos.
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

bool ppf_feature(const Vector3f& p1, const Vector3f& n1, const Vector3f& p2, const Vector3f& n2, PpfFeature& out) {
  const Vector3f d = p2 - p1;
  const float len = d.norm();
  if (!(len > 0.0f)) return false;
  out.distance = len;  // Eq. (1): F = (|d|, angle(n1, d), angle(n2, d), angle(n1, n2))
  out.angle_n1_d = angle_between(n1, d);
  out.angle_n2_d = angle_between(n2, d);
  out.angle_n1_n2 = angle_between(n1, n2);
  return true;
}

std::uint32_t PpfQuantization::key_count() const {
  return std::uint32_t(distance_bins) * std::uint32_t(angle_bins_half) * std::uint32_t(angle_bins_half) *
         std::uint32_t(angle_bins_half);
}

bool PpfQuantization::key(const PpfFeature& f, std::uint32_t& out) const {
  const int db = int(f.distance / distance_step);
  if (db < 0 || db >= distance_bins) return false;
  auto a = [&](float x) { return std::clamp(int(x / angle_step), 0, angle_bins_half - 1); };
  const std::uint32_t B = std::uint32_t(angle_bins_half);
  out = ((std::uint32_t(db) * B + std::uint32_t(a(f.angle_n1_d))) * B + std::uint32_t(a(f.angle_n2_d))) * B +
        std::uint32_t(a(f.angle_n1_n2));
  return true;
}

PpfQuantization make_ppf_quantization(double diameter, double distance_fraction, int angle_bins) {
  if (!(diameter > 0.0) || !std::isfinite(diameter))
    throw InvalidArgument("ppf quantization: diameter must be finite and > 0 (got " + std::to_string(diameter) + ")");
  if (!(distance_fraction > 0.0) || distance_fraction > 1.0)
    throw InvalidArgument("ppf quantization: distance_fraction (tau_d) must be in (0, 1] (got " +
                          std::to_string(distance_fraction) + ")");
  if (angle_bins < 4 || angle_bins > 360)
    throw InvalidArgument("ppf quantization: angle_bins must be in [4, 360] (got " + std::to_string(angle_bins) + ")");
  PpfQuantization q;
  q.distance_step = float(distance_fraction * diameter);
  q.distance_bins = int(std::ceil(1.0 / distance_fraction)) + 1;  // every pair distance is <= the diameter
  q.angle_step = float(2.0 * std::numbers::pi / angle_bins);
  q.angle_bins_half = (angle_bins + 1) / 2;
  return q;
}

Isometry3d ppf_local_frame(const Vector3f& p, const Vector3f& n) {
  Isometry3d T = Isometry3d::Identity();
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(n.cast<double>(), Eigen::Vector3d::UnitX());
  T.linear() = q.toRotationMatrix();
  T.translation() = -(T.linear() * p.cast<double>());
  return T;
}

float ppf_alpha(const Eigen::Matrix3f& R_g, const Vector3f& t_g, const Vector3f& p2) {
  const Vector3f q = R_g * p2 + t_g;
  // Rotation about +x by alpha maps (y, z) to (y cos - z sin, y sin + z cos); z' = 0 with y' > 0.
  return std::atan2(-q.z(), q.y());
}

}  // namespace rpk::recognition
