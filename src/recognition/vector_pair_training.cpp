// Training of a vector-pair model (thesis seed 003, chapter 2): uniform surface samples with outward
// triangle normals, curvature-reduced reference points, enumeration of all pairs (P, Q1, Q2) with
// |PQ1| = l1, |PQ2| = l2 and angle theta, occurrence probability Ph(v) from the descriptor histogram
// (Eq. 2.7), observability Obs(v) from ray-cast views on a sphere (Eq. 2.27), the integrated score
// I(v) = w Obs(v) + (1 - w)(1 - Ph(v)) (Eq. 2.28) and a spread-out selection of the best pairs.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>
#include "internal/sphere_shell.hpp"
#include "rpk/core/error.hpp"
#include "rpk/core/principal_axes.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/recognition/vector_pair_model.hpp"
#include "rpk/search/kd_tree.hpp"
#include "rpk/sim/mesh_tools.hpp"
#include "rpk/sim/raycast_scene.hpp"

namespace rpk::recognition {
namespace {

// Evenly spaced picks of at most k of n items (deterministic).
std::vector<std::size_t> strided(std::size_t n, std::size_t k) {
  std::vector<std::size_t> out;
  if (n == 0 || k == 0) return out;
  if (n <= k) {
    out.resize(n);
    std::iota(out.begin(), out.end(), std::size_t(0));
    return out;
  }
  for (std::size_t i = 0; i < k; ++i) out.push_back(i * n / k);
  return out;
}

std::vector<Vector3f> fibonacci_sphere(int n) {
  std::vector<Vector3f> v;
  const double golden = 3.14159265358979 * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    v.emplace_back(float(r * std::cos(golden * i)), float(r * std::sin(golden * i)), float(z));
  }
  return v;
}

void check_settings(const VectorPairTrainSettings& s) {
  if (s.l1 < 0 || s.l2 < 0) throw InvalidArgument("vector pair training: l1 and l2 must be >= 0 (0 = relative to diameter)");
  if (!(s.theta > 0.05 && s.theta < 3.09)) throw InvalidArgument("vector pair training: theta must be in (0.05, 3.09) rad");
  if (!(s.angle_step > 0.01 && s.angle_step < 3.2)) throw InvalidArgument("vector pair training: angle_step must be in (0.01, 3.2) rad");
  if (s.weight < 0 || s.weight > 1) throw InvalidArgument("vector pair training: weight w must be in [0, 1]");
  if (s.max_pairs < 1 || s.viewpoints < 0) throw InvalidArgument("vector pair training: max_pairs >= 1 and viewpoints >= 0 required");
}

// Shared part of both entry points: `cloud` has outward normals (model frame); `mesh` may be null.
VectorPairModel train_impl(PointCloud cloud, const TriangleMesh* mesh, const std::string& name,
                           const VectorPairTrainSettings& s) {
  check_settings(s);
  cloud = remove_non_finite(cloud);
  if (cloud.size() < std::size_t(s.min_points))
    throw InvalidArgument("model '" + name + "': too few points (" + std::to_string(cloud.size()) + ", need at least " +
                          std::to_string(s.min_points) + ")");
  const AxisAlignedBox box = bounding_box(cloud);
  const double diameter = box.diagonal();
  if (!(diameter > 0)) throw InvalidArgument("model '" + name + "': zero extent");

  // Degenerate (flat) model: vector pairs on a plane all share one descriptor.
  const PrincipalAxes shape = principal_axes(cloud);
  const Eigen::Vector3d& mean = shape.mean;
  const Eigen::Vector3d& ev = shape.variances;
  const double flatness = std::sqrt(std::max(0.0, ev(0)) / std::max(ev(2), 1e-300));
  if (flatness < s.flatness_limit)
    throw InvalidArgument("model '" + name + "': degenerate (flat, thickness/size ratio " + std::to_string(flatness) +
                          " < " + std::to_string(s.flatness_limit) +
                          "): vector pairs need 3D structure; plate-like parts need the GRF strategy (not implemented)");

  // Curvature of the samples (normals stay the outward mesh normals).
  {
    PointCloud tmp;
    tmp.positions = cloud.positions;
    NormalSettings ns;
    ns.k = 20;
    ns.orientation = NormalOrientation::none;
    ns.num_threads = s.parallel.num_threads;
    estimate_normals(tmp, ns);
    cloud.curvatures = tmp.curvatures;
    for (auto& c : cloud.curvatures)
      if (!std::isfinite(c)) c = 0.0f;
  }
  VoxelDownsampleSettings vs;
  vs.voxel_size = float(s.model_voxel * diameter);
  vs.mode = VoxelDownsampleMode::nearest_to_centroid;
  vs.num_threads = s.parallel.num_threads;
  PointCloud model = select(cloud, voxel_downsample(cloud, vs).kept_indices);  // keeps the exact mesh normals
  model.labels.clear();
  if (model.size() < std::size_t(s.min_points))
    throw InvalidArgument("model '" + name + "': too few points after downsampling (" + std::to_string(model.size()) + ")");

  VectorPairModel out;
  out.name = name;
  out.diameter = diameter;
  out.l1 = s.l1 > 0 ? s.l1 : s.l1_fraction * diameter;
  out.l2 = s.l2 > 0 ? s.l2 : s.l2_fraction * diameter;
  out.theta = s.theta;
  out.angle_step = s.angle_step;
  out.shell_tolerance = s.shell_tolerance;
  out.theta_tolerance = s.theta_tolerance;
  out.centroid = mean.cast<float>();
  const std::size_t n = model.size();

  // Observability per point (Eq. 2.27): fraction of views on a sphere that see it.
  out.point_observability.assign(n, 1.0f);
  const auto views = fibonacci_sphere(s.viewpoints);
  if (!views.empty()) {
    std::vector<int> seen(n, 0);
    const float R = float(3.0 * diameter);
    const float eps = float(0.01 * diameter);
    sim::RaycastScene rc;
    if (mesh) rc.add(*mesh, sim::SceneObject{});
    for (const auto& dir : views) {
      const Vector3f v = out.centroid + R * dir;
      std::vector<sim::Ray> rays(n);
      std::vector<char> facing(n, 0);
      for (std::size_t i = 0; i < n; ++i) {
        const Vector3f d = model.positions[i] - v;
        const float dist = d.norm();
        rays[i].origin = v;
        rays[i].direction = d / dist;
        rays[i].t_max = dist + eps;
        facing[i] = model.normals[i].dot(-d) > 0.0f;
      }
      if (mesh) {
        const auto hits = rc.cast(rays, s.parallel);
        for (std::size_t i = 0; i < n; ++i)
          if (facing[i] && hits[i].hit() && hits[i].distance >= (model.positions[i] - v).norm() - eps) ++seen[i];
      } else {
        for (std::size_t i = 0; i < n; ++i) seen[i] += facing[i];
      }
    }
    for (std::size_t i = 0; i < n; ++i) out.point_observability[i] = float(seen[i]) / float(views.size());
  }

  // Curvature-reduced reference points P.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return model.curvatures[a] > model.curvatures[b];
  });
  order.resize(std::max<std::size_t>(1, std::size_t(s.curvature_fraction * double(n))));
  std::sort(order.begin(), order.end());
  std::vector<std::size_t> refs;
  for (std::size_t i : strided(order.size(), std::size_t(s.max_reference_points))) refs.push_back(order[i]);

  // Enumerate pairs.
  const KdTree tree = build_kd_tree(model);
  const float tol = float(s.shell_tolerance * diameter);
  std::vector<std::vector<VectorPair>> per_ref(refs.size());
  parallel_for(
      refs.size(),
      [&](std::size_t b, std::size_t e) {
        std::vector<Neighbor> nb;
        for (std::size_t r = b; r < e; ++r) {
          const std::size_t ip = refs[r];
          const Vector3f P = model.positions[ip];
          const auto q1 = internal::sphere_shell(tree, P, out.l1, tol, nb);
          const auto q2 = internal::sphere_shell(tree, P, out.l2, tol, nb);
          const auto s1 = strided(q1.size(), std::size_t(s.candidates_per_shell));
          for (std::size_t a : s1) {
            const Vector3f A = (model.positions[q1[a]] - P).normalized();
            for (std::uint32_t j : q2) {
              const Vector3f B = (model.positions[j] - P).normalized();
              const double ang = std::acos(std::clamp(double(A.dot(B)), -1.0, 1.0));
              if (std::abs(ang - s.theta) > s.theta_tolerance) continue;
              VectorPair vp;
              vp.points = {P, model.positions[q1[a]], model.positions[j]};
              vp.normals = {model.normals[ip], model.normals[q1[a]], model.normals[j]};
              if (!vector_pair_key(vp.points, vp.normals, s.angle_step, vp.key)) continue;
              vp.observability = std::min({out.point_observability[ip], out.point_observability[q1[a]],
                                           out.point_observability[j]});
              per_ref[r].push_back(vp);
            }
          }
        }
      },
      ParallelSettings{s.parallel.num_threads, 8});
  std::vector<VectorPair> all;
  for (auto& v : per_ref) all.insert(all.end(), v.begin(), v.end());
  out.enumerated_pairs = all.size();
  if (all.empty())
    throw InvalidArgument("model '" + name + "': no vector pairs with l1 = " + std::to_string(out.l1) + ", l2 = " +
                          std::to_string(out.l2) + " (are l1, l2 larger than the part?)");

  // Occurrence probability Ph(v) from the co-occurrence histogram (Eq. 2.7), normalized by its maximum.
  std::unordered_map<std::uint32_t, std::size_t> hist;
  for (const auto& vp : all) ++hist[vp.key];
  std::size_t max_count = 0;
  for (const auto& [k, c] : hist) max_count = std::max(max_count, c);
  for (auto& vp : all) {
    vp.occurrence = float(hist[vp.key]) / float(max_count);
    vp.score = float(s.weight * vp.observability + (1.0 - s.weight) * (1.0 - vp.occurrence));  // Eq. (2.28)
  }
  // Spread-out selection: best I(v) first, at most max_pairs_per_cell per P cell.
  std::vector<std::size_t> idx(all.size());
  std::iota(idx.begin(), idx.end(), std::size_t(0));
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return all[a].score > all[b].score; });
  std::map<std::array<int, 3>, int> cell_count;
  const float cell = float(diameter / 8.0);
  for (std::size_t i : idx) {
    if (out.pairs.size() >= std::size_t(s.max_pairs)) break;
    const Vector3f& P = all[i].points[0];
    const std::array<int, 3> c{int(std::floor(P.x() / cell)), int(std::floor(P.y() / cell)), int(std::floor(P.z() / cell))};
    int& cnt = cell_count[c];
    if (cnt >= s.max_pairs_per_cell) continue;
    ++cnt;
    out.pairs.push_back(all[i]);
  }
  model.curvatures.clear();
  out.cloud = std::move(model);
  return out;
}

}  // namespace

VectorPairModel train_vector_pair_model(const TriangleMesh& mesh_in, const std::string& name,
                                        const VectorPairTrainSettings& settings) {
  mesh_in.check_consistent();
  if (mesh_in.triangles.empty()) throw InvalidArgument("model '" + name + "': mesh has no triangles");
  TriangleMesh mesh = mesh_in;
  sim::orient_outward(mesh);
  if (!(surface_area(mesh) > 0)) throw InvalidArgument("model '" + name + "': mesh has zero surface area");
  PointCloud cloud = sim::sample_surface(mesh, std::size_t(std::max(0, settings.surface_samples)), settings.seed);
  return train_impl(std::move(cloud), &mesh, name, settings);
}

VectorPairModel train_vector_pair_model(const PointCloud& cloud, const std::string& name,
                                        const VectorPairTrainSettings& settings) {
  if (!cloud.has_normals() && cloud.size() >= std::size_t(settings.min_points))
    throw InvalidArgument("model '" + name + "': a model cloud needs outward normals (or give a mesh)");
  return train_impl(cloud, nullptr, name, settings);
}

}  // namespace rpk::recognition
