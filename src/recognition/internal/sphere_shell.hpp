#pragma once
// Points on a sphere shell around P: the Q1 / Q2 candidates of a vector pair (seed 003, chapter 2),
// |PQ| within `tolerance` of `radius`. Shared by model training and scene matching.
#include <cmath>
#include <cstdint>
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

}  // namespace rpk::recognition::internal
