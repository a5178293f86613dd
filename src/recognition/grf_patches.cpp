// Planar patches and boundary line directions for GRF matching (thesis seed 003, chapter 3, Fig. 3.4):
// region growing on normals from the flattest points, a boundary test by the widest angular gap among a
// point's in-plane neighbours, local 2D PCA line fits of boundary points, and the peaks of their
// orientation histogram over [0, pi).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>
#include <Eigen/Eigenvalues>
#include "rpk/core/error.hpp"
#include "rpk/recognition/grf_patches.hpp"

namespace rpk::recognition {
namespace {

// In-plane orthonormal basis (a, b) with a x b = n.
void plane_basis(const Vector3f& n, Vector3f& a, Vector3f& b) {
  a = n.unitOrthogonal();
  b = n.cross(a);
}

}  // namespace

std::vector<Vector3f> dominant_line_directions(const Vector3f& normal_in, const std::vector<Vector3f>& directions,
                                               const std::vector<float>& weights, const LineDirectionSettings& s) {
  if (s.angle_bins < 4) throw InvalidArgument("dominant_line_directions: angle_bins must be >= 4 (got " + std::to_string(s.angle_bins) + ")");
  if (directions.size() != weights.size())
    throw InvalidArgument("dominant_line_directions: " + std::to_string(directions.size()) + " directions but " +
                          std::to_string(weights.size()) + " weights");
  const Vector3f n = normal_in.normalized();
  Vector3f a, b;
  plane_basis(n, a, b);
  const int B = s.angle_bins;
  const double pi = std::numbers::pi;
  std::vector<double> h(std::size_t(B), 0.0);
  std::vector<Eigen::Vector2d> doubled(std::size_t(B), Eigen::Vector2d::Zero());  // sum of w (cos 2 theta, sin 2 theta)
  for (std::size_t i = 0; i < directions.size(); ++i) {
    const Vector3f d = directions[i] - n.dot(directions[i]) * n;  // in-plane part
    if (d.norm() < 1e-6f || !(weights[i] > 0.0f)) continue;
    double theta = std::atan2(double(d.dot(b)), double(d.dot(a)));
    if (theta < 0.0) theta += pi;
    if (theta >= pi) theta -= pi;
    const std::size_t bin = std::size_t(std::clamp(int(theta / pi * B), 0, B - 1));
    h[bin] += double(weights[i]);
    doubled[bin] += double(weights[i]) * Eigen::Vector2d(std::cos(2.0 * theta), std::sin(2.0 * theta));
  }
  // Circular [1 2 1] smoothing (orientation wraps at pi).
  std::vector<double> hs(std::size_t(B), 0.0);
  auto at = [&](const std::vector<double>& v, int i) { return v[std::size_t(((i % B) + B) % B)]; };
  for (int i = 0; i < B; ++i) hs[std::size_t(i)] = 0.25 * at(h, i - 1) + 0.5 * at(h, i) + 0.25 * at(h, i + 1);
  const double top = *std::max_element(hs.begin(), hs.end());
  if (!(top > 0.0)) return {};
  std::vector<std::pair<double, double>> peaks;  // (height, angle)
  for (int i = 0; i < B; ++i) {
    const double l = at(hs, i - 1), c = at(hs, i), r = at(hs, i + 1);
    if (!(c > l && c >= r) || c < s.peak_ratio * top) continue;
    // Peak orientation: mean of the doubled angles of the raw segments in the peak's three bins.
    const Eigen::Vector2d m = doubled[std::size_t((i + B - 1) % B)] + doubled[std::size_t(i)] + doubled[std::size_t((i + 1) % B)];
    double theta = m.norm() > 0.0 ? 0.5 * std::atan2(m.y(), m.x()) : (double(i) + 0.5) * pi / B;
    if (theta < 0.0) theta += pi;
    peaks.push_back({c, theta});
  }
  std::stable_sort(peaks.begin(), peaks.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  std::vector<double> kept;
  for (const auto& [height, theta] : peaks) {
    if (int(kept.size()) >= s.max_directions) break;
    bool near = false;
    for (double k : kept) {
      double d = std::abs(theta - k);
      d = std::min(d, pi - d);
      near |= d < s.min_separation;
    }
    if (!near) kept.push_back(theta);
  }
  std::vector<Vector3f> out;
  for (double theta : kept) out.push_back((float(std::cos(theta)) * a + float(std::sin(theta)) * b).normalized());
  return out;
}

std::vector<PlanarPatch> extract_planar_patches(const PointCloud& cloud, const KdTree& tree, const PlanarPatchSettings& s) {
  if (!(s.spacing > 0.0f)) throw InvalidArgument("extract_planar_patches: spacing must be > 0 (got " + std::to_string(s.spacing) + ")");
  if (!cloud.has_normals()) throw InvalidArgument("extract_planar_patches: the cloud needs one normal per point");
  if (s.neighbors < 3) throw InvalidArgument("extract_planar_patches: neighbors must be >= 3 (got " + std::to_string(s.neighbors) + ")");
  const std::size_t n = cloud.size();
  const float cos_angle = float(std::cos(s.normal_angle));
  const float plane_gate = float(s.plane_distance) * s.spacing;
  const float link = float(s.link_distance) * s.spacing;
  const float link2 = link * link;
  // Seeds: flattest points first (PCA surface variation when present), ties in index order.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  if (cloud.has_curvatures())
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) { return cloud.curvatures[x] < cloud.curvatures[y]; });
  const NeighborLists nbl = tree.knn_self(std::size_t(s.neighbors));
  std::vector<int> label(n, -1);
  std::vector<std::vector<std::uint32_t>> regions;
  std::vector<std::uint32_t> stack;
  for (std::uint32_t seed : order) {
    if (label[seed] >= 0 || !cloud.normals[seed].allFinite()) continue;
    const Vector3f ns = cloud.normals[seed], ps = cloud.positions[seed];
    const int id = int(regions.size());
    std::vector<std::uint32_t> region{seed};
    label[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::uint32_t k = stack.back();
      stack.pop_back();
      for (std::size_t j = nbl.offsets[k]; j < nbl.offsets[k + 1]; ++j) {
        const std::uint32_t q = nbl.indices[j];
        if (label[q] >= 0 || nbl.squared_distances[j] > link2) continue;
        const Vector3f& nq = cloud.normals[q];
        if (!nq.allFinite() || nq.dot(ns) < cos_angle || std::abs(ns.dot(cloud.positions[q] - ps)) > plane_gate) continue;
        label[q] = id;
        region.push_back(q);
        stack.push_back(q);
      }
    }
    regions.push_back(std::move(region));
  }

