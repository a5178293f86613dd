#pragma once
// NearestGrid2d: exact nearest-neighbour search over a 2D point set by a hashed uniform grid with ring
// search (cells visited in growing square rings until no unvisited cell can hold a closer point). Built in
// O(n); queries bounded by a search radius (the ICP correspondence gate) touch only the cells within it, so
// the matches of a converging 2D ICP cost one or a few cell lookups each.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace rpk::registration {

class NearestGrid2d {
 public:
  NearestGrid2d() = default;
  /// cell_size [m] > 0; points are copied (reordered by cell internally).
  explicit NearestGrid2d(const std::vector<Eigen::Vector2d>& points, double cell_size = 0.25);

  std::size_t size() const { return xs_.size(); }
  double cell_size() const { return cell_; }
  /// Index (into the constructor's points) of the nearest point within max_distance [m] of q, or -1 when
  /// there is none; squared_distance is set when found. max_distance = infinity searches the whole set.
  long nearest(const Eigen::Vector2d& q, double& squared_distance,
               double max_distance = std::numeric_limits<double>::infinity()) const {
    return nearest(q, squared_distance, max_distance, -1, 0.0);
  }
  /// Same, seeded with a known candidate (index `seed` at squared distance seed_squared_distance from q,
  /// e.g. the previous ICP iteration's match): the search only looks for closer points, so it stops
  /// sooner; the answer is still the exact nearest (ties: the lower index, or the seed).
  long nearest(const Eigen::Vector2d& q, double& squared_distance, double max_distance, long seed,
               double seed_squared_distance) const;

 private:
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t begin = 0, count = 0;  // count 0 = empty slot
  };
  const Slot* find(std::int64_t ix, std::int64_t iy) const;
  static std::uint64_t key_of(std::int64_t ix, std::int64_t iy) {
    return (std::uint64_t(std::uint32_t(std::int32_t(ix))) << 32) | std::uint32_t(std::int32_t(iy));
  }
  // Fibonacci hashing: the top bits of k * 2^64/phi (mixes both cell coordinates into the slot).
  std::uint64_t slot_of_key(std::uint64_t k) const { return (k * 0x9E3779B97F4A7C15ull) >> shift_; }
  double cell_ = 0.25, inv_cell_ = 4.0;
  std::int64_t min_ix_ = 0, max_ix_ = -1, min_iy_ = 0, max_iy_ = -1;
  std::vector<Slot> table_;                 // open addressing, size a power of two
  std::uint64_t mask_ = 0;
  int shift_ = 60;
  std::vector<double> xs_, ys_;             // points grouped by cell
  std::vector<std::uint32_t> index_;        // original index of each grouped point
};

}  // namespace rpk::registration
