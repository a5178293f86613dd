// PPF model training (Drost, Ulrich, Navab and Ilic 2010, "Model globally, match locally", CVPR, Sec. 3.2):
// the model surface is sampled at tau_d times its diameter, and every ordered pair of sampled oriented
// points is stored in a hash table under its quantized feature F (Eq. 1) with its alpha_m (Sec. 3.3).
#include <algorithm>
#include <cmath>
#include <numeric>
#include "rpk/core/error.hpp"
#include "rpk/core/principal_axes.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/recognition/ppf_detector.hpp"
#include "rpk/sim/mesh_tools.hpp"

namespace rpk::recognition {
namespace {

void check_settings(const PpfTrainSettings& s) {
  if (!(s.distance_fraction > 0.0) || s.distance_fraction > 0.5)
    throw InvalidArgument("train_ppf_model: distance_fraction (tau_d) must be in (0, 0.5] (got " +
                          std::to_string(s.distance_fraction) + ")");
  if (s.angle_bins < 4 || s.angle_bins > 360)
    throw InvalidArgument("train_ppf_model: angle_bins must be in [4, 360] (got " + std::to_string(s.angle_bins) + ")");
}

// Rejects models too small or too flat for point pair features to fix a 6-DoF pose.
void check_shape(const PointCloud& c, const std::string& name, const PpfTrainSettings& s) {
  if (c.size() < std::size_t(std::max(s.min_points, 3)))
    throw InvalidArgument("train_ppf_model: model '" + name + "' has too few points (" + std::to_string(c.size()) +
                          ", need >= " + std::to_string(s.min_points) + ")");
  const Eigen::Vector3d ev = principal_axes(c).variances;  // ascending
  const double thickness = ev(2) > 0.0 ? std::sqrt(ev(0) / ev(2)) : 0.0;
  if (thickness < s.flatness_limit)
    throw InvalidArgument("train_ppf_model: model '" + name + "' is degenerate (flat: thickness ratio " +
                          std::to_string(thickness) + " < flatness_limit " + std::to_string(s.flatness_limit) +
                          "); point pair features cannot fix its pose");
}

PpfModel build_model(const PointCloud& oriented, const std::string& name, const PpfTrainSettings& s) {
  check_shape(oriented, name, s);
  PpfModel m;
  m.name = name;
  m.diameter = bounding_box(oriented).diagonal();
  m.distance_fraction = s.distance_fraction;
  m.angle_bins = s.angle_bins;
  m.quantization = make_ppf_quantization(m.diameter, s.distance_fraction, s.angle_bins);

  // Sampling at tau_d (Sec. 3.2): one point per voxel, normals averaged and re-normalized.
  PointCloud in;
  in.positions = oriented.positions;
  in.normals = oriented.normals;
  VoxelDownsampleSettings vs;
  vs.voxel_size = float(s.distance_fraction * m.diameter);
  vs.num_threads = s.parallel.num_threads;
  const PointCloud sampled = voxel_downsample(in, vs).cloud;
  for (std::size_t i = 0; i < sampled.size(); ++i) {
    const Vector3f n = sampled.normals[i];
    if (!n.allFinite() || n.norm() < 0.3f) continue;  // opposite normals cancelled (thin walls): unreliable
    m.cloud.positions.push_back(sampled.positions[i]);
    m.cloud.normals.push_back(n.normalized());
  }
  if (m.cloud.size() < std::size_t(std::max(s.min_model_points, 2)))
    throw InvalidArgument("train_ppf_model: model '" + name + "' has too few points after tau_d sampling (" +
                          std::to_string(m.cloud.size()) + ", need >= " + std::to_string(s.min_model_points) + ")");
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : m.cloud.positions) c += p.cast<double>();
  m.centroid = (c / double(m.cloud.size())).cast<float>();

