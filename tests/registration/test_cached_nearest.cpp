// CachedNearest (src/registration/internal/cached_nearest.hpp): the reused k-d tree answers must equal a
// brute-force gated nearest neighbour for queries that move by small and large steps, including queries
// with no point within the gate, a shrinking gate, and exact duplicates in the target (ties).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "registration/internal/cached_nearest.hpp"
#include "rpk/core/random.hpp"

namespace {

std::int32_t brute_force(const std::vector<Eigen::Vector3f>& pts, const Eigen::Vector3f& q, float gate) {
  std::int32_t best = -1;
  float best_d2 = std::numeric_limits<float>::infinity();
  for (std::size_t j = 0; j < pts.size(); ++j) {
    const float d2 = (q - pts[j]).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = std::int32_t(j);
    }
  }
  return best >= 0 && std::sqrt(best_d2) <= gate * (1.0f + 1e-5f) ? best : -1;
}

TEST(CachedNearest, MatchesBruteForceWhileQueriesMove) {
  rpk::Rng rng(5);
  // A bumpy sheet of target points (1 cm spacing) plus a few exact duplicates.
  std::vector<Eigen::Vector3f> tgt;
  for (int u = 0; u < 40; ++u)
    for (int v = 0; v < 40; ++v)
      tgt.emplace_back(0.01f * float(u), 0.01f * float(v), 0.003f * float(std::sin(0.3 * u) * std::cos(0.2 * v)));
  for (int d = 0; d < 10; ++d) tgt.push_back(tgt[std::size_t(d * 97)]);
  const rpk::KdTree tree(tgt, {8, 1});
  std::vector<Eigen::Vector3f> q(500);
  for (auto& p : q) p = Eigen::Vector3f(float(rng.uniform(-0.05, 0.45)), float(rng.uniform(-0.05, 0.45)), float(rng.uniform(-0.02, 0.02)));
  rpk::registration_internal::CachedNearest cache;
  cache.reset(q.size());
  std::size_t searches = 0, lookups = 0, unmatched = 0;
  float gate = 0.03f;
  for (int step = 0; step < 40; ++step) {
    // Large moves first, then ever smaller ones, like ICP converging; the gate shrinks on the way.
    const double size = 0.02 * std::pow(0.6, step);
    const Eigen::Vector3f shift(float(rng.normal(0, size)), float(rng.normal(0, size)), float(rng.normal(0, size)));
    for (std::size_t i = 0; i < q.size(); ++i) {
      q[i] += shift + Eigen::Vector3f(float(rng.normal(0, 0.1 * size)), 0.0f, 0.0f);
      bool searched = false;
      const std::int32_t got = cache.find(tree, i, q[i], gate, searched);
      const std::int32_t want = brute_force(tgt, q[i], gate);
      ++lookups;
      searches += searched ? 1 : 0;
      unmatched += want < 0 ? 1 : 0;
      if (want < 0) {
        // Nothing within the gate: the cache may return -1 or a point beyond the gate (caller gates).
        if (got >= 0) {
          EXPECT_GT((q[i] - tgt[std::size_t(got)]).norm(), gate * (1.0f - 1e-5f));
        }
        continue;
      }
      ASSERT_GE(got, 0) << "step " << step << " query " << i;
      // Equal distance is enough (duplicates are ties); otherwise the very same index.
      EXPECT_FLOAT_EQ((q[i] - tgt[std::size_t(got)]).squaredNorm(), (q[i] - tgt[std::size_t(want)]).squaredNorm())
          << "step " << step << " query " << i;
    }
    if (step % 10 == 9) gate *= 0.8f;
  }
  EXPECT_GT(unmatched, 0u);                // some queries lie outside the gate
  EXPECT_LT(searches, lookups / 2);        // and most lookups were answered without the tree
}

}  // namespace
