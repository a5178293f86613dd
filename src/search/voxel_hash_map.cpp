// VoxelHashMap: a hash map from integer voxel keys to small point blocks, in the manner of the KISS-ICP
// local map (Vizzo et al., RA-L 2023). Lookups hash; anything that iterates sorts the keys first.
#include "rpk/search/voxel_hash_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>

#include "rpk/core/error.hpp"

namespace rpk {
namespace {

struct KeyHash {
  std::size_t operator()(const VoxelKey& k) const {
    // Teschner et al. 2003 spatial hash primes, widened to 64 bits.
    const std::uint64_t h = std::uint64_t(std::uint32_t(k.x())) * 73856093ULL ^ std::uint64_t(std::uint32_t(k.y())) * 19349669ULL ^
                            std::uint64_t(std::uint32_t(k.z())) * 83492791ULL;
    return std::size_t(h);
  }
};

bool key_less(const VoxelKey& a, const VoxelKey& b) {
  if (a.x() != b.x()) return a.x() < b.x();
  if (a.y() != b.y()) return a.y() < b.y();
  return a.z() < b.z();
}

}  // namespace

struct VoxelHashMap::Impl {
  std::unordered_map<VoxelKey, std::vector<Eigen::Vector3f>, KeyHash> voxels;
  std::size_t num_points = 0;

  std::vector<VoxelKey> sorted_keys() const {
    std::vector<VoxelKey> keys;
    keys.reserve(voxels.size());
    for (const auto& kv : voxels) keys.push_back(kv.first);
    std::sort(keys.begin(), keys.end(), key_less);
    return keys;
  }
};

VoxelHashMap::VoxelHashMap(const VoxelHashMapSettings& settings) : impl_(std::make_unique<Impl>()), settings_(settings) {
  if (!(settings.voxel_size > 0.0f) || !std::isfinite(settings.voxel_size))
    throw InvalidArgument("VoxelHashMapSettings.voxel_size must be a positive number of metres, got " +
                          std::to_string(settings.voxel_size));
  if (settings.max_points_per_voxel < 1)
    throw InvalidArgument("VoxelHashMapSettings.max_points_per_voxel must be >= 1, got " +
                          std::to_string(settings.max_points_per_voxel));
}

VoxelHashMap::~VoxelHashMap() = default;
VoxelHashMap::VoxelHashMap(VoxelHashMap&&) noexcept = default;
VoxelHashMap& VoxelHashMap::operator=(VoxelHashMap&&) noexcept = default;
VoxelHashMap::VoxelHashMap(const VoxelHashMap& other)
    : impl_(std::make_unique<Impl>(*other.impl_)), settings_(other.settings_) {}
VoxelHashMap& VoxelHashMap::operator=(const VoxelHashMap& other) {
  if (this != &other) {
    impl_ = std::make_unique<Impl>(*other.impl_);
    settings_ = other.settings_;
  }
  return *this;
}

VoxelKey VoxelHashMap::key_of(const Eigen::Vector3f& p) const {
  // Clamped to the int range so far-away (or non-finite) coordinates cannot overflow; they share edge voxels.
  const double v = settings_.voxel_size;
  auto index = [v](float c) {
    const double k = std::floor(double(c) / v);
    if (!(k > double(std::numeric_limits<int>::min()))) return std::numeric_limits<int>::min();
    if (!(k < double(std::numeric_limits<int>::max()))) return std::numeric_limits<int>::max();
    return int(k);
  };
  return VoxelKey(index(p.x()), index(p.y()), index(p.z()));
}

std::size_t VoxelHashMap::insert(const std::vector<Eigen::Vector3f>& points) {
  std::size_t stored = 0;
  const std::size_t cap = std::size_t(settings_.max_points_per_voxel);
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    auto& block = impl_->voxels[key_of(p)];
    if (block.size() >= cap) continue;
    if (block.capacity() == 0) block.reserve(cap);
    block.push_back(p);
    ++stored;
  }
  impl_->num_points += stored;
  return stored;
}

