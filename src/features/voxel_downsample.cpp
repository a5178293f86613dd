// Voxel-grid downsampling by sorting: each finite point gets a packed 64-bit voxel key (x, y, z voxel
// indices relative to the bounding box, with just enough bits per axis), an LSD radix sort of
// (key, index) groups the points of each voxel into one run, and every run is reduced independently
// in parallel. No hash map of vectors; the output order is the ascending key order (x, then y, then z).
#include "rpk/features/voxel_downsample.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include "rpk/core/error.hpp"
#include "rpk/core/parallel.hpp"
#include "rpk/core/timer.hpp"
#include "search/internal/spatial_sort.hpp"

namespace rpk {
namespace {

using internal::KeyedIndex;

constexpr int kMaxAxisBits = 21;  // 3 x 21 bits fit a 64-bit key

int bits_for(std::int64_t max_value) { return max_value <= 0 ? 0 : int(std::bit_width(std::uint64_t(max_value))); }

/// Mean of the finite entries of `values` at the run's indices (NaN when none is finite).
float mean_scalar(const std::vector<float>& values, const KeyedIndex* run, std::size_t len) {
  double sum = 0.0;
  std::size_t used = 0;
  for (std::size_t j = 0; j < len; ++j) {
    const float v = values[run[j].index];
    if (std::isfinite(v)) {
      sum += v;
      ++used;
    }
  }
  return used == 0 ? std::numeric_limits<float>::quiet_NaN() : float(sum / double(used));
}

}  // namespace

VoxelDownsampleResult voxel_downsample(const PointCloud& cloud, const VoxelDownsampleSettings& s) {
  const Timer timer;
  if (!(s.voxel_size > 0.0f) || !std::isfinite(s.voxel_size))
    throw InvalidArgument("VoxelDownsampleSettings.voxel_size must be a positive number of metres, got " + std::to_string(s.voxel_size));
  cloud.check_consistent();
  VoxelDownsampleResult result;
  const std::size_t n = cloud.size();
  result.num_input = n;
  if (n == 0) return result;
  if (n >= std::size_t(std::numeric_limits<std::uint32_t>::max())) throw InvalidArgument("voxel_downsample: more than 2^32 - 2 points");

  // Voxel index = floor(p / voxel_size), evaluated in double so boundary cases do not depend on rounding of 1/v.
  const double v = s.voxel_size;
  const ParallelSettings ps{s.num_threads, 1 << 14};
  struct Bounds {
    Eigen::Array3d lo = Eigen::Array3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Array3d hi = Eigen::Array3d::Constant(-std::numeric_limits<double>::infinity());
    std::size_t finite = 0;
  };
  const Bounds bounds = parallel_reduce(
      n, Bounds{},
      [&](std::size_t b, std::size_t e) {
        Bounds local;
        for (std::size_t i = b; i < e; ++i) {
          const Eigen::Vector3f& p = cloud.positions[i];
          if (!p.allFinite()) continue;
          const Eigen::Array3d c = p.cast<double>().array();
          local.lo = local.lo.min(c);
          local.hi = local.hi.max(c);
          ++local.finite;
        }
        return local;
      },
      [](Bounds a, const Bounds& b) {
        a.lo = a.lo.min(b.lo);
        a.hi = a.hi.max(b.hi);
        a.finite += b.finite;
        return a;
      },
      ps);
  result.num_non_finite = n - bounds.finite;
  if (bounds.finite == 0) return result;

  Eigen::Array<std::int64_t, 3, 1> origin, range;
  int axis_bits[3];
  for (int a = 0; a < 3; ++a) {
    constexpr double kMaxIndex = 4.0e18;  // voxel indices must fit int64
    if (!(std::abs(bounds.lo[a] / v) < kMaxIndex && std::abs(bounds.hi[a] / v) < kMaxIndex))
      throw InvalidArgument("voxel_downsample: coordinates / voxel_size exceed the 64-bit voxel index range on axis " + std::to_string(a));
    origin[a] = std::int64_t(std::floor(bounds.lo[a] / v));
    const double top = std::floor(bounds.hi[a] / v);
    range[a] = std::int64_t(top) - origin[a];
    if (!(top - double(origin[a]) < double(std::int64_t(1) << kMaxAxisBits)))
      throw InvalidArgument("voxel_downsample: voxel_size " + std::to_string(s.voxel_size) + " m is too small for the cloud's extent (" +
                            std::to_string(bounds.hi[a] - bounds.lo[a]) + " m along axis " + std::to_string(a) +
                            "): at most 2^21 voxels per axis");
    axis_bits[a] = bits_for(range[a]);
  }
  const int shift_y = axis_bits[2], shift_x = axis_bits[1] + axis_bits[2];
  const int key_bits = axis_bits[0] + axis_bits[1] + axis_bits[2];

  // Keys of the finite points, in input order (a serial compaction keeps the order trivially deterministic).
  std::vector<KeyedIndex> items;
  items.reserve(bounds.finite);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = cloud.positions[i];
    if (!p.allFinite()) continue;
    const std::uint64_t ix = std::uint64_t(std::int64_t(std::floor(double(p.x()) / v)) - origin[0]);
    const std::uint64_t iy = std::uint64_t(std::int64_t(std::floor(double(p.y()) / v)) - origin[1]);
    const std::uint64_t iz = std::uint64_t(std::int64_t(std::floor(double(p.z()) / v)) - origin[2]);
    items.push_back({(ix << shift_x) | (iy << shift_y) | iz, std::uint32_t(i)});
  }
  internal::radix_sort(items, key_bits);  // stable: inside a voxel the points stay in input order

