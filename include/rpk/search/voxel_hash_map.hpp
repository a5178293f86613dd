#pragma once
// VoxelHashMap: points bucketed by integer voxel coordinates, at most N points per voxel, for fast
// approximate neighbourhoods and voxel bookkeeping. It is the local map of KISS-ICP (Vizzo et al.,
// "KISS-ICP: In Defense of Point-to-Point ICP", RA-L 2023): insert a scan, query the nearest map point
// among the 27 voxels around a query, drop voxels far from the robot.
// Iteration (keys(), points(), for_each_voxel) is in ascending key order, so it is deterministic.
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>

namespace rpk {

/// Integer voxel coordinates: floor(p / voxel_size) per axis.
using VoxelKey = Eigen::Vector3i;

struct VoxelHashMapSettings {
  float voxel_size = 0.5f;        ///< [m] edge length of a voxel
  int max_points_per_voxel = 20;  ///< further points that fall in a full voxel are dropped
};

/// Result of a nearest-point query.
struct VoxelNearest {
  bool found = false;
  Eigen::Vector3f point = Eigen::Vector3f::Zero();  ///< [m] the nearest stored point
  float squared_distance = 0.0f;                    ///< [m^2]
};

class VoxelHashMap {
 public:
  /// Throws InvalidArgument if voxel_size <= 0 (or not finite) or max_points_per_voxel < 1.
  explicit VoxelHashMap(const VoxelHashMapSettings& settings = {});
  ~VoxelHashMap();
  VoxelHashMap(VoxelHashMap&&) noexcept;
  VoxelHashMap& operator=(VoxelHashMap&&) noexcept;
  VoxelHashMap(const VoxelHashMap&);
  VoxelHashMap& operator=(const VoxelHashMap&);

  const VoxelHashMapSettings& settings() const { return settings_; }
  /// Voxel containing p (floor division; points on a boundary go to the upper voxel).
  VoxelKey key_of(const Eigen::Vector3f& p) const;

  /// Adds points in order; points in full voxels and non-finite points are skipped. Returns how many were stored.
  std::size_t insert(const std::vector<Eigen::Vector3f>& points);
  /// Removes every voxel whose centre is farther than max_distance from `origin`. Returns voxels removed.
  std::size_t remove_far_from(const Eigen::Vector3f& origin, float max_distance);
  void clear();

  bool empty() const;
  std::size_t num_voxels() const;
  std::size_t num_points() const;

  /// Points stored in one voxel (empty when the voxel is absent).
  std::vector<Eigen::Vector3f> voxel_points(const VoxelKey& key) const;
  /// Points in the 3 x 3 x 3 voxels around the query's voxel (in fixed neighbour order).
  std::vector<Eigen::Vector3f> neighborhood27(const Eigen::Vector3f& query) const;
  /// Nearest stored point within max_distance (searching the voxels that ball can touch).
  VoxelNearest nearest(const Eigen::Vector3f& query, float max_distance) const;

  /// Keys of all voxels, ascending (x, then y, then z).
  std::vector<VoxelKey> keys() const;
  /// All stored points, voxel by voxel in key order, insertion order within a voxel.
  std::vector<Eigen::Vector3f> points() const;
  /// Calls f(key, points) for each voxel in key order.
  void for_each_voxel(const std::function<void(const VoxelKey&, const std::vector<Eigen::Vector3f>&)>& f) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  VoxelHashMapSettings settings_;
};

}  // namespace rpk
