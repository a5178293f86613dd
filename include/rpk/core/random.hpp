#pragma once
// Seeded random numbers. Every randomized algorithm takes a `seed` setting and builds its own Rng,
// so results depend only on inputs, settings and thread count.
#include <cstdint>
#include <random>
#include <vector>

namespace rpk {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 42) : engine_(seed) {}
  /// Uniform real in [lo, hi).
  double uniform(double lo = 0.0, double hi = 1.0) { return lo + (hi - lo) * unit(); }
  /// Uniform integer in [lo, hi] (inclusive).
  std::int64_t uniform_int(std::int64_t lo, std::int64_t hi);
  /// Standard normal scaled by sigma (Box-Muller on our own uniforms: identical across standard libraries).
  double normal(double mean = 0.0, double sigma = 1.0);
  /// k distinct indices from [0, n) (k <= n), in random order.
  std::vector<std::size_t> sample_indices(std::size_t n, std::size_t k);
  std::mt19937_64& engine() { return engine_; }

 private:
  double unit() { return double(engine_() >> 11) * (1.0 / 9007199254740992.0); }
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace rpk
