#pragma once
// Counter-based random numbers for per-pixel / per-beam noise: a value depends only on (seed,
// stream, index), so images are identical for any thread count and pixel order. SplitMix64
// finalizer (Steele et al. 2014, "Fast splittable pseudorandom number generators") + Box-Muller.
#include <cmath>
#include <cstdint>

namespace rpk::sim::internal {

inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// Uniform in (0, 1) for (seed, stream, index).
inline double hash_uniform(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  const std::uint64_t h = mix64(mix64(mix64(seed) ^ stream) ^ index);
  return (double(h >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

/// Standard normal for (seed, stream, index).
inline double hash_normal(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  const double u1 = hash_uniform(seed, stream, 2 * index), u2 = hash_uniform(seed, stream, 2 * index + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace rpk::sim::internal
