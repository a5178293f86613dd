#pragma once
// Even subsampling of an index range, shared by the recognition detectors (reference points, shell
// candidates, hash buckets): k indices i * n / k of 0..n-1, or all of them when n <= k.
#include <cstddef>
#include <numeric>
#include <vector>

namespace rpk::recognition::internal {

inline std::vector<std::size_t> strided_indices(std::size_t n, std::size_t k) {
  std::vector<std::size_t> out;
  if (n <= k) {
    out.resize(n);
    std::iota(out.begin(), out.end(), std::size_t(0));
  } else {
    out.reserve(k);
    for (std::size_t i = 0; i < k; ++i) out.push_back(i * n / k);
  }
  return out;
}

}  // namespace rpk::recognition::internal
