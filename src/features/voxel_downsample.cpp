// Voxel-grid downsampling without a global sort: each finite point gets a packed 64-bit voxel key (x, y, z
// voxel indices relative to the bounding box, with just enough bits per axis). One stable counting-sort
// pass scatters (position, index) items into coarse buckets given by the key's top bits (a few thousand
// points each); inside a bucket a cache-resident open-addressing table groups the points by voxel and
// only the bucket's voxels are sorted by key. Every voxel is then reduced independently in parallel.
// The output order is the ascending key order (x, then y, then z) for any thread count, and inside a
// voxel the points keep their input order, so the sums are the same for any thread count.
#include "rpk/features/voxel_downsample.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include "rpk/core/error.hpp"
#include "rpk/core/parallel.hpp"
#include "rpk/core/timer.hpp"
#include "search/internal/large_buffer.hpp"

namespace rpk {
namespace {

constexpr int kMaxAxisBits = 21;            // 3 x 21 bits fit a 64-bit key
constexpr std::size_t kPointsPerBucket = 2048;  // average bucket size: its table fits the L1/L2 cache
constexpr int kMaxBucketBits = 12;          // at most 4096 scatter targets (TLB-friendly)
constexpr int kDenseBits = 13;              // buckets spanning <= 2^13 keys map keys to voxels by a direct table
constexpr std::size_t kScatterChunk = 1 << 16;  // fixed chunks of the histogram / scatter passes

int bits_for(std::int64_t max_value) { return max_value <= 0 ? 0 : int(std::bit_width(std::uint64_t(max_value))); }

/// floor(c / v) - origin, with floor(c / v) exactly as evaluated in double (the documented rule) but found by
/// a multiplication: c * (1 / v) is within a few ulps of the quotient, so its floor is the same unless it
/// lies within `tol` (a relative 1e-12 of the largest |c / v|) of an integer; only then is the division done.
struct VoxelIndexer {
  double v, inv_v, tol;
  double origin_d[3];
  std::int64_t origin[3];
  std::int64_t operator()(float c, int axis) const {
    const double r = double(c) * inv_v - origin_d[axis];
    std::int64_t t = std::int64_t(r);  // r >= 0 up to rounding; a negative r is near 0 and takes the exact path
    const double frac = r - double(t);
    if (frac < tol || frac > 1.0 - tol) [[unlikely]] {
      const double q = double(c) / v;
      t = std::int64_t(q);
      t -= std::int64_t(double(t) > q);  // floor
      t -= origin[axis];
    }
    return t;
  }
};

/// A finite input point, carried with its index so that the reduction reads positions sequentially.
struct VoxelItem {
  float x, y, z;
  std::uint32_t index;
  Eigen::Vector3f point() const { return {x, y, z}; }
  Eigen::Vector3d position() const { return {double(x), double(y), double(z)}; }
};

/// Per-thread buffers of group_bucket, reused across buckets.
struct BucketScratch {
  std::vector<std::uint64_t> table_keys;   // open-addressing table: local key (kEmpty = free) ...
  std::vector<std::uint32_t> table_slots;  // ... and the voxel slot it maps to
  std::vector<std::uint32_t> dense;        // direct table (local key -> slot), kNoSlot when unused
  std::vector<std::uint64_t> slot_keys;    // slot -> local key, slots in first-seen order
  std::vector<std::uint32_t> slot_count, slot_start, item_slot;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> by_key;  // (local key, slot)
  std::vector<VoxelItem> grouped;
  std::vector<Eigen::Vector3d> slot_sum;  // centroid-only mode
};

constexpr std::uint64_t kEmpty = ~std::uint64_t(0);  // keys use at most 63 bits
constexpr std::uint32_t kNoSlot = ~std::uint32_t(0);

/// Slot of every item's voxel (slots numbered in first-seen order), by a direct table when the bucket's key
/// range is small (`dense_bits` >= 0) and by linear-probing hashing otherwise. Fills slot_keys, slot_count,
/// item_slot and, when wanted, slot_sum.
template <class LocalKey>
void assign_slots(const VoxelItem* items, std::size_t count, const LocalKey& local_key, int dense_bits, bool sums, BucketScratch& s) {
  s.slot_keys.clear();
  s.slot_count.clear();
  s.slot_sum.clear();
  s.item_slot.resize(count);
  const auto new_slot = [&](std::uint64_t key) {
    s.slot_keys.push_back(key);
    s.slot_count.push_back(0);
    if (sums) s.slot_sum.emplace_back(0.0, 0.0, 0.0);
    return std::uint32_t(s.slot_keys.size() - 1);
  };
  const auto add = [&](std::size_t j, std::uint32_t slot) {
    ++s.slot_count[slot];
    if (sums) s.slot_sum[slot] += items[j].position();  // in input order, as the grouped reduction sums
    s.item_slot[j] = slot;
  };
  if (dense_bits >= 0) {
    if (s.dense.size() < (std::size_t(1) << dense_bits)) s.dense.assign(std::size_t(1) << dense_bits, kNoSlot);
    for (std::size_t j = 0; j < count; ++j) {
      const std::uint64_t key = local_key(items[j]);
      std::uint32_t& entry = s.dense[key];
      if (entry == kNoSlot) entry = new_slot(key);
      add(j, entry);
    }
    for (const std::uint64_t key : s.slot_keys) s.dense[key] = kNoSlot;  // leave the table clean for the next bucket
    return;
  }
  const int table_bits = std::max(4, int(std::bit_width(2 * count - 1)));  // capacity >= 2 * count
  const std::size_t capacity = std::size_t(1) << table_bits;
  s.table_keys.assign(capacity, kEmpty);
  s.table_slots.resize(capacity);
  for (std::size_t j = 0; j < count; ++j) {
    const std::uint64_t key = local_key(items[j]);
    std::size_t h = std::size_t((key * 0x9E3779B97F4A7C15ull) >> (64 - table_bits));  // Fibonacci hashing
    while (s.table_keys[h] != key && s.table_keys[h] != kEmpty) h = (h + 1) & (capacity - 1);
    if (s.table_keys[h] == kEmpty) {
      s.table_keys[h] = key;
      s.table_slots[h] = new_slot(key);
    }
    add(j, s.table_slots[h]);
  }
}

/// Groups the `count` items at `items` by voxel (local_key(item) = the key bits below the bucket bits): afterwards they are ordered by local key, stable inside a
/// voxel, and `runs` holds the number of points of each voxel in that order.
/// With `centroids` given, only the voxel centroids (in key order) are computed and the items stay as they are.
template <class LocalKey>
void group_bucket(VoxelItem* items, std::size_t count, const LocalKey& local_key, int dense_bits, BucketScratch& s,
                  std::vector<std::uint32_t>& runs, std::vector<Eigen::Vector3f>* centroids) {
  if (count == 0) return;
  assign_slots(items, count, local_key, dense_bits, centroids != nullptr, s);
  const std::size_t slots = s.slot_keys.size();
  s.by_key.resize(slots);
  for (std::size_t k = 0; k < slots; ++k) s.by_key[k] = {s.slot_keys[k], std::uint32_t(k)};
  std::sort(s.by_key.begin(), s.by_key.end());  // keys are distinct
  runs.resize(slots);
  if (centroids) {
    centroids->resize(slots);
    for (std::size_t r = 0; r < slots; ++r) {
      const std::uint32_t slot = s.by_key[r].second;
      runs[r] = s.slot_count[slot];
      (*centroids)[r] = (s.slot_sum[slot] * (1.0 / double(s.slot_count[slot]))).cast<float>();
    }
    return;
  }
  s.slot_start.resize(slots);
  std::uint32_t at = 0;
  for (std::size_t r = 0; r < slots; ++r) {
    const std::uint32_t slot = s.by_key[r].second;
    s.slot_start[slot] = at;
    runs[r] = s.slot_count[slot];
    at += s.slot_count[slot];
  }
  s.grouped.resize(count);
  for (std::size_t j = 0; j < count; ++j) s.grouped[s.slot_start[s.item_slot[j]]++] = items[j];
  std::copy(s.grouped.begin(), s.grouped.begin() + std::ptrdiff_t(count), items);
}

/// Mean of the finite entries of `values` at the run's indices (NaN when none is finite).
float mean_scalar(const std::vector<float>& values, const VoxelItem* run, std::size_t len) {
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
  VoxelIndexer indexer{v, 1.0 / v, 0.0, {}, {}};
  double max_abs = 0.0;
  for (int a = 0; a < 3; ++a) {
    indexer.origin[a] = origin[a];
    indexer.origin_d[a] = double(origin[a]);
    max_abs = std::max({max_abs, std::abs(bounds.lo[a] / v), std::abs(bounds.hi[a] / v)});
  }
  indexer.tol = 1e-12 * (max_abs + 1.0);
  const auto key_of = [&indexer, shift_x, shift_y](const Eigen::Vector3f& p) {
    const std::uint64_t ix = std::uint64_t(indexer(p.x(), 0));
    const std::uint64_t iy = std::uint64_t(indexer(p.y(), 1));
    const std::uint64_t iz = std::uint64_t(indexer(p.z(), 2));
    return (ix << shift_x) | (iy << shift_y) | iz;
  };

  // Coarse buckets = the top bucket_bits of the key, about kPointsPerBucket points each on average, so
  // that one bucket's voxel table stays in the L1/L2 cache. Concatenating the buckets in bucket order
  // and the voxels of each bucket in key order gives the global ascending key order.
  // A direct table needs buckets of at most 2^kDenseBits keys; take that when it means at most 4x more
  // buckets than the point count asks for (a dense cloud), else hash inside fewer, fuller buckets.
  const int point_bits = bits_for(std::int64_t(bounds.finite / kPointsPerBucket));
  const int dense_bucket_bits = std::max(point_bits, key_bits - kDenseBits);
  const int bucket_bits =
      std::min(key_bits, std::clamp(dense_bucket_bits <= point_bits + 2 ? dense_bucket_bits : point_bits, 0, kMaxBucketBits));
  const int local_bits = key_bits - bucket_bits;
  const int dense_bits = local_bits <= kDenseBits ? local_bits : -1;
  const std::uint64_t local_mask = (std::uint64_t(1) << local_bits) - 1;
  const std::size_t num_buckets = std::size_t(1) << bucket_bits;

  // Pass 1 (parallel, fixed chunks): bucket of every point and a histogram per chunk.
  const std::size_t num_chunks = (n + kScatterChunk - 1) / kScatterChunk;
  std::vector<std::uint32_t> histogram(num_chunks * num_buckets, 0);
  parallel_for(
      num_chunks,
      [&](std::size_t cb, std::size_t ce) {
        for (std::size_t c = cb; c < ce; ++c) {
          std::uint32_t* hist = histogram.data() + c * num_buckets;
          const std::size_t e = std::min(n, (c + 1) * kScatterChunk);
          for (std::size_t i = c * kScatterChunk; i < e; ++i) {
            const Eigen::Vector3f& p = cloud.positions[i];
            if (p.allFinite()) ++hist[key_of(p) >> local_bits];
          }
        }
      },
      {s.num_threads, 1});
  // Exclusive prefix over (bucket, chunk): chunk c writes bucket b's points after those of chunks < c.
  std::vector<std::size_t> bucket_start(num_buckets + 1, 0);
  std::vector<std::size_t> write_at(num_chunks * num_buckets);
  {
    std::size_t sum = 0;
    for (std::size_t b = 0; b < num_buckets; ++b) {
      bucket_start[b] = sum;
      for (std::size_t c = 0; c < num_chunks; ++c) {
        write_at[c * num_buckets + b] = sum;
        sum += histogram[c * num_buckets + b];
      }
    }
    bucket_start[num_buckets] = sum;
  }

  // Pass 2 (parallel): stable scatter of (position, index) into the buckets.
  // Keys are recomputed in each pass instead of stored: on a virtual machine, faulting in a fresh 8-byte
  // key per point costs more than computing it again.
  internal::LargeBuffer<VoxelItem> items(bounds.finite);
  parallel_for(
      num_chunks,
      [&](std::size_t cb, std::size_t ce) {
        for (std::size_t c = cb; c < ce; ++c) {
          std::size_t* at = write_at.data() + c * num_buckets;
          const std::size_t e = std::min(n, (c + 1) * kScatterChunk);
          for (std::size_t i = c * kScatterChunk; i < e; ++i) {
            const Eigen::Vector3f& p = cloud.positions[i];
            if (p.allFinite()) items[at[key_of(p) >> local_bits]++] = VoxelItem{p.x(), p.y(), p.z(), std::uint32_t(i)};
          }
        }
      },
      {s.num_threads, 1});

  // Pass 3 (parallel over buckets): group each bucket's points by voxel with a small open-addressing
  // table, order its voxels by key, and rewrite the bucket in that grouped order (stable inside a voxel).
  // Centroids of positions only need no grouped copy: the voxel sums are accumulated in the bucket tables.
  bool positions_only = s.mode == VoxelDownsampleMode::centroid && !cloud.has_normals() && !cloud.has_colors() &&
                        !cloud.has_intensities() && !cloud.has_labels() && !cloud.has_curvatures();
  for (const auto& [name, values] : cloud.scalar_fields) positions_only = positions_only && values.size() != n;
  const auto local_key = [&key_of, local_mask](const VoxelItem& item) { return key_of(item.point()) & local_mask; };
  std::vector<std::vector<std::uint32_t>> run_lengths(num_buckets);
  std::vector<std::vector<Eigen::Vector3f>> bucket_centroids(positions_only ? num_buckets : 0);
  parallel_for(
      num_buckets,
      [&](std::size_t bb, std::size_t be) {
        BucketScratch scratch;
        for (std::size_t b = bb; b < be; ++b)
          group_bucket(items.data() + bucket_start[b], bucket_start[b + 1] - bucket_start[b], local_key, dense_bits, scratch, run_lengths[b], positions_only ? &bucket_centroids[b] : nullptr);
      },
      {s.num_threads, 4});

  std::size_t voxels = 0;
  for (const auto& r : run_lengths) voxels += r.size();
  if (positions_only) {
    result.num_voxels = voxels;
    result.cloud.positions.reserve(voxels);
    for (const auto& c : bucket_centroids) result.cloud.positions.insert(result.cloud.positions.end(), c.begin(), c.end());
    result.seconds = timer.seconds();
    return result;
  }
  std::vector<std::size_t> run_start;
  run_start.reserve(voxels + 1);
  {
    std::size_t at = 0;
    for (const auto& runs : run_lengths)
      for (const std::uint32_t len : runs) {
        run_start.push_back(at);
        at += len;
      }
    run_start.push_back(at);
  }
  std::vector<std::vector<std::uint32_t>>().swap(run_lengths);
  result.num_voxels = voxels;

  const ParallelSettings run_ps{s.num_threads, 1024};
  if (s.mode == VoxelDownsampleMode::nearest_to_centroid) {
    result.kept_indices.resize(voxels);
    parallel_for(
        voxels,
        [&](std::size_t b, std::size_t e) {
          for (std::size_t r = b; r < e; ++r) {
            const VoxelItem* run = items.data() + run_start[r];
            const std::size_t len = run_start[r + 1] - run_start[r];
            Eigen::Vector3d sum = Eigen::Vector3d::Zero();
            for (std::size_t j = 0; j < len; ++j) sum += run[j].position();
            const Eigen::Vector3d centroid = sum / double(len);
            std::size_t best = run[0].index;
            double best_sq = std::numeric_limits<double>::infinity();
            for (std::size_t j = 0; j < len; ++j) {
              const double d = (run[j].position() - centroid).squaredNorm();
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
          const VoxelItem* run = items.data() + run_start[r];
          const std::size_t len = run_start[r + 1] - run_start[r];
          const double inv = 1.0 / double(len);
          Eigen::Vector3d sum = Eigen::Vector3d::Zero();
          for (std::size_t j = 0; j < len; ++j) sum += run[j].position();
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
