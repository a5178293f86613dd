// GRF model training (thesis seed 003, chapter 3, Fig. 3.5): the planar faces of a plane-like part are
// the largest clusters of its triangle normals, split into coplanar groups by plane offset; each face's
// boundary edges (mesh edges used by one triangle of the face) give the line-segment directions of its
// global reference frame. Refinement points are voxel-sampled surface samples with triangle normals.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <Eigen/Eigenvalues>
#include "rpk/core/error.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/recognition/grf_detector.hpp"
#include "rpk/sim/mesh_tools.hpp"

namespace rpk::recognition {
namespace {

// Vertex ids welded by exact position, so faces of meshes with duplicated vertices share edges.
std::vector<std::uint32_t> welded_ids(const TriangleMesh& mesh) {
  std::map<std::array<float, 3>, std::uint32_t> ids;
  std::vector<std::uint32_t> out(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const auto& v = mesh.vertices[i];
    out[i] = ids.emplace(std::array<float, 3>{v.x(), v.y(), v.z()}, std::uint32_t(ids.size())).first->second;
  }
  return out;
}

// Thickness ratio sqrt(smallest / largest PCA eigenvalue) of the points.
double thickness_ratio(const std::vector<Vector3f>& pts) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p.cast<double>();
  mean /= double(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector3d d = p.cast<double>() - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov / double(pts.size()));
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);
  return ev(2) > 0.0 ? std::sqrt(ev(0) / ev(2)) : 0.0;
}

}  // namespace

