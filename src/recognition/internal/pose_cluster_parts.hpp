#pragma once
// Pieces shared by internal::cluster_poses and the plain greedy loop the tests compare it with (they must
// give the same clusters): the translation grid cell of a vote and the running weighted sums of one
// cluster around its seed (sign-aligned quaternion sum, weighted translation).
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <Eigen/Geometry>

#include "recognition/internal/pose_clustering.hpp"

namespace rpk::recognition::internal {

struct VoteCell {
  int x, y, z;
  bool operator==(const VoteCell& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct VoteCellHash {
  std::size_t operator()(const VoteCell& c) const {
    return std::size_t(std::uint64_t(std::uint32_t(c.x)) * 73856093u ^ std::uint64_t(std::uint32_t(c.y)) * 19349663u ^
                       std::uint64_t(std::uint32_t(c.z)) * 83492791u);
  }
};

inline VoteCell cell_of(const Eigen::Vector3d& t, double cell) {
  return {int(std::floor(t.x() / cell)), int(std::floor(t.y() / cell)), int(std::floor(t.z() / cell))};
}

/// Running weighted sums of one cluster around its seed.
struct ClusterSums {
  Eigen::Quaterniond q_seed;
  Eigen::Vector3d t_seed;
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  double weight = 0.0;
  int votes = 0;

  void add(const Eigen::Quaterniond& q_in, const Eigen::Vector3d& t, double w) {
    Eigen::Quaterniond q = q_in;
    if (q.dot(q_seed) < 0.0) q.coeffs() = -q.coeffs();
    q_sum += w * q.coeffs();
    t_sum += w * t;
    weight += w;
    ++votes;
  }
  PoseCluster mean() const {
    PoseCluster c;
    Eigen::Quaterniond q;
    q.coeffs() = q_sum.norm() > 0.0 ? Eigen::Vector4d(q_sum.normalized()) : q_seed.coeffs();
    c.T_scene_model = Isometry3d::Identity();
    c.T_scene_model.linear() = q.normalized().toRotationMatrix();
    c.T_scene_model.translation() = weight > 0.0 ? Eigen::Vector3d(t_sum / weight) : t_seed;
    c.weight = weight;
    c.votes = votes;
    return c;
  }
};


}  // namespace rpk::recognition::internal
