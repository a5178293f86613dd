// FPFH descriptors (Rusu, Blodow & Beetz 2009); see fpfh.hpp. Two parallel passes over one batched
// radius search: SPFH per point, then the weighted neighbourhood sum.
#include "rpk/features/fpfh.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "rpk/core/error.hpp"
#include "rpk/core/parallel.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk {
namespace {
constexpr float kPi = 3.14159265358979323846f;
constexpr int kBins = 11;

int bin_of(float value, float lo, float hi) {
  const int b = int(std::floor(float(kBins) * (value - lo) / (hi - lo)));
  return std::clamp(b, 0, kBins - 1);
}
}  // namespace

bool point_pair_features(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, const Eigen::Vector3f& p2,
                         const Eigen::Vector3f& n2, Eigen::Vector4f& f) {
  Eigen::Vector3f d = p2 - p1;
  const float dist = d.norm();
  if (!(dist > 0.0f)) return false;
  d /= dist;
  // Eq. (1): the source is the point whose normal is closer to the connecting line.
  const bool swap = std::abs(n1.dot(d)) < std::abs(n2.dot(d));
  const Eigen::Vector3f& ns = swap ? n2 : n1;
  const Eigen::Vector3f& nt = swap ? n1 : n2;
  const Eigen::Vector3f line = swap ? Eigen::Vector3f(-d) : d;
  const Eigen::Vector3f u = ns;
  Eigen::Vector3f v = line.cross(u);
  const float vn = v.norm();
  if (!(vn > 1e-7f)) return false;
  v /= vn;
  const Eigen::Vector3f w = u.cross(v);
  // Eq. (2): alpha = v . n_t, phi = u . line, theta = atan2(w . n_t, u . n_t).
  f[0] = std::atan2(w.dot(nt), u.dot(nt));
  f[1] = v.dot(nt);
  f[2] = u.dot(line);
  f[3] = dist;
  return true;
}

FpfhResult compute_fpfh(const PointCloud& cloud, const FpfhSettings& settings) {
  if (cloud.empty()) throw InvalidArgument("compute_fpfh: the cloud is empty");
  const KdTree tree(cloud.positions, KdTreeSettings{16, settings.num_threads});
  return compute_fpfh(cloud, tree, settings);
}

FpfhResult compute_fpfh(const PointCloud& cloud, const KdTree& tree, const FpfhSettings& settings) {
  Timer timer;
  if (cloud.empty()) throw InvalidArgument("compute_fpfh: the cloud is empty");
  if (!cloud.has_normals()) throw InvalidArgument("compute_fpfh: the cloud needs normals (estimate_normals first)");
  if (!(settings.radius > 0.0f) || !std::isfinite(settings.radius))
    throw InvalidArgument("compute_fpfh: radius must be a positive length [m], got " + std::to_string(settings.radius));
  if (settings.max_neighbors < 2) throw InvalidArgument("compute_fpfh: max_neighbors must be >= 2");
  if (tree.size() != cloud.size()) throw InvalidArgument("compute_fpfh: the k-d tree does not index this cloud");
  const std::size_t n = cloud.size();
  const NeighborLists nb = tree.hybrid_batch(cloud.positions, settings.radius, std::size_t(settings.max_neighbors) + 1);
  const ParallelSettings par{settings.num_threads, 256};

  // Pass 1: SPFH of every point.
  std::vector<FpfhDescriptor> spfh(n);
  std::vector<std::uint8_t> has_spfh(n, 0);
  parallel_for(
      n,
      [&](std::size_t b, std::size_t e) {
        Eigen::Vector4f f;
        for (std::size_t i = b; i < e; ++i) {
          FpfhDescriptor h{};
          int count = 0;
          const Eigen::Vector3f& pi = cloud.positions[i];
          const Eigen::Vector3f& ni = cloud.normals[i];
          if (ni.allFinite()) {
            for (std::size_t k = nb.offsets[i]; k < nb.offsets[i + 1]; ++k) {
              const std::uint32_t j = nb.indices[k];
              if (j == i || !cloud.normals[j].allFinite()) continue;
              if (!point_pair_features(pi, ni, cloud.positions[j], cloud.normals[j], f)) continue;
              h[std::size_t(bin_of(f[0], -kPi, kPi))] += 1.0f;
              h[std::size_t(kBins + bin_of(f[1], -1.0f, 1.0f))] += 1.0f;
              h[std::size_t(2 * kBins + bin_of(f[2], -1.0f, 1.0f))] += 1.0f;
              ++count;
            }
          }
          if (count > 0) {
            const float s = 100.0f / float(count);
            for (auto& x : h) x *= s;
            has_spfh[i] = 1;
          }
          spfh[i] = h;
        }
      },
      par);

  // Pass 2: FPFH(p) = SPFH(p) + normalized sum_k SPFH(p_k) / d_k  (Eq. (3), weights 1 / distance).
  FpfhResult result;
  result.descriptors.resize(n);
  const std::size_t empty = parallel_reduce(
      n, std::size_t(0),
      [&](std::size_t b, std::size_t e) {
        std::size_t local_empty = 0;
        for (std::size_t i = b; i < e; ++i) {
          FpfhDescriptor out{};
          if (!has_spfh[i]) {
            result.descriptors[i] = out;
            ++local_empty;
            continue;
          }
          std::array<double, 33> acc{};
          for (std::size_t k = nb.offsets[i]; k < nb.offsets[i + 1]; ++k) {
            const std::uint32_t j = nb.indices[k];
            if (j == i || !has_spfh[j]) continue;
            const double d = std::sqrt(double(nb.squared_distances[k]));
            if (!(d > 0.0)) continue;
            const double w = 1.0 / d;
            for (std::size_t c = 0; c < 33; ++c) acc[c] += w * double(spfh[j][c]);
          }
          for (int block = 0; block < 3; ++block) {
            double sum = 0.0;
            for (int c = 0; c < kBins; ++c) sum += acc[std::size_t(block * kBins + c)];
            const double s = sum > 0.0 ? 100.0 / sum : 0.0;
            for (int c = 0; c < kBins; ++c) {
              const std::size_t idx = std::size_t(block * kBins + c);
              out[idx] = spfh[i][idx] + float(s * acc[idx]);
            }
          }
          result.descriptors[i] = out;
        }
        return local_empty;
      },
      [](std::size_t a, std::size_t b) { return a + b; }, par);
  result.num_empty = empty;
  result.seconds = timer.seconds();
  return result;
}

}  // namespace rpk
