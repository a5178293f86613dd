// Bin structure removal (see bin_structure.hpp): sequential RANSAC planes over the points not yet
// assigned, connected components of each plane's inliers by a k-d tree radius search, then the floor /
// outline / wall classification of the components (or the older size rule). Shared by detect_vector_pairs,
// detect_ppf and the GRF detector.
#include "bin_structure.hpp"
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include "rpk/core/random.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition::internal {
namespace {

struct Plane {
  Vector3f normal;
  float offset = 0.0f;  // n.p + offset = 0
  std::vector<std::vector<std::size_t>> regions;
};

double extent(const PointCloud& c, const std::vector<std::size_t>& idx) {
  Vector3f lo = c.positions[idx[0]], hi = lo;
  for (std::size_t k : idx) {
    lo = lo.cwiseMin(c.positions[k]);
    hi = hi.cwiseMax(c.positions[k]);
  }
  return double((hi - lo).norm());
}

// Inward edge lines (a, b, c: a u + b v + c >= 0 inside, |(a, b)| = 1) of the 2D convex hull of the
// points (Andrew's monotone chain). For a point inside a convex polygon the distance to its boundary is
// the smallest of the distances to these lines.
std::vector<Eigen::Vector3d> hull_edge_lines(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  std::vector<Eigen::Vector3d> lines;
  if (p.size() < 3) return lines;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {  // lower chain
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {  // upper chain
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);  // counter-clockwise, last point = first point dropped
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d e = h[(i + 1) % h.size()] - h[i];
    if (e.norm() <= 0) continue;
    const Eigen::Vector2d n = Eigen::Vector2d(-e.y(), e.x()).normalized();  // inward for a CCW polygon
    lines.emplace_back(n.x(), n.y(), -n.dot(h[i]));
  }
  return lines;
}

// Points with |n.p + d| <= gate.
std::size_t count_within(const std::vector<float>& x, const std::vector<float>& y, const std::vector<float>& z,
                         const Vector3f& n, float d, float gate) {
  const float nx = n.x(), ny = n.y(), nz = n.z();
  std::uint32_t cnt = 0;
  for (std::size_t i = 0; i < x.size(); ++i) cnt += std::abs(nx * x[i] + ny * y[i] + nz * z[i] + d) <= gate ? 1u : 0u;
  return cnt;
}

}  // namespace

