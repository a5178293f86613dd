#pragma once
// Points on a sphere shell around P: the Q1 / Q2 candidates of a vector pair (seed 003, chapter 2),
// |PQ| within `tolerance` of `radius`. Shared by model training and scene matching.
#include <cmath>
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition::internal {

/// `scratch` is reused across calls to avoid allocation; `valid`, when given, masks out points.
inline std::vector<std::uint32_t> sphere_shell(const KdTree& tree, const Vector3f& P, double radius, float tolerance,
                                               std::vector<Neighbor>& scratch, const std::vector<char>* valid = nullptr) {
  tree.radius(P, float(radius) + tolerance, scratch);
  std::vector<std::uint32_t> shell;
  for (const auto& x : scratch)
    if ((!valid || (*valid)[x.index]) && std::abs(std::sqrt(x.squared_distance) - float(radius)) <= tolerance)
      shell.push_back(x.index);
  return shell;
}

/// Both shells of radius r1 and r2 from one radius search (the larger radius plus the tolerance); each is
/// the same list, in the same order, as sphere_shell with that radius gives.
inline std::pair<std::vector<std::uint32_t>, std::vector<std::uint32_t>> sphere_shells(
    const KdTree& tree, const Vector3f& P, double r1, double r2, float tolerance, std::vector<Neighbor>& scratch,
    const std::vector<char>* valid = nullptr) {
  tree.radius(P, float(std::max(r1, r2)) + tolerance, scratch);
  std::pair<std::vector<std::uint32_t>, std::vector<std::uint32_t>> shells;
  const float b1 = float(r1) + tolerance, b2 = float(r2) + tolerance;
  for (const auto& x : scratch) {
    if (valid && !(*valid)[x.index]) continue;
    const float d = std::sqrt(x.squared_distance);
    if (std::abs(d - float(r1)) <= tolerance && x.squared_distance <= b1 * b1) shells.first.push_back(x.index);
    if (std::abs(d - float(r2)) <= tolerance && x.squared_distance <= b2 * b2) shells.second.push_back(x.index);
  }
  return shells;
}

}  // namespace rpk::recognition::internal
