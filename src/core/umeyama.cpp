// Umeyama (1991) closed-form similarity / rigid alignment, Eq. (40)-(42) of the paper.
#include "rpk/core/umeyama.hpp"

#include <Eigen/SVD>

#include "rpk/core/error.hpp"

namespace rpk {

Eigen::Isometry3d SimilarityTransform3::rigid() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation;
  T.translation() = translation;
  return T;
}

namespace {
template <int D>
bool umeyama_impl(std::span<const Eigen::Matrix<double, D, 1>> src, std::span<const Eigen::Matrix<double, D, 1>> dst,
                  bool with_scale, const double* weights, std::size_t num_weights, Eigen::Matrix<double, D, D>& R,
                  Eigen::Matrix<double, D, 1>& t, double& s) {
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;
  if (src.size() != dst.size()) throw InvalidArgument("umeyama: source and destination sizes differ");
  if (weights && num_weights != src.size()) throw InvalidArgument("umeyama: weight count differs from point count");
  if (src.size() < std::size_t(D)) return false;
  double wsum = 0;
  Vec mu_s = Vec::Zero(), mu_d = Vec::Zero();
  for (std::size_t i = 0; i < src.size(); ++i) {
    const double w = weights ? weights[i] : 1.0;
    wsum += w;
    mu_s += w * src[i];
    mu_d += w * dst[i];
  }
  if (!(wsum > 0)) return false;
  mu_s /= wsum;
  mu_d /= wsum;
  Mat cov = Mat::Zero();
  double var_s = 0;
  for (std::size_t i = 0; i < src.size(); ++i) {
    const double w = weights ? weights[i] : 1.0;
    const Vec a = src[i] - mu_s, b = dst[i] - mu_d;
    cov += w * b * a.transpose();
    var_s += w * a.squaredNorm();
  }
  cov /= wsum;
  var_s /= wsum;
  if (var_s < 1e-18) return false;
  Eigen::JacobiSVD<Mat> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec sv = svd.singularValues();
  // Rank check: in 3D two non-zero singular values are enough (planar sets are fine), one is not.
  if (sv(D - 2) < 1e-12 * std::max(1.0, sv(0))) return false;
  Mat S = Mat::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(D - 1, D - 1) = -1;  // Eq. (43)
  R = svd.matrixU() * S * svd.matrixV().transpose();
  s = with_scale ? (sv.asDiagonal() * S).trace() / var_s : 1.0;  // Eq. (42)
  t = mu_d - s * R * mu_s;                                          // Eq. (41)
  return true;
}
}  // namespace

std::optional<SimilarityTransform3> umeyama(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                                            bool with_scale, const std::vector<double>* weights) {
  return umeyama(std::span<const Eigen::Vector3d>(src), std::span<const Eigen::Vector3d>(dst), with_scale,
                 weights ? std::span<const double>(*weights) : std::span<const double>());
}

std::optional<SimilarityTransform3> umeyama(std::span<const Eigen::Vector3d> src, std::span<const Eigen::Vector3d> dst,
                                            bool with_scale, std::span<const double> weights) {
  SimilarityTransform3 T;
  if (!umeyama_impl<3>(src, dst, with_scale, weights.empty() ? nullptr : weights.data(), weights.size(), T.rotation,
                       T.translation, T.scale))
    return std::nullopt;
  return T;
}

std::optional<SimilarityTransform2> umeyama(const std::vector<Eigen::Vector2d>& src, const std::vector<Eigen::Vector2d>& dst,
                                            bool with_scale, const std::vector<double>* weights) {
  SimilarityTransform2 T;
  if (!umeyama_impl<2>(std::span<const Eigen::Vector2d>(src), std::span<const Eigen::Vector2d>(dst), with_scale,
                       weights ? weights->data() : nullptr, weights ? weights->size() : 0, T.rotation, T.translation, T.scale))
    return std::nullopt;
  return T;
}

}  // namespace rpk
