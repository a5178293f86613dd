// Hypothesis verification (thesis seed 003, chapter 5): scene consistency of each candidate from its
// rendered depth against the scene depth seen from the sensor, physical collision between candidates
// from an outer bounding sphere and inner spheres inside the solid, and a subset chosen to minimize
//   cost(X) = -(1 - w) [ sum_px s(k_px) - sum_{i in X} (lambda conflicts_i + mu unmeasured_i) ]
//             + w sum_{i<j in X, collide} f_ij (v_i + v_j) / 2
// where k_px is how many chosen hypotheses explain scene pixel px and s(0) = 0, s(k) = 2 - k (a pixel
// explained once counts +1, each further explanation -1), unmeasured_i the rendered pixels of hypothesis i
// where the scene has no measurement, v_i its visible pixels, and f_ij cross_model_collision_factor for
// hypotheses of different models, else 1.
// Each model point is rendered as a disk of splat_radius x its model's point spacing, and the one-pixel gaps
// left between the disks are closed, so that a part's rendered area does not depend on how densely its model
// is sampled.
// Greedy start, then simulated annealing over single toggles with a fixed seed; the best subset is kept.
// Background points (the bin's floor and walls) enter the range image for depth but no hypothesis explains
// them. Per candidate the result also holds a visibility estimate (share of model points on the measured
// part surface) and its pixels hidden behind a surface flush with its own visible face, for the detectors
// to leave out what cannot be a pickable part.
// Physical constraint of the bin: with the floor known, a candidate whose model reaches more than
// floor_penetration x its diameter below the floor cannot be a resting part and is not eligible. The
// rendered-depth test cannot see this: the sunk leg of a bracket turned over onto its visible face is
// hidden behind that face (occluded, no evidence), while the face itself explains the scene as well as the
// true pose does.
// A hypothesis of a thin part (thinner than twice the depth tolerance: a washer) whose outline the measured
// face continues is not eligible either (internal/outline_evidence.hpp): lying in a face where no such part
// is, it hides nothing the depth test could see.
#include "rpk/recognition/hypothesis_verification.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <unordered_map>
#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/core/timer.hpp"
#include "recognition/internal/outline_evidence.hpp"
#include "recognition/internal/range_image.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition {
namespace {

using internal::count_outline;
using internal::make_range_image;
using internal::median_spacing;
using internal::OutlineCount;
using internal::principal_thickness;
using internal::RangeImage;

struct Sphere {
  Vector3f c;
  float r;
};


// Inner spheres: farthest-point samples pushed inward along -normal by r, r shrunk until the sphere
// stays clear of the surface (nearest model point at least 0.7 r away).
std::vector<Sphere> inner_spheres(const PointCloud& model, const KdTree& tree, int count) {
  std::vector<Sphere> out;
  if (model.empty()) return out;
  const double diameter = bounding_box(model).diagonal();
  std::vector<float> dist(model.size(), std::numeric_limits<float>::max());
  std::size_t next = 0;
  for (int k = 0; k < count * 3 && int(out.size()) < count; ++k) {
    const Vector3f p = model.positions[next], n = model.normals[next];
    for (std::size_t i = 0; i < model.size(); ++i) dist[i] = std::min(dist[i], (model.positions[i] - p).squaredNorm());
    next = std::size_t(std::max_element(dist.begin(), dist.end()) - dist.begin());
    if (!n.allFinite()) continue;
    for (float r = float(0.08 * diameter); r >= float(0.008 * diameter); r *= 0.5f) {
      const Vector3f c = p - r * n.normalized();
      Neighbor nb;
      if (tree.nearest(c, nb) && std::sqrt(nb.squared_distance) >= 0.7f * r) {
        out.push_back({c, r});
        break;
      }
    }
  }
  return out;
}

// A pixel left empty between two rendered pixels on opposite sides (left-right, up-down or either diagonal)
// whose depths agree within tol takes their mean depth. One pass over the rendered pixels' neighbours, so
// a gap is closed only where the surface continues past it, never beyond the silhouette.
void fill_one_pixel_gaps(std::unordered_map<int, float>& zbuf, int width, int height, float tol) {
  std::vector<std::pair<int, float>> fills;
  auto at = [&](int u, int v, float& z) {
    if (u < 0 || u >= width || v < 0 || v >= height) return false;
    const auto it = zbuf.find(v * width + u);
    if (it == zbuf.end()) return false;
    z = it->second;
    return true;
  };
  std::vector<int> tried;
  for (const auto& [px, z0] : zbuf) {
    const int pu = px % width, pv = px / width;
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const int qu = pu + du, qv = pv + dv;
        if ((du == 0 && dv == 0) || qu < 0 || qu >= width || qv < 0 || qv >= height) continue;
        const int q = qv * width + qu;
        if (zbuf.count(q)) continue;
        tried.push_back(q);
      }
  }
  std::sort(tried.begin(), tried.end());
  tried.erase(std::unique(tried.begin(), tried.end()), tried.end());
  static constexpr int kOpposite[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  for (int q : tried) {
    const int qu = q % width, qv = q / width;
    for (const auto& o : kOpposite) {
      float za, zb;
      if (at(qu - o[0], qv - o[1], za) && at(qu + o[0], qv + o[1], zb) && std::abs(za - zb) <= tol) {
        fills.emplace_back(q, 0.5f * (za + zb));
        break;
      }
    }
  }
  for (const auto& [q, z] : fills) zbuf.emplace(q, z);
}


}  // namespace

