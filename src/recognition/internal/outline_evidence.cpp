// Outline evidence for hypothesis verification (outline_evidence.hpp).
#include "recognition/internal/outline_evidence.hpp"

#include <algorithm>
#include <limits>
#include "rpk/core/principal_axes.hpp"

namespace rpk::recognition::internal {

float principal_thickness(const PointCloud& cloud) {
  const PrincipalAxes pa = principal_axes(cloud);
  double thinnest = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& p : cloud.positions) {
      const double x = pa.axes.col(a).dot(p.cast<double>() - pa.mean);
      lo = std::min(lo, x), hi = std::max(hi, x);
    }
    thinnest = std::min(thinnest, hi - lo);
  }
  return float(thinnest);
}

OutlineCount count_outline(const RangeImage& img, const PointCloud& model, const Eigen::Matrix3f& R, const Vector3f& t,
                           const KdTree& tree, float spacing, float tol, const HypothesisVerificationSettings& s) {
  OutlineCount out;
  struct Drawn {
    float u, v, z;
    std::size_t k;
    bool face;  // toward the sensor within outline_min_facing: its outline counts
  };
  std::vector<Drawn> drawn;
  float umin = 1e30f, umax = -1e30f, vmin = 1e30f, vmax = -1e30f, zmin = 1e30f;
  for (std::size_t k = 0; k < model.size(); ++k) {
    const Vector3f p = R * model.positions[k] + t, nn = R * model.normals[k];
    float u, v, z;
    if (!img.project(p, u, v, z)) continue;
    zmin = std::min(zmin, z);
    const Vector3f to_sensor = s.sensor_position - p;
    const float facing = nn.dot(to_sensor) / std::max(1e-12f, to_sensor.norm() * nn.norm());
    if (!(facing > 0.0f)) continue;
    drawn.push_back({u, v, z, k, facing >= float(s.outline_min_facing)});
    umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
  }
  if (drawn.empty()) return out;
  const int margin = s.outline_gap + s.outline_closing + 2;
  const float r_max = std::max(0.5f, float(s.outline_splat_radius) * spacing * img.f / std::max(1e-6f, zmin)) + 1.0f;
  const int u0 = int(std::floor(umin - r_max)) - margin, v0 = int(std::floor(vmin - r_max)) - margin;
  const int w = int(std::ceil(umax + r_max)) + margin - u0 + 1, h = int(std::ceil(vmax + r_max)) + margin - v0 + 1;
  if (w <= 0 || h <= 0 || std::size_t(w) * std::size_t(h) > 4000000u) return out;
  std::vector<const Drawn*> point(std::size_t(w) * std::size_t(h), nullptr);  // the nearest drawn point per pixel
  for (const Drawn& d : drawn) {
    const float r = std::max(0.5f, float(s.outline_splat_radius) * spacing * img.f / d.z);
    for (int iv = int(std::floor(d.v - r)); iv <= int(std::floor(d.v + r)); ++iv)
      for (int iu = int(std::floor(d.u - r)); iu <= int(std::floor(d.u + r)); ++iu) {
        const float du = float(iu) + 0.5f - d.u, dv = float(iv) + 0.5f - d.v;
        const int lu = iu - u0, lv = iv - v0;
        if (du * du + dv * dv > r * r || lu < 0 || lv < 0 || lu >= w || lv >= h) continue;
        const std::size_t l = std::size_t(lv) * std::size_t(w) + std::size_t(lu);
        if (!point[l] || d.z < point[l]->z) point[l] = &d;
      }
  }
  // Closing (dilate, then erode, by a square of outline_closing pixels) fills the holes left between sparse or
  // randomly placed points and keeps the outline.
  std::vector<char> mask(point.size());
  for (std::size_t l = 0; l < point.size(); ++l) mask[l] = point[l] != nullptr;
  auto square_filter = [&](bool dilate) {
    const int c = s.outline_closing;
    std::vector<char> tmp(mask.size());
    for (int pass = 0; pass < 2; ++pass) {  // rows, then columns
      for (int lv = 0; lv < h; ++lv)
        for (int lu = 0; lu < w; ++lu) {
          bool any = false, all = true;
          for (int k = -c; k <= c; ++k) {
            const int au = pass == 0 ? lu + k : lu, av = pass == 0 ? lv : lv + k;
            const bool on =
                au >= 0 && av >= 0 && au < w && av < h && mask[std::size_t(av) * std::size_t(w) + std::size_t(au)];
            any = any || on;
            all = all && on;
          }
          tmp[std::size_t(lv) * std::size_t(w) + std::size_t(lu)] = dilate ? any : all;
        }
      mask.swap(tmp);
    }
  };
  square_filter(true);
  square_filter(false);
  auto drawn_at = [&](int lu, int lv) {
    return lu >= 0 && lv >= 0 && lu < w && lv < h && mask[std::size_t(lv) * std::size_t(w) + std::size_t(lu)];
  };
  static constexpr int kSteps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  const float flush_step = float(s.outline_flush_step) * tol;
  for (int lv = 0; lv < h; ++lv)
    for (int lu = 0; lu < w; ++lu) {
      const std::size_t l = std::size_t(lv) * std::size_t(w) + std::size_t(lu);
      const int gu = lu + u0, gv = lv + v0;
      if (!point[l] || !point[l]->face || gu < 0 || gv < 0 || gu >= img.width || gv >= img.height) continue;
      const std::size_t g = std::size_t(gv) * std::size_t(img.width) + std::size_t(gu);
      if (!std::isfinite(img.depth[g]) || img.background[g] || std::abs(point[l]->z - img.depth[g]) > tol) continue;
      const int gap = s.outline_gap;
      for (const auto& d : kSteps) {
        bool clear = true;  // nothing drawn up to one pixel past the sample
        for (int k = 1; k <= gap + 1 && clear; ++k) clear = !drawn_at(lu + k * d[0], lv + k * d[1]);
        const int iu = gu - gap * d[0], iv = gv - gap * d[1];
        if (!clear || iu < 0 || iv < 0 || iu >= img.width || iv >= img.height) continue;
        // The measured face, extrapolated from as far inside the outline as the sample lies beyond it (the
        // model's normals are blended at its edges, and its depth is off by the pose error).
        const float inside = img.depth[std::size_t(iv) * std::size_t(img.width) + std::size_t(iu)];
        const int li = (lv - gap * d[1]) * w + lu - gap * d[0];
        if (!std::isfinite(inside) || li < 0 || std::size_t(li) >= point.size() || !point[std::size_t(li)] ||
            !(std::abs(point[std::size_t(li)]->z - inside) <= tol))
          continue;
        const int qu = gu + gap * d[0], qv = gv + gap * d[1];
        if (qu < 0 || qv < 0 || qu >= img.width || qv >= img.height) continue;
        const int q = qv * img.width + qu;
        const float dq = img.depth[std::size_t(q)];
        if (!std::isfinite(dq)) continue;
        const float drop = dq - (2.0f * img.depth[g] - inside);  // > 0: behind the face's continuation
        if (drop < -flush_step) continue;                         // in front of it: occluded
        Neighbor nb;  // the part's own surface beyond its outline (a hollow's far wall): no evidence
        if (tree.nearest(R.transpose() * (img.unproject(q, dq) - t), nb) &&
            std::sqrt(nb.squared_distance) < float(s.own_surface_gate) * spacing)
          continue;
        ++out.samples;
        if (drop <= flush_step) ++out.flush;
      }
    }
  return out;
}

}  // namespace rpk::recognition::internal