BinStructureResult remove_bin_structure(const PointCloud& scene, const BinStructureSettings& s) {
  BinStructureResult out;
  std::vector<char> removed(scene.size(), 0);
  if (scene.size() >= 10) {
    Rng rng(s.seed);
    const float gate = s.plane_distance;
    const KdTree tree = build_kd_tree(scene);
    std::vector<Neighbor> nb;
    std::vector<char> assigned(scene.size(), 0);
    std::vector<Plane> planes;
    // Up direction (toward the sensor) for the wall test during region growing; refined by the floor below.
    Vector3f centroid = Vector3f::Zero();
    for (const auto& p : scene.positions) centroid += p;
    centroid /= float(scene.size());
    const bool have_sensor = s.sensor_position.allFinite();
    const Vector3f to_sensor = have_sensor ? Vector3f((s.sensor_position - centroid).normalized()) : Vector3f::Zero();
    auto wall_like = [&](const Vector3f& n) {
      return have_sensor && std::abs(n.dot(to_sensor)) <= std::sin(float(s.wall_max_tilt));
    };
    // Walls are seen at grazing angles: their scan rows lie several point spacings apart, so wall regions
    // grow (and touch the rims) with a gap of wall_gap_spacings x the median nearest-neighbour spacing.
    float wall_gap = s.connect_gap;
    if (s.rule == BinStructureRule::outline) {
      std::vector<float> nn;
      Neighbor two[2];
      for (std::size_t i = 0; i < scene.size(); i += std::max<std::size_t>(1, scene.size() / 1000))
        if (tree.knn(scene.positions[i], 2, two) == 2) nn.push_back(std::sqrt(two[1].squared_distance));
      if (!nn.empty()) {
        std::nth_element(nn.begin(), nn.begin() + std::ptrdiff_t(nn.size() / 2), nn.end());
        wall_gap = std::max(wall_gap, float(s.wall_gap_spacings) * nn[nn.size() / 2]);
      }
    }
    std::vector<Neighbor> local(48);
    std::vector<std::size_t> local_free;
    // 1. Sequential RANSAC; every plane's inliers leave the pool, split into connected regions.
    //    Outline rule: after the first plane below min_fraction, up to extra_planes more planes down to
    //    min_extra_fraction (walls seen at a grazing angle hold only 1-2 % of the scene).
    const bool outline = s.rule == BinStructureRule::outline;
    // A floor known from another grid is the first plane (its inliers within known_floor_gates gates, for
    // that grid's error), split into regions like any other.
    const bool known_floor = outline && s.known_floor.allFinite();
    auto add_plane = [&](const Vector3f& n, float d, const std::vector<std::size_t>& pool, float plane_gate) {
      std::vector<char> inlier(scene.size(), 0);
      for (std::size_t i : pool) inlier[i] = std::abs(n.dot(scene.positions[i]) + d) <= plane_gate;
      Plane pl{n, d, {}};
      const float gap = outline && wall_like(n) ? wall_gap : s.connect_gap;
      std::vector<char> seen(scene.size(), 0);
      for (std::size_t i : pool) {
        if (!inlier[i] || seen[i]) continue;
        std::vector<std::size_t> comp{i}, stack{i};
        seen[i] = 1;
        while (!stack.empty()) {
          const std::size_t k = stack.back();
          stack.pop_back();
          tree.radius_unsorted(scene.positions[k], gap, nb);
          for (const auto& x : nb)
            if (inlier[x.index] && !seen[x.index]) {
              seen[x.index] = 1;
              stack.push_back(x.index);
              comp.push_back(x.index);
            }
        }
        pl.regions.push_back(std::move(comp));
      }
      for (std::size_t i : pool)
        if (inlier[i]) assigned[i] = 1;
      planes.push_back(std::move(pl));
    };
    if (known_floor) {
      std::vector<std::size_t> all(scene.size());
      std::iota(all.begin(), all.end(), std::size_t(0));
      add_plane(s.known_floor.head<3>(), s.known_floor[3], all, float(s.known_floor_gates) * gate);
    }
    int small_planes = 0;
    for (int plane = 0; plane < s.max_planes + (outline ? s.extra_planes : 0); ++plane) {
      std::vector<std::size_t> pool;
      for (std::size_t i = 0; i < scene.size(); ++i)
        if (!assigned[i]) pool.push_back(i);
      if (pool.size() < 10) break;
      // The pool's coordinates side by side: the inlier count below is the hot loop (iterations x pool)
      // and vectorizes over contiguous arrays.
      std::vector<float> px(pool.size()), py(pool.size()), pz(pool.size());
      for (std::size_t k = 0; k < pool.size(); ++k) {
        px[k] = scene.positions[pool[k]].x();
        py[k] = scene.positions[pool[k]].y();
        pz[k] = scene.positions[pool[k]].z();
      }
      std::size_t best = 0;
      Vector3f best_n = Vector3f::UnitZ();
      float best_d = 0.0f;
      for (int it = 0; it < s.ransac_iterations; ++it) {
        Vector3f a, b, c;
        if (s.rule == BinStructureRule::size || it % 2 == 0) {
          const auto id = rng.sample_indices(pool.size(), 3);
          a = scene.positions[pool[id[0]]], b = scene.positions[pool[id[1]]], c = scene.positions[pool[id[2]]];
        } else {
          // Local sampling: the second and third point among the first one's unassigned neighbours, so
          // that small planes (a wall seen at a grazing angle: 2-3 % of the scene) are found as well.
          const std::size_t i0 = pool[std::size_t(rng.uniform_int(0, std::int64_t(pool.size()) - 1))];
          const std::size_t got = tree.knn(scene.positions[i0], local.size(), local.data());
          local_free.clear();
          for (std::size_t k = 1; k < got; ++k)
            if (!assigned[local[k].index]) local_free.push_back(local[k].index);
          if (local_free.size() < 2) continue;
          const auto id = rng.sample_indices(local_free.size(), 2);
          a = scene.positions[i0], b = scene.positions[local_free[id[0]]], c = scene.positions[local_free[id[1]]];
        }
        Vector3f n = (b - a).cross(c - a);
        if (n.norm() < 1e-12f) continue;
        n.normalize();
        const float d = -n.dot(a);
        const std::size_t cnt = count_within(px, py, pz, n, d, gate);
        if (cnt > best) {
          best = cnt;
          best_n = n;
          best_d = d;
        }
      }
      const bool small = double(best) < s.min_fraction * double(scene.size());
      if (small && (!outline || ++small_planes > s.extra_planes)) break;
      if (best < 10 || double(best) < (outline ? s.min_extra_fraction : s.min_fraction) * double(scene.size())) break;
      if (!small && plane >= s.max_planes) break;
      add_plane(best_n, best_d, pool, gate);
    }
    out.planes = int(planes.size());

    if (s.rule == BinStructureRule::size) {
      for (const auto& pl : planes)
        for (const auto& r : pl.regions)
          if (extent(scene, r) > s.min_extent)
            for (std::size_t k : r) removed[k] = 1;
    } else if (!planes.empty()) {
      // 2. Floor: facing the sensor, farthest from it, spanning more than min_extent with its regions that
      //    are not patches seen through holes (a floor covered by 15 parts shows only pieces between them).
      //    Without a sensor position: the plane with most inliers (the first found).
      const double patch_extent = s.floor_keep_fraction * s.min_extent;
      int floor = -1;
      // A plane as (n, d) with n toward the sensor (else toward the scene centroid: parts lie above the floor).
      const Vector3f ref = have_sensor ? s.sensor_position : centroid;
      auto oriented = [&](const Plane& pl) {
        const float sign = pl.normal.dot(ref) + pl.offset >= 0.0f ? 1.0f : -1.0f;
        return Eigen::Vector4f(sign * pl.normal.x(), sign * pl.normal.y(), sign * pl.normal.z(), sign * pl.offset);
      };
      if (known_floor) {
        floor = 0;
      } else if (have_sensor) {
        struct Candidate {
          int plane;
          float dist;          // from the sensor
          std::size_t inliers;
        };
        std::vector<Candidate> candidates;
        for (std::size_t p = 0; p < planes.size(); ++p) {
          if (std::abs(planes[p].normal.dot(to_sensor)) < std::cos(float(s.floor_max_tilt))) continue;
          std::vector<std::size_t> pieces;
          std::size_t inliers = 0;
          for (const auto& r : planes[p].regions) {
            inliers += r.size();
            if (extent(scene, r) > patch_extent) pieces.insert(pieces.end(), r.begin(), r.end());
          }
          if (pieces.empty() || extent(scene, pieces) <= s.min_extent) continue;
          const Eigen::Vector4f f = oriented(planes[p]);
          // Points beyond the plane, seen from the sensor: none can be behind the real floor.
          const float beyond = -float(s.floor_below_gates) * gate;
          std::size_t below = 0;
          for (const auto& q : scene.positions) below += f.head<3>().dot(q) + f[3] < beyond;
          if (double(below) > s.floor_below_fraction * double(scene.size())) continue;
          candidates.push_back({int(p), f.head<3>().dot(s.sensor_position) + f[3], inliers});
        }
        // The farthest candidate; of candidates within one gate of it (one surface that RANSAC split into
        // planes a fraction of a degree apart, the floor and a sliver of its edges), the one with most inliers.
        float farthest = -1.0f;
        for (const auto& c : candidates) farthest = std::max(farthest, c.dist);
        std::size_t most = 0;
        for (const auto& c : candidates)
          if (c.dist >= farthest - gate && c.inliers > most) {
            most = c.inliers;
            floor = c.plane;
          }
      } else {
        floor = 0;
      }
      out.floor_plane = floor;
      if (floor >= 0) out.floor = oriented(planes[std::size_t(floor)]);
      Vector3f up = floor >= 0 ? planes[std::size_t(floor)].normal
                               : (have_sensor ? (s.sensor_position - centroid).normalized() : planes[0].normal);
      // The floor's patches smaller than floor_keep_fraction x min_extent are kept: they are seen through
      // holes of parts (a flange's bore and bolt holes), and removing them cost 27 of 44 flanges.
      if (floor >= 0)
        for (const auto& r : planes[std::size_t(floor)].regions)
          if (extent(scene, r) > patch_extent)
            for (std::size_t k : r) removed[k] = 1;
      // 3. Outline: 2D convex hull of the scene seen along the floor normal.
      const Vector3f ax = up.unitOrthogonal(), ay = up.cross(ax);
      std::vector<Eigen::Vector2d> uv(scene.size());
      for (std::size_t i = 0; i < scene.size(); ++i)
        uv[i] = Eigen::Vector2d(double(ax.dot(scene.positions[i])), double(ay.dot(scene.positions[i])));
      const std::vector<Eigen::Vector3d> lines = hull_edge_lines(uv);
      const double margin = double(s.outline_margin > 0.0f ? s.outline_margin : s.connect_gap);
      auto reaches_outline = [&](const std::vector<std::size_t>& r) {
        for (std::size_t k : r)
          for (const auto& l : lines)
            if (l.x() * uv[k].x() + l.y() * uv[k].y() + l.z() <= margin) return true;
        return false;
      };
      // 4. Regions reaching the outline (rims), then walls touching them (or each other), to a fixed point.
      std::vector<char> structure(scene.size(), 0);  // non-floor bin structure found so far
      std::vector<std::pair<std::size_t, std::size_t>> walls;  // (plane, region) candidates
      for (std::size_t p = 0; p < planes.size(); ++p) {
        if (int(p) == floor) continue;
        const bool is_wall = std::abs(planes[p].normal.dot(up)) <= std::sin(float(s.wall_max_tilt));
        for (std::size_t r = 0; r < planes[p].regions.size(); ++r) {
          if (reaches_outline(planes[p].regions[r])) {
            for (std::size_t k : planes[p].regions[r]) structure[k] = 1;
          } else if (is_wall) {
            walls.emplace_back(p, r);
          }
        }
      }
      for (bool changed = true; changed;) {
        changed = false;
        for (auto& [p, r] : walls) {
          if (p == std::size_t(-1)) continue;
          const auto& region = planes[p].regions[r];
          bool touches = false;
          for (std::size_t k = 0; k < region.size() && !touches; ++k) {
            tree.radius_unsorted(scene.positions[region[k]], wall_gap, nb);
            for (const auto& x : nb) touches = touches || structure[x.index];
          }
          if (!touches) continue;
          for (std::size_t k : region) structure[k] = 1;
          p = std::size_t(-1);
          changed = true;
        }
      }
      for (std::size_t i = 0; i < scene.size(); ++i) removed[i] = removed[i] || structure[i];
    }
  }
  for (std::size_t i = 0; i < scene.size(); ++i) {
    if (removed[i])
      ++out.removed;
    else
      out.keep.push_back(i);
  }
  return out;
}

}  // namespace rpk::recognition::internal