GrfModel train_grf_model(const TriangleMesh& mesh_in, const std::string& name, const GrfTrainSettings& s) {
  if (mesh_in.empty() || mesh_in.vertices.size() < 3)
    throw InvalidArgument("train_grf_model: model '" + name + "' has no triangles");
  if (s.max_faces < 1) throw InvalidArgument("train_grf_model: max_faces must be >= 1 (got " + std::to_string(s.max_faces) + ")");
  if (!(s.model_voxel > 0.0)) throw InvalidArgument("train_grf_model: model_voxel must be > 0 (got " + std::to_string(s.model_voxel) + ")");
  if (s.surface_samples < 1)
    throw InvalidArgument("train_grf_model: surface_samples must be >= 1 (got " + std::to_string(s.surface_samples) + ")");
  TriangleMesh mesh = mesh_in;
  mesh.check_consistent();
  sim::orient_outward(mesh);
  GrfModel m;
  m.name = name;
  m.diameter = bounding_box(mesh).diagonal();
  if (!(m.diameter > 0.0)) throw InvalidArgument("train_grf_model: model '" + name + "' has zero size");
  const double thickness = thickness_ratio(mesh.vertices);
  if (thickness < s.flatness_limit)
    throw InvalidArgument("train_grf_model: model '" + name + "' is degenerate (flat: thickness ratio " + std::to_string(thickness) +
                          " < flatness_limit " + std::to_string(s.flatness_limit) + "); a zero-thickness plate has no 6-DoF pose");

  // Refinement points.
  PointCloud samples = sim::sample_surface(mesh, std::size_t(s.surface_samples), s.seed);
  samples.labels.clear();
  VoxelDownsampleSettings vs;
  vs.voxel_size = float(s.model_voxel * m.diameter);
  vs.num_threads = 1;
  const PointCloud sampled = voxel_downsample(samples, vs).cloud;
  for (std::size_t i = 0; i < sampled.size(); ++i) {
    const Vector3f n = sampled.normals[i];
    if (!n.allFinite() || n.norm() < 0.3f) continue;  // opposite normals cancelled in a voxel (thin walls)
    m.cloud.positions.push_back(sampled.positions[i]);
    m.cloud.normals.push_back(n.normalized());
  }
  if (m.cloud.size() < std::size_t(std::max(s.min_model_points, 6)))
    throw InvalidArgument("train_grf_model: model '" + name + "' has too few points (" + std::to_string(m.cloud.size()) +
                          " after the voxel grid, need >= " + std::to_string(s.min_model_points) + ")");
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : m.cloud.positions) c += p.cast<double>();
  m.centroid = (c / double(m.cloud.size())).cast<float>();

  // Faces: normal clusters split by plane offset.
  DominantNormalSettings faces_only = s.normals;
  faces_only.vector_pairs_for_revolution = false;  // a strategy question; training needs the clusters alone
  const DominantNormalResult rate = dominant_normal_rate(mesh, faces_only);
  m.dominant_normal_rate = rate.rate;
  const std::vector<std::uint32_t> vid = welded_ids(mesh);
  std::vector<GrfFace> faces;
  for (const auto& cl : rate.clusters) {
    std::vector<std::pair<float, std::uint32_t>> by_offset;
    for (std::uint32_t t : cl.triangles) {
      const auto& tri = mesh.triangles[t];
      const Vector3f centre = (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0f;
      by_offset.push_back({cl.normal.dot(centre), t});
    }
    std::sort(by_offset.begin(), by_offset.end());
    const float gap = float(s.offset_gap * m.diameter);
    for (std::size_t b = 0; b < by_offset.size();) {
      std::size_t e = b + 1;
      while (e < by_offset.size() && by_offset[e].first - by_offset[e - 1].first <= gap) ++e;
      GrfFace f;
      f.normal = cl.normal;
      double offset_sum = 0.0;
      std::map<std::pair<std::uint32_t, std::uint32_t>, std::pair<int, std::uint32_t>> edges;  // count, (a, b) as first seen
      std::vector<std::array<std::uint32_t, 2>> edge_ends;
      for (std::size_t k = b; k < e; ++k) {
        const auto& tri = mesh.triangles[by_offset[k].second];
        const Vector3f va = mesh.vertices[tri[0]], vb = mesh.vertices[tri[1]], vc = mesh.vertices[tri[2]];
        const double area = 0.5 * double((vb - va).cross(vc - va).norm());
        f.area += area;
        offset_sum += area * double(by_offset[k].first);
        for (int j = 0; j < 3; ++j) {
          f.vertices.push_back(mesh.vertices[tri[std::size_t(j)]]);
          const std::uint32_t u = tri[std::size_t(j)], w = tri[std::size_t((j + 1) % 3)];
          const auto key = std::minmax(vid[u], vid[w]);
          auto [it, fresh] = edges.emplace(std::pair{key.first, key.second}, std::pair{0, std::uint32_t(edge_ends.size())});
          if (fresh) edge_ends.push_back({u, w});
          ++it->second.first;
        }
      }
      f.offset = f.area > 0.0 ? float(offset_sum / f.area) : by_offset[b].first;
      // Boundary edges: used by one triangle of the face.
      std::vector<Vector3f> dirs;
      std::vector<float> lengths;
      for (const auto& [key, val] : edges) {
        if (val.first != 1) continue;
        const auto& ends = edge_ends[val.second];
        const Vector3f d = mesh.vertices[ends[1]] - mesh.vertices[ends[0]];
        dirs.push_back(d);
        lengths.push_back(d.norm());
      }
      f.edge_directions = dominant_line_directions(f.normal, dirs, lengths, s.directions);
      faces.push_back(std::move(f));
      b = e;
    }
  }
  std::stable_sort(faces.begin(), faces.end(), [](const GrfFace& x, const GrfFace& y) { return x.area > y.area; });
  for (auto& f : faces) {
    if (int(m.faces.size()) >= s.max_faces || f.area < s.min_face_fraction * faces.front().area) break;
    m.faces.push_back(std::move(f));
  }
  if (m.faces.empty() || m.faces.front().area < 0.02 * rate.total_area)
    throw InvalidArgument("train_grf_model: model '" + name + "' has no planar face (largest normal cluster " +
                          std::to_string(rate.clusters.empty() ? 0.0 : rate.clusters.front().area / rate.total_area) +
                          " of the area, dominant-normal rate " + std::to_string(rate.rate) +
                          "): it is not plane-like; use vector pairs");
  return m;
}

}  // namespace rpk::recognition
