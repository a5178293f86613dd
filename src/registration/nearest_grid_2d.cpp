// NearestGrid2d: exact 2D nearest neighbour by a hashed uniform grid and ring search (see the header).
#include "rpk/registration/nearest_grid_2d.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "rpk/core/error.hpp"

namespace rpk::registration {
namespace {
constexpr std::uint32_t e_none = std::numeric_limits<std::uint32_t>::max();
}  // namespace

NearestGrid2d::NearestGrid2d(const std::vector<Eigen::Vector2d>& points, double cell_size) : cell_(cell_size) {
  if (!(cell_size > 0.0) || !std::isfinite(cell_size))
    throw InvalidArgument("NearestGrid2d: cell_size must be a positive finite number, got " + std::to_string(cell_size));
  if (points.size() >= std::numeric_limits<std::uint32_t>::max())
    throw InvalidArgument("NearestGrid2d: too many points (" + std::to_string(points.size()) + ")");
  inv_cell_ = 1.0 / cell_;
  const std::size_t n = points.size();
  if (n == 0) return;
  std::vector<std::int64_t> ix(n), iy(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!points[i].allFinite()) throw InvalidArgument("NearestGrid2d: point " + std::to_string(i) + " is not finite");
    ix[i] = std::int64_t(std::floor(points[i].x() * inv_cell_));
    iy[i] = std::int64_t(std::floor(points[i].y() * inv_cell_));
    if (std::abs(ix[i]) > (1 << 30) || std::abs(iy[i]) > (1 << 30))
      throw InvalidArgument("NearestGrid2d: point " + std::to_string(i) + " is too far from the origin for the cell size");
  }
  min_ix_ = *std::min_element(ix.begin(), ix.end());
  max_ix_ = *std::max_element(ix.begin(), ix.end());
  min_iy_ = *std::min_element(iy.begin(), iy.end());
  max_iy_ = *std::max_element(iy.begin(), iy.end());
  std::size_t cap = 16;
  int bits = 4;
  while (cap < 2 * n) {  // at most n occupied cells: load factor <= 0.5
    cap <<= 1;
    ++bits;
  }
  table_.assign(cap, Slot{});
  mask_ = cap - 1;
  shift_ = 64 - bits;
  // Pass 1: count points per cell; remember each point's slot.
  std::vector<std::uint32_t> slot_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t k = key_of(ix[i], iy[i]);
    std::uint64_t h = slot_of_key(k);
    while (table_[h].count != 0 && table_[h].key != k) h = (h + 1) & mask_;
    table_[h].key = k;
    ++table_[h].count;
    slot_of[i] = std::uint32_t(h);
  }
  // Prefix sums over slots, then scatter (stable: a cell keeps its points in input order).
  std::uint32_t begin = 0;
  for (auto& s : table_) {
    s.begin = begin;
    begin += s.count;
  }
  std::vector<std::uint32_t> fill(cap, 0);
  xs_.resize(n);
  ys_.resize(n);
  index_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t h = slot_of[i];
    const std::uint32_t at = table_[h].begin + fill[h]++;
    xs_[at] = points[i].x();
    ys_[at] = points[i].y();
    index_[at] = std::uint32_t(i);
  }
}

const NearestGrid2d::Slot* NearestGrid2d::find(std::int64_t ix, std::int64_t iy) const {
  const std::uint64_t k = key_of(ix, iy);
  std::uint64_t h = slot_of_key(k);
  while (table_[h].count != 0) {
    if (table_[h].key == k) return &table_[h];
    h = (h + 1) & mask_;
  }
  return nullptr;
}

long NearestGrid2d::nearest(const Eigen::Vector2d& q, double& squared_distance, double max_distance, long seed,
                            double seed_squared_distance) const {
  if (xs_.empty() || !q.allFinite() || !(max_distance >= 0.0)) return -1;
  const double qx = q.x() * inv_cell_, qy = q.y() * inv_cell_;  // in cell units
  const double fx = std::floor(qx), fy = std::floor(qy);
  const double lim = double(1 << 30);
  if (std::abs(fx) > lim || std::abs(fy) > lim) return -1;  // beyond the representable grid: no neighbour
  const std::int64_t cx = std::int64_t(fx), cy = std::int64_t(fy);
  const double ox = qx - fx, oy = qy - fy;  // offset of q inside its cell, [0, 1)
  // Start from the bound (a point exactly at max_distance still counts) or the seed.
  double best = std::nextafter(max_distance * max_distance, std::numeric_limits<double>::infinity());
  long best_i = -1;
  if (seed >= 0 && std::size_t(seed) < index_.size() && seed_squared_distance < best) {
    best = seed_squared_distance;
    best_i = seed;
  }
  // Rings k = 0, 1, ...: ring k holds the cells at Chebyshev cell distance k from (cx, cy). Rings closer
  // than the grid's bounding box are empty and skipped.
  const std::int64_t first = std::max<std::int64_t>({0, min_ix_ - cx, cx - max_ix_, min_iy_ - cy, cy - max_iy_});
  const std::int64_t last = std::max({cx - min_ix_, max_ix_ - cx, cy - min_iy_, max_iy_ - cy});
  auto visit = [&](std::int64_t x, std::int64_t y) {
    const Slot* s = find(x, y);
    if (!s) return;
    // Strictly closer only: ties keep the first point met (cells in a fixed order, points in input order).
    const double* xs = xs_.data();
    const double* ys = ys_.data();
    std::uint32_t found = e_none;
    for (std::uint32_t j = s->begin, e = s->begin + s->count; j < e; ++j) {
      const double dx = xs[j] - q.x(), dy = ys[j] - q.y();
      const double d2 = dx * dx + dy * dy;
      if (d2 < best) {
        best = d2;
        found = j;
      }
    }
    if (found != e_none) best_i = long(index_[found]);
  };
  for (std::int64_t k = first; k <= last; ++k) {
    if (k > 0) {
      // Every cell of ring k is at least this far from q [m]: stop when none can beat the best so far.
      const double kk = double(k - 1);
      const double lower = std::min({ox + kk, 1.0 - ox + kk, oy + kk, 1.0 - oy + kk}) * cell_;
      if (lower * lower > best) break;
    }
    if (k == 0) {
      visit(cx, cy);
      continue;
    }
    const std::int64_t x0 = std::max(cx - k, min_ix_), x1 = std::min(cx + k, max_ix_);
    const std::int64_t y0 = std::max(cy - k + 1, min_iy_), y1 = std::min(cy + k - 1, max_iy_);
    for (const std::int64_t y : {cy - k, cy + k})
      if (y >= min_iy_ && y <= max_iy_)
        for (std::int64_t x = x0; x <= x1; ++x) visit(x, y);
    for (const std::int64_t x : {cx - k, cx + k})
      if (x >= min_ix_ && x <= max_ix_)
        for (std::int64_t y = y0; y <= y1; ++y) visit(x, y);
  }
  if (best_i >= 0) squared_distance = best;
  return best_i;
}

}  // namespace rpk::registration