std::size_t VoxelHashMap::remove_far_from(const Eigen::Vector3f& origin, float max_distance) {
  if (!(max_distance >= 0.0f)) throw InvalidArgument("VoxelHashMap::remove_far_from: max_distance must be >= 0");
  const double max_sq = double(max_distance) * double(max_distance);
  std::size_t removed = 0;
  for (auto it = impl_->voxels.begin(); it != impl_->voxels.end();) {
    const Eigen::Vector3d centre = (it->first.cast<double>() + Eigen::Vector3d::Constant(0.5)) * double(settings_.voxel_size);
    if ((centre - origin.cast<double>()).squaredNorm() > max_sq) {
      impl_->num_points -= it->second.size();
      it = impl_->voxels.erase(it);
      ++removed;
    } else {
      ++it;
    }
  }
  return removed;
}

void VoxelHashMap::clear() {
  impl_->voxels.clear();
  impl_->num_points = 0;
}

bool VoxelHashMap::empty() const { return impl_->voxels.empty(); }
std::size_t VoxelHashMap::num_voxels() const { return impl_->voxels.size(); }
std::size_t VoxelHashMap::num_points() const { return impl_->num_points; }

std::vector<Eigen::Vector3f> VoxelHashMap::voxel_points(const VoxelKey& key) const {
  const auto it = impl_->voxels.find(key);
  return it == impl_->voxels.end() ? std::vector<Eigen::Vector3f>{} : it->second;
}

std::vector<Eigen::Vector3f> VoxelHashMap::neighborhood27(const Eigen::Vector3f& query) const {
  std::vector<Eigen::Vector3f> out;
  if (!query.allFinite()) return out;
  const VoxelKey c = key_of(query);
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const std::int64_t x = std::int64_t(c.x()) + dx, y = std::int64_t(c.y()) + dy, z = std::int64_t(c.z()) + dz;
        constexpr std::int64_t lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
        if (x < lo || x > hi || y < lo || y > hi || z < lo || z > hi) continue;
        const auto it = impl_->voxels.find(VoxelKey(int(x), int(y), int(z)));
        if (it != impl_->voxels.end()) out.insert(out.end(), it->second.begin(), it->second.end());
      }
  return out;
}

VoxelNearest VoxelHashMap::nearest(const Eigen::Vector3f& query, float max_distance) const {
  VoxelNearest best;
  if (!query.allFinite() || !(max_distance >= 0.0f)) return best;
  const VoxelKey lo = key_of(query - Eigen::Vector3f::Constant(max_distance));
  const VoxelKey hi = key_of(query + Eigen::Vector3f::Constant(max_distance));
  const float max_sq = max_distance * max_distance;
  float best_sq = max_sq;
  auto scan = [&](const std::vector<Eigen::Vector3f>& block) {
    for (const auto& p : block) {
      const float d = (p - query).squaredNorm();
      // Strictly closer wins, so the first point found (fixed voxel order) keeps ties.
      if (d < best_sq || (!best.found && d <= max_sq)) {
        best.found = true;
        best.point = p;
        best.squared_distance = d;
        best_sq = d;
      }
    }
  };
  const double cells = (double(hi.x()) - lo.x() + 1) * (double(hi.y()) - lo.y() + 1) * (double(hi.z()) - lo.z() + 1);
  if (cells > double(impl_->voxels.size())) {
    // The ball covers more cells than the map holds voxels: scan the voxels instead, in key order.
    for (const auto& k : impl_->sorted_keys()) scan(impl_->voxels.at(k));
    return best;
  }
  // 64-bit counters: a voxel at the clamped int limit must not overflow the loop.
  for (std::int64_t x = lo.x(); x <= hi.x(); ++x)
    for (std::int64_t y = lo.y(); y <= hi.y(); ++y)
      for (std::int64_t z = lo.z(); z <= hi.z(); ++z) {
        const auto it = impl_->voxels.find(VoxelKey(int(x), int(y), int(z)));
        if (it != impl_->voxels.end()) scan(it->second);
      }
  return best;
}

std::vector<VoxelKey> VoxelHashMap::keys() const { return impl_->sorted_keys(); }

std::vector<Eigen::Vector3f> VoxelHashMap::points() const {
  std::vector<Eigen::Vector3f> out;
  out.reserve(impl_->num_points);
  for (const auto& k : impl_->sorted_keys()) {
    const auto& block = impl_->voxels.at(k);
    out.insert(out.end(), block.begin(), block.end());
  }
  return out;
}

void VoxelHashMap::for_each_voxel(const std::function<void(const VoxelKey&, const std::vector<Eigen::Vector3f>&)>& f) const {
  for (const auto& k : impl_->sorted_keys()) f(k, impl_->voxels.at(k));
}

}  // namespace rpk
