#pragma once
// Internal helpers shared by search and features: a stable LSD radix sort of (64-bit key, index)
// pairs, and a Morton (Z-order) visiting order for query batches. Visiting nearby queries one after
// the other keeps k-d tree nodes and points in cache (3-4x faster 30-NN than random order on 1M points).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace rpk::internal {

struct KeyedIndex {
  std::uint64_t key;
  std::uint32_t index;
};

/// Stable LSD radix sort on the low `key_bits` bits of the keys (11-bit digits).
inline void radix_sort(std::vector<KeyedIndex>& items, int key_bits) {
  constexpr int digit_bits = 11;
  constexpr std::size_t buckets = std::size_t(1) << digit_bits;
  std::vector<KeyedIndex> buffer(items.size());
  std::vector<std::size_t> count(buckets);
  for (int shift = 0; shift < key_bits; shift += digit_bits) {
    std::fill(count.begin(), count.end(), 0);
    for (const auto& it : items) ++count[(it.key >> shift) & (buckets - 1)];
    std::size_t sum = 0;
    for (auto& c : count) {
      const std::size_t here = c;
      c = sum;
      sum += here;
    }
    for (const auto& it : items) buffer[count[(it.key >> shift) & (buckets - 1)]++] = it;
    items.swap(buffer);
  }
}

/// Spreads the low 10 bits of v so that bit i lands at bit 3i.
inline std::uint64_t spread_bits_10(std::uint64_t v) {
  v &= 0x3ff;
  v = (v | (v << 16)) & 0x30000ffULL;
  v = (v | (v << 8)) & 0x300f00fULL;
  v = (v | (v << 4)) & 0x30c30c3ULL;
  v = (v | (v << 2)) & 0x9249249ULL;
  return v;
}

/// Order in which to visit `points` so that consecutive ones are close: Morton order on a 1024^Dim grid
/// over their bounding box (non-finite points go last). Deterministic; ties keep input order.
template <int Dim>
std::vector<std::uint32_t> morton_order(const std::vector<Eigen::Matrix<float, Dim, 1>>& points) {
  static_assert(Dim == 2 || Dim == 3, "morton_order: 2D or 3D");
  Eigen::Array<float, Dim, 1> lo = Eigen::Array<float, Dim, 1>::Constant(std::numeric_limits<float>::infinity());
  Eigen::Array<float, Dim, 1> hi = -lo;
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    lo = lo.min(p.array());
    hi = hi.max(p.array());
  }
  const Eigen::Array<float, Dim, 1> extent = (hi - lo).max(1e-30f);
  std::vector<KeyedIndex> items(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    std::uint64_t key = std::uint64_t(1) << 30;  // after every finite point
    if (p.allFinite()) {
      key = 0;
      for (int d = 0; d < Dim; ++d) {
        const float t = (p[d] - lo[d]) / extent[d];
        const std::uint64_t cell = std::uint64_t(std::clamp(t * 1023.0f, 0.0f, 1023.0f));
        key |= spread_bits_10(cell) << d;
      }
    }
    items[i] = {key, std::uint32_t(i)};
  }
  radix_sort(items, 31);
  std::vector<std::uint32_t> order(points.size());
  for (std::size_t i = 0; i < items.size(); ++i) order[i] = items[i].index;
  return order;
}

}  // namespace rpk::internal