  std::vector<std::size_t> run_start;
  run_start.reserve(items.size() / 4 + 1);
  for (std::size_t j = 0; j < items.size(); ++j)
    if (j == 0 || items[j].key != items[j - 1].key) run_start.push_back(j);
  run_start.push_back(items.size());
  const std::size_t voxels = run_start.size() - 1;
  result.num_voxels = voxels;

  const ParallelSettings run_ps{s.num_threads, 1024};
  if (s.mode == VoxelDownsampleMode::nearest_to_centroid) {
    result.kept_indices.resize(voxels);
    parallel_for(
        voxels,
        [&](std::size_t b, std::size_t e) {
          for (std::size_t r = b; r < e; ++r) {
            const KeyedIndex* run = items.data() + run_start[r];
            const std::size_t len = run_start[r + 1] - run_start[r];
            Eigen::Vector3d sum = Eigen::Vector3d::Zero();
            for (std::size_t j = 0; j < len; ++j) sum += cloud.positions[run[j].index].cast<double>();
            const Eigen::Vector3d centroid = sum / double(len);
            std::size_t best = run[0].index;
            double best_sq = std::numeric_limits<double>::infinity();
            for (std::size_t j = 0; j < len; ++j) {
              const double d = (cloud.positions[run[j].index].cast<double>() - centroid).squaredNorm();
              if (d < best_sq) {  // strict: the earliest input point wins ties
                best_sq = d;
                best = run[j].index;
              }
            }
            result.kept_indices[r] = best;
          }
        },
        run_ps);
    result.cloud = select(cloud, result.kept_indices);
    result.seconds = timer.seconds();
    return result;
  }

  PointCloud& out = result.cloud;
  out.positions.resize(voxels);
  if (cloud.has_normals()) out.normals.resize(voxels);
  if (cloud.has_colors()) out.colors.resize(voxels);
  if (cloud.has_intensities()) out.intensities.resize(voxels);
  if (cloud.has_labels()) out.labels.resize(voxels);
  if (cloud.has_curvatures()) out.curvatures.resize(voxels);
  std::vector<std::pair<const std::vector<float>*, std::vector<float>*>> fields;
  for (const auto& [name, values] : cloud.scalar_fields) {
    if (values.size() != n) continue;
    auto& dst = out.scalar_fields[name];
    dst.resize(voxels);
    fields.emplace_back(&values, &dst);
  }
  parallel_for(
      voxels,
      [&](std::size_t b, std::size_t e) {
        std::vector<std::int32_t> labels;  // per-chunk scratch for the majority vote
        for (std::size_t r = b; r < e; ++r) {
          const KeyedIndex* run = items.data() + run_start[r];
          const std::size_t len = run_start[r + 1] - run_start[r];
          const double inv = 1.0 / double(len);
          Eigen::Vector3d sum = Eigen::Vector3d::Zero();
          for (std::size_t j = 0; j < len; ++j) sum += cloud.positions[run[j].index].cast<double>();
          out.positions[r] = (sum * inv).cast<float>();
          if (!out.normals.empty()) {
            Eigen::Vector3d nsum = Eigen::Vector3d::Zero();
            for (std::size_t j = 0; j < len; ++j) {
              const Eigen::Vector3f& nrm = cloud.normals[run[j].index];
              if (nrm.allFinite()) nsum += nrm.cast<double>();
            }
            const double norm = nsum.norm();
            out.normals[r] = norm > 1e-12 ? Eigen::Vector3f((nsum / norm).cast<float>())
                                          : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
          }
          if (!out.colors.empty()) {
            Eigen::Vector3d csum = Eigen::Vector3d::Zero();
            for (std::size_t j = 0; j < len; ++j) csum += cloud.colors[run[j].index].cast<double>();
            out.colors[r] = (csum * inv).cast<float>();
          }
          if (!out.intensities.empty()) out.intensities[r] = mean_scalar(cloud.intensities, run, len);
          if (!out.curvatures.empty()) out.curvatures[r] = mean_scalar(cloud.curvatures, run, len);
          for (auto& [src, dst] : fields) (*dst)[r] = mean_scalar(*src, run, len);
          if (!out.labels.empty()) {
            // Majority label; ties go to the smaller label.
            labels.clear();
            for (std::size_t j = 0; j < len; ++j) labels.push_back(cloud.labels[run[j].index]);
            std::sort(labels.begin(), labels.end());
            std::int32_t best = labels[0];
            std::size_t best_count = 0;
            for (std::size_t j = 0; j < labels.size();) {
              std::size_t k = j;
              while (k < labels.size() && labels[k] == labels[j]) ++k;
              if (k - j > best_count) {
                best_count = k - j;
                best = labels[j];
              }
              j = k;
            }
            out.labels[r] = best;
          }
        }
      },
      run_ps);
  result.seconds = timer.seconds();
  return result;
}

}  // namespace rpk
