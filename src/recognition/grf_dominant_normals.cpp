// Dominant-normal rate of a mesh and the GRF / vector-pair strategy choice (thesis seed 003, chapter 3,
// Fig. 3.8): triangle normals clustered greedily in order of triangle area (a triangle joins the cluster
// whose seed normal is nearest within cluster_angle, else seeds a new one); the rate is the area share of
// the largest few clusters.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include "internal/rotation_symmetry.hpp"
#include "rpk/core/error.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/recognition/grf_strategy.hpp"
#include "rpk/sim/mesh_tools.hpp"

namespace rpk::recognition {

std::vector<NormalCluster> cluster_triangle_normals(const TriangleMesh& mesh, double cluster_angle) {
  if (!(cluster_angle > 0.0))
    throw InvalidArgument("cluster_triangle_normals: cluster_angle must be > 0 rad (got " + std::to_string(cluster_angle) + ")");
  const std::size_t nt = mesh.triangles.size();
  std::vector<Eigen::Vector3d> normal(nt);
  std::vector<double> area(nt, 0.0);
  for (std::size_t i = 0; i < nt; ++i) {
    const auto& t = mesh.triangles[i];
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    const Eigen::Vector3d cr = (b - a).cross(c - a);
    area[i] = 0.5 * cr.norm();
    normal[i] = area[i] > 0.0 ? Eigen::Vector3d(cr.normalized()) : Eigen::Vector3d::Zero();
  }
  std::vector<std::uint32_t> order(nt);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return area[a] > area[b]; });
  const double cos_limit = std::cos(cluster_angle);
  std::vector<Eigen::Vector3d> seed, sum;
  std::vector<double> cl_area;
  std::vector<std::vector<std::uint32_t>> members;
  for (std::uint32_t i : order) {
    if (!(area[i] > 0.0)) continue;
    int best = -1;
    double best_cos = cos_limit;
    for (std::size_t k = 0; k < seed.size(); ++k) {
      const double c = seed[k].dot(normal[i]);
      if (c >= best_cos) {
        best_cos = c;
        best = int(k);
      }
    }
    if (best < 0) {
      best = int(seed.size());
      seed.push_back(normal[i]);
      sum.push_back(Eigen::Vector3d::Zero());
      cl_area.push_back(0.0);
      members.emplace_back();
    }
    sum[std::size_t(best)] += area[i] * normal[i];
    cl_area[std::size_t(best)] += area[i];
    members[std::size_t(best)].push_back(i);
  }
  std::vector<NormalCluster> out(seed.size());
  for (std::size_t k = 0; k < seed.size(); ++k) {
    out[k].normal = (sum[k].norm() > 0.0 ? Eigen::Vector3d(sum[k].normalized()) : seed[k]).cast<float>();
    out[k].area = cl_area[k];
    out[k].triangles = std::move(members[k]);
    std::sort(out[k].triangles.begin(), out[k].triangles.end());
  }
  std::stable_sort(out.begin(), out.end(), [](const NormalCluster& a, const NormalCluster& b) { return a.area > b.area; });
  return out;
}

namespace {

// As the detectors judge a trained model (internal/rotation_symmetry.hpp): surface points on a grid of 0.02 x
// the diameter, turned about each principal axis, stay within 0.03 x the diameter.
bool is_solid_of_revolution(const TriangleMesh& mesh) {
  const PointCloud dense = sim::sample_surface(mesh, 40000, 3);
  const float diameter = bounding_box(dense).diagonal();
  VoxelDownsampleSettings vs;
  vs.voxel_size = 0.02f * diameter;
  vs.mode = VoxelDownsampleMode::nearest_to_centroid;
  return internal::rotation_symmetry_axis(voxel_downsample(dense, vs).cloud, 0.03f * diameter).has_value();
}

}  // namespace

DominantNormalResult dominant_normal_rate(const TriangleMesh& mesh_in, const DominantNormalSettings& s) {
  if (mesh_in.empty()) throw InvalidArgument("dominant_normal_rate: the mesh has no triangles");
  if (s.dominant_clusters < 1)
    throw InvalidArgument("dominant_normal_rate: dominant_clusters must be >= 1 (got " + std::to_string(s.dominant_clusters) + ")");
  TriangleMesh mesh = mesh_in;
  sim::orient_outward(mesh);
  DominantNormalResult r;
  r.clusters = cluster_triangle_normals(mesh, s.cluster_angle);
  for (const auto& c : r.clusters) r.total_area += c.area;
  if (!(r.total_area > 0.0)) throw InvalidArgument("dominant_normal_rate: the mesh has zero surface area (all triangles degenerate)");
  double dominant = 0.0;
  for (std::size_t k = 0; k < r.clusters.size() && k < std::size_t(s.dominant_clusters); ++k) dominant += r.clusters[k].area;
  r.rate = dominant / r.total_area;
  r.use_grf = r.rate >= s.grf_threshold;
  r.face_only_grf = !r.use_grf && r.rate >= s.face_threshold;
  r.also_vector_pairs = r.use_grf && s.vector_pairs_for_revolution && is_solid_of_revolution(mesh);
  return r;
}

}  // namespace rpk::recognition
