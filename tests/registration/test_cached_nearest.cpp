// CachedNearest (src/registration/internal/cached_nearest.hpp): the reused k-d tree answers must equal a
// brute-force gated nearest neighbour for queries that move by small and large steps, including queries
// with no point within the gate, a shrinking gate, and exact duplicates in the target (ties). find_all (a
// slice of Morton-ordered queries at once, the misses searched with KdTree::hybrid_coherent) must give the
// same answers as one find() per query.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "registration/internal/cached_nearest.hpp"
#include "registration/internal/morton_order.hpp"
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
      const std::int32_t got = cache.find(tree, tgt, i, q[i], gate, searched);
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

TEST(CachedNearest, FindAllEqualsOneFindPerQuery) {
  rpk::Rng rng(9);
  // A sheet of target points (5 mm spacing) with exact duplicates; the queries are a noisy copy of part
  // of it, some far off the sheet, visited in Z-order like ICP's source, and moved like ICP converging.
  std::vector<Eigen::Vector3f> tgt;
  for (int u = 0; u < 50; ++u)
    for (int v = 0; v < 50; ++v)
      tgt.emplace_back(0.005f * float(u), 0.005f * float(v), 0.002f * float(std::sin(0.4 * u) * std::cos(0.3 * v)));
  for (int d = 0; d < 20; ++d) tgt.push_back(tgt[std::size_t(d * 113)]);
  const rpk::KdTree tree(tgt, {16, 1});
  std::vector<Eigen::Vector3f> raw;
  for (int i = 0; i < 1500; ++i) {
    Eigen::Vector3f p = tgt[std::size_t(rng.uniform_int(0, int(tgt.size()) - 1))];
    p += Eigen::Vector3f(float(rng.normal(0, 0.001)), float(rng.normal(0, 0.001)), float(rng.normal(0, 0.001)));
    if (i % 40 == 0) p.z() += 0.05f;  // nothing within the gate
    raw.push_back(p);
  }
  std::vector<std::size_t> all(raw.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::vector<Eigen::Vector3f> q;
  for (std::size_t i : rpk::registration_internal::morton_order(raw, all)) q.push_back(raw[i]);

  rpk::registration_internal::CachedNearest batch, single;
  batch.reset(q.size());
  single.reset(q.size());
  std::vector<std::int32_t> got(q.size());
  std::size_t searched = 0, compared = 0;
  float gate = 0.02f;
  for (int step = 0; step < 12; ++step) {
    const double size = 0.01 * std::pow(0.5, step);
    const Eigen::Vector3f shift(float(rng.normal(0, size)), float(rng.normal(0, size)), float(rng.normal(0, size)));
    for (auto& p : q) p += shift;
    for (std::size_t b = 0; b < q.size(); b += 128) {
      const std::size_t n = std::min<std::size_t>(128, q.size() - b);
      searched += batch.find_all(tree, tgt, b, q.data() + b, n, gate, got.data() + b);
    }
    for (std::size_t i = 0; i < q.size(); ++i) {
      bool s = false;
      const std::int32_t want = single.find(tree, tgt, i, q[i], gate, s);
      ASSERT_EQ(got[i], want) << "step " << step << " query " << i;
      const std::int32_t brute = brute_force(tgt, q[i], gate);
      if (brute >= 0) {
        ASSERT_GE(got[i], 0) << "step " << step << " query " << i;
        EXPECT_FLOAT_EQ((q[i] - tgt[std::size_t(got[i])]).squaredNorm(), (q[i] - tgt[std::size_t(brute)]).squaredNorm());
        ++compared;
      }
    }
    gate *= 0.9f;
  }
  EXPECT_GT(compared, q.size() * 6);          // most queries had a neighbour within the gate
  EXPECT_GT(searched, q.size());              // the batch search ran (every query at the first step)
  EXPECT_LT(searched, q.size() * 12 * 3 / 4);  // and the cache still answered a good part without it
}

}  // namespace
