// FPFH descriptors (Rusu, Blodow & Beetz 2009); see fpfh.hpp. Two parallel passes over one batched
// radius search: SPFH per point, then the weighted neighbourhood sum. The SPFH theta bin takes its angle
// from a float polynomial atan2 (Abramowitz & Stegun 4.4.49), as accurate as atan2f and ~2x cheaper.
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

namespace {

/// The Darboux-frame quantities of a pair, Eq. (1)-(2): theta = atan2(theta_y, theta_x), alpha, phi,
/// distance. The source is the point whose normal is closer to the connecting line.
struct DarbouxPair {
  float theta_y, theta_x, alpha, phi, distance;
};

inline bool darboux_pair(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, const Eigen::Vector3f& p2,
                         const Eigen::Vector3f& n2, DarbouxPair& out) {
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
  out = {w.dot(nt), u.dot(nt), v.dot(nt), u.dot(line), dist};
  return true;
}

/// atan(z) for |z| <= 1 by the degree-17 odd polynomial of Abramowitz & Stegun 4.4.49 (|error| <= 2e-8
/// in exact arithmetic; ~3e-7 rad evaluated in float, the accuracy of atan2f itself), and the quadrant
/// logic of atan2. Only used to pick a theta bin: glibc's atan2f was ~15 % of the FPFH time.
inline float atan_unit(float z) {
  const float z2 = z * z;
  float p = 0.0028662257f;
  p = p * z2 - 0.0161657367f;
  p = p * z2 + 0.0429096138f;
  p = p * z2 - 0.0752896400f;
  p = p * z2 + 0.1065626393f;
  p = p * z2 - 0.1420889944f;
  p = p * z2 + 0.1999355085f;
  p = p * z2 - 0.3333314528f;
  return z + z * z2 * p;
}

inline float fast_atan2(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float hi = std::max(ax, ay), lo = std::min(ax, ay);
  if (!(hi > 0.0f)) return 0.0f;
  float a = atan_unit(lo / hi);
  if (ay > ax) a = 0.5f * kPi - a;
  if (x < 0.0f) a = kPi - a;
  return y < 0.0f ? -a : a;
}

}  // namespace

bool point_pair_features(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, const Eigen::Vector3f& p2,
                         const Eigen::Vector3f& n2, Eigen::Vector4f& f) {
  DarbouxPair q;
  if (!darboux_pair(p1, n1, p2, n2, q)) return false;
  f[0] = std::atan2(q.theta_y, q.theta_x);
  f[1] = q.alpha;
  f[2] = q.phi;
  f[3] = q.distance;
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
        DarbouxPair f;
        for (std::size_t i = b; i < e; ++i) {
          FpfhDescriptor h{};
          int count = 0;
          const Eigen::Vector3f& pi = cloud.positions[i];
          const Eigen::Vector3f& ni = cloud.normals[i];
          if (ni.allFinite()) {
            for (std::size_t k = nb.offsets[i]; k < nb.offsets[i + 1]; ++k) {
              const std::uint32_t j = nb.indices[k];
              if (j == i || !cloud.normals[j].allFinite()) continue;
              if (!darboux_pair(pi, ni, cloud.positions[j], cloud.normals[j], f)) continue;
              h[std::size_t(bin_of(fast_atan2(f.theta_y, f.theta_x), -kPi, kPi))] += 1.0f;
              h[std::size_t(kBins + bin_of(f.alpha, -1.0f, 1.0f))] += 1.0f;
              h[std::size_t(2 * kBins + bin_of(f.phi, -1.0f, 1.0f))] += 1.0f;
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