  std::vector<PlanarPatch> patches;
  std::vector<Neighbor> nb;
  const float r_boundary = float(s.boundary_radius) * s.spacing, r_line = float(s.line_radius) * s.spacing;
  for (std::size_t id = 0; id < regions.size(); ++id) {
    auto& idx = regions[id];
    if (int(idx.size()) < s.min_points) continue;
    std::sort(idx.begin(), idx.end());
    PlanarPatch p;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero(), nsum = Eigen::Vector3d::Zero();
    for (auto i : idx) {
      mean += cloud.positions[i].cast<double>();
      nsum += cloud.normals[i].cast<double>();
    }
    mean /= double(idx.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (auto i : idx) {
      const Eigen::Vector3d d = cloud.positions[i].cast<double>() - mean;
      C += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    Eigen::Vector3d normal = es.eigenvectors().col(0);
    if (normal.dot(nsum) < 0.0) normal = -normal;
    p.normal = normal.normalized().cast<float>();
    p.centroid = mean.cast<float>();
    p.offset = p.normal.dot(p.centroid);
    p.area = double(idx.size()) * double(s.spacing) * double(s.spacing);
    Vector3f a, b;
    plane_basis(p.normal, a, b);
    // Boundary points: the widest angular gap among in-plane neighbours of the same patch.
    std::vector<char> boundary(n, 0);
    std::vector<std::uint32_t> bpts;
    std::vector<double> ang;
    for (auto i : idx) {
      tree.radius(cloud.positions[i], r_boundary, nb);
      ang.clear();
      for (const auto& x : nb) {
        if (x.index == i || label[x.index] != int(id)) continue;
        const Vector3f d = cloud.positions[x.index] - cloud.positions[i];
        ang.push_back(std::atan2(double(d.dot(b)), double(d.dot(a))));
      }
      bool is_boundary = ang.size() < 3;
      if (!is_boundary) {
        std::sort(ang.begin(), ang.end());
        double gap = ang.front() + 2.0 * std::numbers::pi - ang.back();
        for (std::size_t k = 1; k < ang.size(); ++k) gap = std::max(gap, ang[k] - ang[k - 1]);
        is_boundary = gap > s.boundary_gap;
      }
      if (is_boundary) {
        boundary[i] = 1;
        bpts.push_back(i);
      }
    }
    p.boundary_points = bpts.size();
    // Local line segments through boundary points (2D PCA of boundary neighbours).
    std::vector<Vector3f> dirs;
    std::vector<float> weights;
    for (auto i : bpts) {
      tree.radius(cloud.positions[i], r_line, nb);
      Eigen::Vector2d m2 = Eigen::Vector2d::Zero();
      std::vector<Eigen::Vector2d> q2;
      for (const auto& x : nb) {
        if (!boundary[x.index] || label[x.index] != int(id)) continue;
        const Vector3f d = cloud.positions[x.index] - cloud.positions[i];
        q2.emplace_back(double(d.dot(a)), double(d.dot(b)));
        m2 += q2.back();
      }
      if (q2.size() < 5) continue;
      m2 /= double(q2.size());
      Eigen::Matrix2d C2 = Eigen::Matrix2d::Zero();
      for (const auto& q : q2) C2 += (q - m2) * (q - m2).transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> e2(C2);
      const double l_small = e2.eigenvalues()(0), l_large = e2.eigenvalues()(1);
      if (!(l_large > 0.0) || l_small > s.line_linearity * l_large) continue;
      const Eigen::Vector2d u = e2.eigenvectors().col(1);
      dirs.push_back((float(u.x()) * a + float(u.y()) * b).normalized());
      weights.push_back(1.0f);
    }
    p.edge_directions = dominant_line_directions(p.normal, dirs, weights, s.directions);
    p.indices = std::move(idx);
    patches.push_back(std::move(p));
  }
  std::stable_sort(patches.begin(), patches.end(), [](const PlanarPatch& x, const PlanarPatch& y) { return x.indices.size() > y.indices.size(); });
  return patches;
}

}  // namespace rpk::recognition