double depth_below_plane(const PointCloud& model, const Isometry3d& T_scene_model, const Eigen::Vector4f& plane) {
  if (!plane.allFinite()) return 0.0;
  const Eigen::Matrix3f R = T_scene_model.linear().cast<float>();
  const Vector3f t = T_scene_model.translation().cast<float>();
  const Vector3f n = plane.head<3>();
  float deepest = 0.0f;
  for (const auto& p : model.positions) deepest = std::max(deepest, -(n.dot(R * p + t) + plane.w()));
  return double(deepest);
}

HypothesisVerificationResult verify_hypotheses(const PointCloud& scene_in, const std::vector<Detection>& cands,
                                               const std::vector<PointCloud>& model_clouds,
                                               const HypothesisVerificationSettings& s) {
  Timer timer;
  const PointCloud scene = remove_non_finite(scene_in);
  if (scene.size() < 3) throw InvalidArgument("verify_hypotheses: scene has fewer than 3 finite points");
  if (!(s.weight >= 0.0 && s.weight <= 1.0)) throw InvalidArgument("verify_hypotheses: weight w must be in [0, 1]");
  for (const auto& d : cands) {
    if (d.model_index < 0 || std::size_t(d.model_index) >= model_clouds.size())
      throw InvalidArgument("verify_hypotheses: candidate model_index " + std::to_string(d.model_index) + " out of range (" +
                            std::to_string(model_clouds.size()) + " model clouds)");
    const auto& m = model_clouds[std::size_t(d.model_index)];
    if (m.empty() || !m.has_normals())
      throw InvalidArgument("verify_hypotheses: model cloud " + std::to_string(d.model_index) + " is empty or has no normals");
  }
  HypothesisVerificationResult out;
  const std::size_t n = cands.size();
  out.explained_pixels.assign(n, 0);
  out.conflict_pixels.assign(n, 0);
  out.unmeasured_pixels.assign(n, 0);
  out.visible_pixels.assign(n, 0);
  out.visibility.assign(n, 0.0);
  out.flush_hidden_pixels.assign(n, 0);
  out.outline_pixels.assign(n, 0);
  out.flush_outline_pixels.assign(n, 0);
  out.floor_depth.assign(n, 0.0);
  if (n == 0) {
    out.seconds = timer.seconds();
    return out;
  }
  double spacing = 0.0;
  const RangeImage img = make_range_image(scene, s.background, s.sensor_position, s.pixel_size, spacing);
  const float tol = float(s.depth_tolerance > 0.0 ? s.depth_tolerance : 2.0 * spacing);

  // Render each hypothesis (facing model points, z-buffered per pixel) against the scene depth.
  std::vector<std::vector<int>> explained(n);
  std::vector<Sphere> outer(n);
  // Per model, built on its first candidate: its k-d tree (spacing, inner spheres, own-surface test).
  struct ModelGeometry {
    std::unique_ptr<KdTree> tree;
    std::vector<Sphere> spheres;
    float spacing = 0.0f;  // [scene unit] median point spacing
    float splat = 0.0f;    // [scene unit] disk radius of each point
    float thickness = 0.0f;  // [scene unit] smallest extent along the principal axes of its points
  };
  std::vector<ModelGeometry> geometry(model_clouds.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto& d = cands[i];
    const auto& m = model_clouds[std::size_t(d.model_index)];
    ModelGeometry& g = geometry[std::size_t(d.model_index)];
    if (!g.tree) {
      g.tree = std::make_unique<KdTree>(m.positions);
      g.spheres = inner_spheres(m, *g.tree, s.inner_spheres);
      g.spacing = median_spacing(m, *g.tree);
      if (s.splat_radius > 0.0) g.splat = float(s.splat_radius) * g.spacing;
      g.thickness = principal_thickness(m);
    }
    const float splat = g.splat;
    const Eigen::Matrix3f R = d.T_scene_model.linear().cast<float>();
    const Vector3f t = d.T_scene_model.translation().cast<float>();
    std::unordered_map<int, float> zbuf;
    Vector3f c = Vector3f::Zero();
    int seen = 0;  // model points on the measured part surface at their own pixel
    for (std::size_t k = 0; k < m.size(); ++k) {
      const Vector3f p = R * m.positions[k] + t;
      c += p;
      const Vector3f nn = R * m.normals[k];
      if (nn.dot(s.sensor_position - p) <= 0.0f) continue;  // back-facing: not rendered
      auto put = [&](int px, float z) {
        auto [it, fresh] = zbuf.try_emplace(px, z);
        if (!fresh) it->second = std::min(it->second, z);
      };
      float u, v, z;
      if (!img.project(p, u, v, z)) continue;
      const int iu = int(std::floor(u)), iv = int(std::floor(v));
      if (iu >= 0 && iv >= 0 && iu < img.width && iv < img.height) {
        const std::size_t own = std::size_t(iv) * std::size_t(img.width) + std::size_t(iu);
        if (!img.background[own] && std::abs(z - img.depth[own]) <= tol) ++seen;
      }
      const float r = splat * img.f / z;  // [pixel]
      if (r < 0.5f) {  // the point's own pixel
        int px;
        if (img.project(p, px, z)) put(px, z);
        continue;
      }
      const int u0 = std::max(0, int(std::floor(u - r))), u1 = std::min(img.width - 1, int(std::floor(u + r)));
      const int v0 = std::max(0, int(std::floor(v - r))), v1 = std::min(img.height - 1, int(std::floor(v + r)));
      for (int iv = v0; iv <= v1; ++iv)
        for (int iu = u0; iu <= u1; ++iu) {
          const float du = float(iu) + 0.5f - u, dv = float(iv) + 0.5f - v;
          if (du * du + dv * dv <= r * r) put(iv * img.width + iu, z);
        }
    }
    if (s.fill_splat_gaps) fill_one_pixel_gaps(zbuf, img.width, img.height, tol);
    out.visibility[i] = double(seen) / double(m.size());
    c /= float(m.size());
    float rad = 0.0f;
    for (const auto& p : m.positions) rad = std::max(rad, (R * p + t - c).norm());
    outer[i] = {c, rad};
    for (const auto& [px, z] : zbuf) {
      const float ds = img.depth[std::size_t(px)];
      if (!std::isfinite(ds)) {  // no measurement: unknown
        ++out.unmeasured_pixels[i];
        continue;
      }
      if (z < ds - tol) {
        ++out.conflict_pixels[i];  // the sensor sees through where this hypothesis claims a surface
        ++out.visible_pixels[i];
      } else if (z <= ds + tol) {
        if (img.background[std::size_t(px)]) continue;  // on the bin's floor or wall: not part evidence
        explained[i].push_back(px);
        ++out.visible_pixels[i];
      }  // else hidden behind the scene surface: occluded, no evidence either way
    }
    std::sort(explained[i].begin(), explained[i].end());
    out.explained_pixels[i] = int(explained[i].size());
    // Hidden pixels behind a surface flush with one of this hypothesis's explained pixels nearby, unless
    // that surface is the model's own (the far wall of a pipe elbow seen past its near wall's edge).
    for (const auto& [px, z] : zbuf) {
      const float ds = img.depth[std::size_t(px)];
      if (!std::isfinite(ds) || !(z > ds + 2.0f * tol)) continue;
      const int pu = px % img.width, pv = px / img.width, reach = 3;
      bool flush = false;
      for (int qv = std::max(0, pv - reach); qv <= std::min(img.height - 1, pv + reach) && !flush; ++qv)
        for (int qu = std::max(0, pu - reach); qu <= std::min(img.width - 1, pu + reach) && !flush; ++qu) {
          const int q = qv * img.width + qu;
          flush = std::abs(img.depth[std::size_t(q)] - ds) < tol && std::binary_search(explained[i].begin(), explained[i].end(), q);
        }
      if (flush) {
        Neighbor nb;
        const Vector3f on_scene = R.transpose() * (img.unproject(px, ds) - t);
        if (g.tree->nearest(on_scene, nb) && std::sqrt(nb.squared_distance) < float(s.own_surface_gate) * g.spacing) flush = false;
      }
      out.flush_hidden_pixels[i] += flush;
    }
    // Only thin parts: a thicker one on a face it is not hides its sides inside that face or stands in front
    // of it, which the depth tests see.
    if (g.thickness <= float(s.outline_max_thickness) * tol) {
      const OutlineCount outline = count_outline(img, m, R, t, *g.tree, g.spacing, tol, s);
      out.outline_pixels[i] = outline.samples;
      out.flush_outline_pixels[i] = outline.flush;
    }
  }

  // Collisions: outer spheres first, then inner spheres.
  std::vector<std::vector<int>> collide(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if ((outer[i].c - outer[j].c).norm() > outer[i].r + outer[j].r) continue;
      const auto& si = geometry[std::size_t(cands[i].model_index)].spheres;
      const auto& sj = geometry[std::size_t(cands[j].model_index)].spheres;
      const Eigen::Matrix3f Ri = cands[i].T_scene_model.linear().cast<float>(), Rj = cands[j].T_scene_model.linear().cast<float>();
      const Vector3f ti = cands[i].T_scene_model.translation().cast<float>(), tj = cands[j].T_scene_model.translation().cast<float>();
      bool hit = false;
      for (const auto& a : si) {
        const Vector3f ca = Ri * a.c + ti;
        for (const auto& b : sj)
          if ((ca - (Rj * b.c + tj)).norm() < float(1.0 - s.collision_tolerance) * (a.r + b.r)) {
            hit = true;
            break;
          }
        if (hit) break;
      }
      if (hit) {
        collide[i].push_back(int(j));
        collide[j].push_back(int(i));
        ++out.collisions;
        out.colliding.emplace_back(int(i), int(j));
      }
    }

  // Subset optimization with incremental cost.
  std::vector<char> eligible(n, 0);
  double mean_visible = 0.0;
  std::vector<double> diameters(model_clouds.size(), -1.0);
  for (std::size_t i = 0; i < n; ++i) {
    eligible[i] = out.visible_pixels[i] > 0 &&
                  double(out.explained_pixels[i]) >= s.min_explained_fraction * double(out.visible_pixels[i]) &&
                  out.explained_pixels[i] > 0;
    if (double(out.conflict_pixels[i]) > s.max_conflict_fraction * double(out.visible_pixels[i])) eligible[i] = 0;
    if (out.outline_pixels[i] >= s.min_outline_pixels &&
        double(out.flush_outline_pixels[i]) > s.max_flush_outline_share * double(out.outline_pixels[i]))
      eligible[i] = 0;
    if (s.floor.allFinite()) {
      const std::size_t mi = std::size_t(cands[i].model_index);
      if (diameters[mi] < 0.0) diameters[mi] = bounding_box(model_clouds[mi]).diagonal();
      out.floor_depth[i] = depth_below_plane(model_clouds[mi], cands[i].T_scene_model, s.floor);
      if (out.floor_depth[i] > s.floor_penetration * diameters[mi]) {
        eligible[i] = 0;
        ++out.below_floor;
      }
    }
    mean_visible += out.visible_pixels[i];
  }
  mean_visible = std::max(1.0, mean_visible / double(n));
  std::unordered_map<int, int> count;
  std::vector<char> in(n, 0);
  auto delta = [&](std::size_t i) {  // cost change of toggling i
    const double sign = in[i] ? -1.0 : 1.0;
    double consistency = 0.0;
    for (int px : explained[i]) {
      const auto it = count.find(px);
      const int k = it == count.end() ? 0 : it->second;
      if (!in[i]) consistency += k == 0 ? 1.0 : -1.0;  // s(k+1) - s(k)
      else consistency += k == 1 ? -1.0 : 1.0;         // s(k-1) - s(k)
    }
    consistency -= sign * (s.conflict_weight * out.conflict_pixels[i] + s.unmeasured_weight * out.unmeasured_pixels[i]);
    double collision = 0.0;
    for (int j : collide[i])
      if (in[std::size_t(j)])
        collision += (cands[i].model_index != cands[std::size_t(j)].model_index ? s.cross_model_collision_factor : 1.0) * 0.5 *
                     (out.visible_pixels[i] + out.visible_pixels[std::size_t(j)]);
    return -(1.0 - s.weight) * consistency + s.weight * sign * collision;
  };
  auto toggle = [&](std::size_t i) {
    for (int px : explained[i]) count[px] += in[i] ? -1 : 1;
    in[i] = !in[i];
  };
  double cost = 0.0;
  for (;;) {  // greedy: add the best improving candidate
    double best = -1e-9;
    std::size_t bi = n;
    for (std::size_t i = 0; i < n; ++i)
      if (eligible[i] && !in[i]) {
        const double dl = delta(i);
        if (dl < best) {
          best = dl;
          bi = i;
        }
      }
    if (bi == n) break;
    toggle(bi);
    cost += best;
  }
  std::vector<char> best_in = in;
  double best_cost = cost;
  Rng rng(s.seed);
  std::vector<std::size_t> pool;
  for (std::size_t i = 0; i < n; ++i)
    if (eligible[i]) pool.push_back(i);
  if (!pool.empty())
    for (int it = 0; it < s.annealing_iterations; ++it) {
      const double T = s.initial_temperature * mean_visible * (1.0 - double(it) / double(s.annealing_iterations));
      const std::size_t i = pool[std::size_t(rng.uniform_int(0, int(pool.size()) - 1))];
      const double dl = delta(i);
      if (dl < 0.0 || (T > 0.0 && rng.uniform() < std::exp(-dl / T))) {
        toggle(i);
        cost += dl;
        if (cost < best_cost - 1e-9) {
          best_cost = cost;
          best_in = in;
        }
      }
    }
  for (std::size_t i = 0; i < n; ++i)
    if (best_in[i]) out.accepted.push_back(int(i));
  out.cost = best_cost;
  out.seconds = timer.seconds();
  return out;
}

}  // namespace rpk::recognition
