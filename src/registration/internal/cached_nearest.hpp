#pragma once
// Exact gated nearest-neighbour association that skips the k-d tree when the previous answer provably
// still holds. Each query remembers, from its last tree search at position q_ref, the nearest target
// point j (distance d1) and a lower bound d2 on the distance of every other target point (the second
// nearest, or the search radius when there is none). After the query moves to q with delta = |q - q_ref|,
// the triangle inequality gives |q - p_j| <= d1 + delta and |q - p_k| >= d2 - delta for all k != j, so
// if d1 + delta < d2 - delta (with a rounding margin) j is still the unique nearest point and the search
// is skipped; likewise a query with nothing within the radius at q_ref has nothing within gate at q when
// gate + delta < radius. Near convergence ICP moves points by micrometres, so most searches are skipped,
// while the answer stays the one a full search would return (ties are never decided here).
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "rpk/search/kd_tree.hpp"

namespace rpk::registration_internal {

class CachedNearest {
 public:
  /// Forgets every remembered answer and sizes the cache for `n` queries.
  void reset(std::size_t n) {
    ref_q_.assign(n, Eigen::Vector3f::Zero());
    ref_j_.assign(n, kUnknown);
    ref_d1_.assign(n, 0.0f);
    ref_d2_.assign(n, 0.0f);
  }
  std::size_t size() const { return ref_j_.size(); }

  /// Nearest target point of query i at position q if it lies within `gate` [m] (else -1). The same
  /// answer as tree.nearest() followed by the gate test, up to float rounding at the gate itself (the
  /// caller applies its own gate test to the returned index). Sets `searched` when the tree was used.
  std::int32_t find(const KdTree& tree, std::size_t i, const Eigen::Vector3f& q, float gate, bool& searched) {
    searched = false;
    const std::int32_t j = ref_j_[i];
    if (j != kUnknown) {
      const float delta = (q - ref_q_[i]).norm();
      const float margin = kRelativeMargin * (q.cwiseAbs().maxCoeff() + ref_d2_[i]) + kAbsoluteMargin;
      if (j >= 0) {
        if (ref_d1_[i] + 2.0f * delta + margin < ref_d2_[i]) return j;
      } else if (gate + delta + margin < ref_d2_[i]) {
        return -1;
      }
    }
    searched = true;
    // Search a little beyond the gate so that points at the gate are decided by the caller's test.
    const float radius = gate * (1.0f + 1e-5f) + kAbsoluteMargin;
    Neighbor nb[2];
    const std::size_t found = tree.hybrid(q, radius, 2, nb);
    ref_q_[i] = q;
    if (found == 0) {
      ref_j_[i] = -1;
      ref_d2_[i] = radius;
      return -1;
    }
    ref_j_[i] = std::int32_t(nb[0].index);
    ref_d1_[i] = std::sqrt(nb[0].squared_distance);
    ref_d2_[i] = found == 2 ? std::sqrt(nb[1].squared_distance) : radius;
    return ref_j_[i];
  }

 private:
  static constexpr std::int32_t kUnknown = -2;
  static constexpr float kRelativeMargin = 4e-6f;   // float rounding of coordinates and distances
  static constexpr float kAbsoluteMargin = 1e-9f;  // [m]
  std::vector<Eigen::Vector3f> ref_q_;
  std::vector<std::int32_t> ref_j_;
  std::vector<float> ref_d1_, ref_d2_;
};

}  // namespace rpk::registration_internal