  // All ordered pairs (Sec. 3.2): keys and entries per first point, in parallel, then a counting sort.
  const std::size_t n = m.cloud.size();
  struct Keyed {
    std::uint32_t key;
    PpfEntry entry;
  };
  std::vector<std::vector<Keyed>> per_point(n);
  parallel_for(
      n,
      [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
          const Isometry3d Tg = ppf_local_frame(m.cloud.positions[i], m.cloud.normals[i]);
          const Eigen::Matrix3f R = Tg.linear().cast<float>();
          const Vector3f t = Tg.translation().cast<float>();
          auto& out = per_point[i];
          out.reserve(n);
          for (std::size_t j = 0; j < n; ++j) {
            if (j == i) continue;
            PpfFeature f;
            std::uint32_t key;
            if (!ppf_feature(m.cloud.positions[i], m.cloud.normals[i], m.cloud.positions[j], m.cloud.normals[j], f)) continue;
            if (!m.quantization.key(f, key)) continue;
            out.push_back({key, {std::uint32_t(i), ppf_alpha(R, t, m.cloud.positions[j])}});
          }
        }
      },
      ParallelSettings{s.parallel.num_threads, 16});
  m.offsets.assign(std::size_t(m.quantization.key_count()) + 1, 0u);
  for (const auto& v : per_point)
    for (const auto& k : v) ++m.offsets[std::size_t(k.key) + 1];
  std::partial_sum(m.offsets.begin(), m.offsets.end(), m.offsets.begin());
  m.entries.resize(m.offsets.back());
  std::vector<std::uint32_t> fill(m.offsets.begin(), m.offsets.end() - 1);
  for (const auto& v : per_point)
    for (const auto& k : v) m.entries[fill[k.key]++] = k.entry;
  return m;
}

}  // namespace

PpfModel train_ppf_model(const TriangleMesh& mesh_in, const std::string& name, const PpfTrainSettings& s) {
  check_settings(s);
  mesh_in.check_consistent();
  if (mesh_in.empty()) throw InvalidArgument("train_ppf_model: mesh of model '" + name + "' has no triangles");
  TriangleMesh mesh = mesh_in;
  sim::orient_outward(mesh);
  if (s.surface_samples < 1)
    throw InvalidArgument("train_ppf_model: surface_samples must be >= 1 (got " + std::to_string(s.surface_samples) + ")");
  PointCloud samples = sim::sample_surface(mesh, std::size_t(s.surface_samples), s.seed);
  samples.labels.clear();
  return build_model(samples, name, s);
}

PpfModel train_ppf_model(const PointCloud& cloud_in, const std::string& name, const PpfTrainSettings& s) {
  check_settings(s);
  PointCloud cloud = remove_non_finite(cloud_in);
  PointCloud oriented;
  oriented.positions = cloud.positions;
  if (cloud.has_normals()) {
    oriented.normals = cloud.normals;
  } else {
    if (cloud.size() < std::size_t(std::max(s.min_points, 3)))
      throw InvalidArgument("train_ppf_model: model '" + name + "' has too few points (" + std::to_string(cloud.size()) +
                            ", need >= " + std::to_string(s.min_points) + ")");
    NormalSettings ns;
    ns.k = s.normal_neighbors;
    ns.orientation = NormalOrientation::consistent;
    ns.compute_curvature = false;
    ns.num_threads = s.parallel.num_threads;
    estimate_normals(oriented, ns);
    // Consistent orientation fixes the sign up to one global flip: outward = away from the centroid.
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : oriented.positions) c += p.cast<double>();
    c /= double(oriented.size());
    double outward = 0.0;
    for (std::size_t i = 0; i < oriented.size(); ++i)
      if (oriented.normals[i].allFinite()) outward += (oriented.positions[i].cast<double>() - c).dot(oriented.normals[i].cast<double>());
    if (outward < 0.0)
      for (auto& nrm : oriented.normals) nrm = -nrm;
  }
  // Drop points whose normal is unusable.
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < oriented.size(); ++i)
    if (oriented.normals[i].allFinite() && oriented.normals[i].norm() > 0.5f) keep.push_back(i);
  oriented = select(oriented, keep);
  for (auto& nrm : oriented.normals) nrm.normalize();
  return build_model(oriented, name, s);
}

}  // namespace rpk::recognition
