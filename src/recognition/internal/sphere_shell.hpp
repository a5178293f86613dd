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

// Shell members in the order a sorted radius search lists them (distance, then index): only the shell is
// sorted, not the whole ball inside it.
inline std::vector<std::uint32_t> in_search_order(std::vector<Neighbor>& members) {
  std::sort(members.begin(), members.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.squared_distance < b.squared_distance || (a.squared_distance == b.squared_distance && a.index < b.index);
  });
  std::vector<std::uint32_t> out(members.size());
  for (std::size_t i = 0; i < members.size(); ++i) out[i] = members[i].index;
  return out;
}

/// `scratch` is reused across calls to avoid allocation; `valid`, when given, masks out points.
inline std::vector<std::uint32_t> sphere_shell(const KdTree& tree, const Vector3f& P, double radius, float tolerance,
                                               std::vector<Neighbor>& scratch, const std::vector<char>* valid = nullptr) {
  tree.radius_unsorted(P, float(radius) + tolerance, scratch);
  std::vector<Neighbor> shell;
  for (const auto& x : scratch)
    if ((!valid || (*valid)[x.index]) && std::abs(std::sqrt(x.squared_distance) - float(radius)) <= tolerance)
      shell.push_back(x);
  return in_search_order(shell);
}

/// Both shells of radius r1 and r2 from one radius search (the larger radius plus the tolerance); each is
/// the same list, in the same order, as sphere_shell with that radius gives.
inline std::pair<std::vector<std::uint32_t>, std::vector<std::uint32_t>> sphere_shells(
    const KdTree& tree, const Vector3f& P, double r1, double r2, float tolerance, std::vector<Neighbor>& scratch,
    const std::vector<char>* valid = nullptr) {
  tree.radius_unsorted(P, float(std::max(r1, r2)) + tolerance, scratch);
  std::vector<Neighbor> first, second;
  const float b1 = float(r1) + tolerance, b2 = float(r2) + tolerance;
  for (const auto& x : scratch) {
    if (valid && !(*valid)[x.index]) continue;
    const float d = std::sqrt(x.squared_distance);
    if (std::abs(d - float(r1)) <= tolerance && x.squared_distance <= b1 * b1) first.push_back(x);
    if (std::abs(d - float(r2)) <= tolerance && x.squared_distance <= b2 * b2) second.push_back(x);
  }
  return {in_search_order(first), in_search_order(second)};
}

}  // namespace rpk::recognition::internal
