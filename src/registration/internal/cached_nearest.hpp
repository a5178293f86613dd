#pragma once
// Exact gated nearest-neighbour association that skips the k-d tree when the previous answer provably
// still holds. Each query remembers, from its last tree search at position q_ref, its K nearest target
// points (the candidates) and a lower bound `bound` on the distance of every other target point from
// q_ref (the K-th distance, or the search radius when fewer were found). After the query moves to q
// with delta = |q - q_ref|, every non-candidate is at least bound - delta away (triangle inequality),
// so if the nearest candidate at q is closer than that (with a rounding margin), it is the nearest
// target point and the search is skipped; likewise, when no candidate is within the gate and
// gate + delta < bound, nothing is. Keeping K > 2 candidates lets a query move by a sizeable part of
// the point spacing (not only by half the gap between its two nearest points) before it must search
// again, which is what the first ICP iterations do. The answer stays the one a full search returns
// (distances between candidates are compared exactly; ties go to the smaller index, as in the tree).
// find_all answers a slice of consecutive (Morton-ordered) queries: the ones the cache cannot answer go
// to KdTree::hybrid_coherent together, which shares one gather of target points among nearby queries.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "rpk/search/kd_tree.hpp"

namespace rpk::registration_internal {

class CachedNearest {
 public:
  static constexpr int kCandidates = 3;

  /// Forgets every remembered answer and sizes the cache for `n` queries.
  void reset(std::size_t n) {
    entries_.assign(n, Entry{});
  }
  std::size_t size() const { return entries_.size(); }

  /// Nearest target point of query i at position q if it lies within `gate` [m] (else -1); `targets`
  /// are the tree's points. The same answer as tree.nearest() followed by the gate test, up to float
  /// rounding at the gate itself (the caller applies its own gate test to the returned index and may
  /// get an index beyond the gate). Sets `searched` when the tree was used.
  std::int32_t find(const KdTree& tree, const std::vector<Eigen::Vector3f>& targets, std::size_t i,
                    const Eigen::Vector3f& q, float gate, bool& searched) {
    std::int32_t answer = -1;
    float hint = std::numeric_limits<float>::infinity();
    searched = !reuse(targets, i, q, gate, answer, hint);
    if (!searched) return answer;
    Neighbor nb[kCandidates];
    std::uint32_t found = 0;
    tree.hybrid_coherent(&q, 1, search_radius(gate), kCandidates, nb, &found, &hint);
    return remember(i, q, nb, found, gate);
  }

  /// find() for the consecutive queries first .. first + count - 1 at positions q[0 .. count): answers[m] is
  /// query first + m's answer. The queries the cache cannot answer are searched together with
  /// KdTree::hybrid_coherent (nearby in the caller's Morton order), hinted by their old candidates. Returns
  /// how many were searched.
  std::size_t find_all(const KdTree& tree, const std::vector<Eigen::Vector3f>& targets, std::size_t first,
                       const Eigen::Vector3f* q, std::size_t count, float gate, std::int32_t* answers) {
    std::vector<std::uint32_t> miss;  // (per call: calls for disjoint slices run concurrently)
    std::vector<Eigen::Vector3f> miss_q;
    std::vector<float> miss_hint;
    miss.reserve(count);
    miss_q.reserve(count);
    miss_hint.reserve(count);
    for (std::size_t m = 0; m < count; ++m) {
      float hint = std::numeric_limits<float>::infinity();
      if (reuse(targets, first + m, q[m], gate, answers[m], hint)) continue;
      miss.push_back(std::uint32_t(m));
      miss_q.push_back(q[m]);
      miss_hint.push_back(hint);
    }
    const std::size_t misses = miss.size();
    if (misses == 0) return 0;
    std::vector<Neighbor> nb(misses * kCandidates);
    std::vector<std::uint32_t> found(misses);
    tree.hybrid_coherent(miss_q.data(), misses, search_radius(gate), kCandidates, nb.data(), found.data(), miss_hint.data());
    for (std::size_t s = 0; s < misses; ++s) {
      const std::uint32_t m = miss[s];
      answers[m] = remember(first + m, q[m], nb.data() + s * kCandidates, found[s], gate);
    }
    return misses;
  }

 private:
  /// Search a little beyond the gate so that points at the gate are decided by the caller's test.
  static float search_radius(float gate) { return gate * (1.0f + 1e-5f) + kAbsoluteMargin; }

  /// True (and `answer` set) when query i's remembered candidates provably still hold at q; otherwise
  /// `hint` is a squared distance its K-th nearest target point lies within (infinite when unknown).
  bool reuse(const std::vector<Eigen::Vector3f>& targets, std::size_t i, const Eigen::Vector3f& q, float gate,
             std::int32_t& answer, float& hint) const {
    const Entry& e = entries_[i];
    hint = std::numeric_limits<float>::infinity();
    if (e.count < 0) return false;
    const float delta = (q - e.q).norm();
    const float margin = kRelativeMargin * (q.cwiseAbs().maxCoeff() + e.bound) + kAbsoluteMargin;
    std::int32_t best = -1;
    float best_d2 = 0.0f, far_d2 = 0.0f;
    for (int s = 0; s < e.count; ++s) {
      const std::int32_t j = e.ids[std::size_t(s)];
      const float d2 = (q - targets[std::size_t(j)]).squaredNorm();
      far_d2 = std::max(far_d2, d2);
      if (best < 0 || d2 < best_d2 || (d2 == best_d2 && j < best)) {
        best = j;
        best_d2 = d2;
      }
    }
    const float reach = best < 0 ? gate : std::min(std::sqrt(best_d2), gate);
    if (reach + delta + margin < e.bound) {
      answer = best;
      return true;
    }
    // The K candidates bound the K-th nearest distance at q: a tighter start for the search.
    if (e.count == kCandidates) {
      const float limit = std::sqrt(far_d2) * (1.0f + kRelativeMargin) + margin;
      hint = limit * limit;
    }
    return false;
  }

  /// Stores the `found` nearest (nb, sorted) of a search of query i at q within search_radius(gate);
  /// returns the nearest or -1.
  std::int32_t remember(std::size_t i, const Eigen::Vector3f& q, const Neighbor* nb, std::uint32_t found, float gate) {
    Entry& e = entries_[i];
    e.q = q;
    e.count = std::int8_t(found);
    for (std::size_t s = 0; s < found; ++s) e.ids[s] = std::int32_t(nb[s].index);
    e.bound = found == std::uint32_t(kCandidates) ? std::sqrt(nb[kCandidates - 1].squared_distance) : search_radius(gate);
    return found == 0 ? -1 : std::int32_t(nb[0].index);
  }

  struct Entry {
    Eigen::Vector3f q = Eigen::Vector3f::Zero();        // position of the last search
    std::array<std::int32_t, kCandidates> ids{};        // the candidates, nearest first
    float bound = 0.0f;                                 // [m] every other target point is this far or more
    std::int8_t count = -1;                             // candidates found; -1 = never searched
  };
  static constexpr float kRelativeMargin = 4e-6f;   // float rounding of coordinates and distances
  static constexpr float kAbsoluteMargin = 1e-9f;  // [m]
  std::vector<Entry> entries_;
};

}  // namespace rpk::registration_internal
