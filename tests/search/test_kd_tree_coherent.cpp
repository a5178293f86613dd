// KdTree::hybrid_coherent (groups of nearby queries sharing one gather) against brute force: the same
// neighbours, in the same order, with bit-identical distances as a per-query hybrid search, for random
// clouds, a surface with exact duplicate points, queries far from everything, radius 0 and infinity,
// non-finite queries (whole empty groups), and right, too small, too large and NaN bound hints.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "rpk/core/random.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk {
namespace {

template <int Dim>
using PointsT = std::vector<Eigen::Matrix<float, Dim, 1>>;

/// Points within `radius` of q (inclusive), the max_k smallest (squared distance, index) pairs, sorted;
/// distances summed axis after axis like the tree's.
template <int Dim>
std::vector<Neighbor> brute_hybrid(const PointsT<Dim>& pts, const Eigen::Matrix<float, Dim, 1>& q, float radius, std::size_t max_k) {
  std::vector<Neighbor> all;
  if (!q.allFinite()) return all;
  const float r2 = radius * radius;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) continue;
    float d = 0.0f;
    for (int a = 0; a < Dim; ++a) {
      const float t = q[a] - pts[i][a];
      d += t * t;
    }
    if (d <= r2) all.push_back({std::uint32_t(i), d});
  }
  std::sort(all.begin(), all.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.squared_distance < b.squared_distance || (a.squared_distance == b.squared_distance && a.index < b.index);
  });
  if (all.size() > max_k) all.resize(max_k);
  return all;
}

/// hybrid_coherent over all queries (with optional hints) equals brute force and per-query hybrid().
template <int Dim>
void expect_coherent_exact(const KdTreeT<Dim>& tree, const PointsT<Dim>& queries, float radius, std::size_t max_k,
                           const std::vector<float>* hints, const std::string& what) {
  std::vector<Neighbor> out(queries.size() * max_k, Neighbor{0xdeadbeefu, -1.0f});
  std::vector<std::uint32_t> counts(queries.size(), 12345u);
  tree.hybrid_coherent(queries.data(), queries.size(), radius, max_k, out.data(), counts.data(), hints ? hints->data() : nullptr);
  std::size_t answered = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const auto want = brute_hybrid<Dim>(tree.points(), queries[i], radius, max_k);
    const auto single = tree.hybrid(queries[i], radius, max_k);
    ASSERT_EQ(single.size(), want.size()) << what << ": per-query hybrid disagrees with brute force at query " << i;
    ASSERT_EQ(counts[i], want.size()) << what << ": query " << i << " radius " << radius << " k " << max_k;
    for (std::size_t j = 0; j < want.size(); ++j) {
      const Neighbor& got = out[i * max_k + j];
      ASSERT_EQ(got.index, want[j].index) << what << ": query " << i << " rank " << j;
      ASSERT_EQ(got.squared_distance, want[j].squared_distance) << what << ": query " << i << " rank " << j;
      ASSERT_EQ(got.index, single[j].index) << what << ": query " << i << " rank " << j;
    }
    answered += want.empty() ? 0 : 1;
  }
  EXPECT_GT(answered, 0u) << what << ": no query found anything, the case tests nothing";
}

/// Queries along a random walk: consecutive queries are close, as in Morton order, with a few jumps.
PointsT<3> walk_queries(std::size_t n, float step, float extent, std::uint64_t seed) {
  Rng rng(seed);
  PointsT<3> q;
  Eigen::Vector3f p(0.0f, 0.0f, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    if (rng.uniform(0, 1) < 0.02)  // a jump
      p = Eigen::Vector3f(float(rng.uniform(-extent, extent)), float(rng.uniform(-extent, extent)), float(rng.uniform(-extent, extent)));
    p += step * Eigen::Vector3f(float(rng.normal()), float(rng.normal()), float(rng.normal()));
    q.push_back(p);
  }
  return q;
}

TEST(KdTreeCoherent, RandomCloudMatchesBruteForce) {
  Rng rng(11);
  PointsT<3> pts(3000);
  for (auto& p : pts) p = Eigen::Vector3f(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)));
  const KdTree tree(pts, {8, 1});
  const auto queries = walk_queries(700, 0.02f, 1.2f, 3);
  for (const std::size_t k : {std::size_t(1), std::size_t(3), std::size_t(10)})
    for (const float radius : {0.05f, 0.2f, 0.6f, std::numeric_limits<float>::infinity()})
      expect_coherent_exact<3>(tree, queries, radius, k, nullptr, "random k" + std::to_string(k) + " r" + std::to_string(radius));
}

TEST(KdTreeCoherent, SurfaceWithDuplicatesAndFarQueries) {
  // A bumpy sheet (5 mm spacing) on which every 7th point appears three times (exact ties), queried by
  // points walking near it, some far above it (nothing within the radius), some exactly on target points.
  PointsT<3> pts;
  for (int u = 0; u < 60; ++u)
    for (int v = 0; v < 60; ++v) {
      const Eigen::Vector3f p(0.005f * float(u), 0.005f * float(v), 0.004f * std::sin(0.2f * float(u)) * std::cos(0.15f * float(v)));
      pts.push_back(p);
      if ((u * 60 + v) % 7 == 0) {
        pts.push_back(p);
        pts.push_back(p);
      }
    }
  const KdTree tree(pts, {16, 1});
  Rng rng(4);
  PointsT<3> queries;
  for (int i = 0; i < 900; ++i) {
    const float s = 0.0003f * float(i);
    Eigen::Vector3f q(0.15f + 0.1f * std::cos(s * 40.0f), 0.15f + 0.1f * std::sin(s * 37.0f), float(rng.normal(0.0, 0.002)));
    if (i % 50 >= 45) q.z() += 0.5f;                 // far away: nothing within the radius
    if (i % 97 == 0) q = pts[std::size_t(i) % pts.size()];  // exactly on a (maybe duplicated) point
    queries.push_back(q);
  }
  for (const std::size_t k : {std::size_t(1), std::size_t(3)}) {
    expect_coherent_exact<3>(tree, queries, 0.01f, k, nullptr, "surface k" + std::to_string(k));
    expect_coherent_exact<3>(tree, queries, 0.0f, k, nullptr, "surface radius 0 k" + std::to_string(k));
  }
}

TEST(KdTreeCoherent, AnyHintGivesTheExactAnswer) {
  Rng rng(8);
  PointsT<3> pts(2000);
  for (auto& p : pts) p = Eigen::Vector3f(float(rng.uniform(0, 1)), float(rng.uniform(0, 1)), float(rng.uniform(0, 0.05)));
  const KdTree tree(pts, {12, 1});
  const auto queries = walk_queries(500, 0.01f, 0.6f, 9);
  const std::size_t k = 3;
  const float radius = 0.1f;
  std::vector<float> exact(queries.size()), small(queries.size()), large(queries.size()), odd(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const auto want = brute_hybrid<3>(pts, queries[i], radius, k);
    exact[i] = want.size() == k ? want[k - 1].squared_distance : radius * radius;
    small[i] = 0.25f * exact[i];  // too small: the query must fall back to a full search
    large[i] = 9.0f * exact[i] + 1.0f;
    const float weird[] = {std::numeric_limits<float>::quiet_NaN(), -1.0f, 0.0f, std::numeric_limits<float>::infinity()};
    odd[i] = weird[i % 4];
  }
  expect_coherent_exact<3>(tree, queries, radius, k, &exact, "exact hints");
  expect_coherent_exact<3>(tree, queries, radius, k, &small, "too small hints");
  expect_coherent_exact<3>(tree, queries, radius, k, &large, "too large hints");
  expect_coherent_exact<3>(tree, queries, radius, k, &odd, "NaN / negative / zero / infinite hints");
}

TEST(KdTreeCoherent, NonFiniteQueriesEmptyGroupsAndEmptyTrees) {
  Rng rng(2);
  PointsT<3> pts(500);
  for (auto& p : pts) p = Eigen::Vector3f(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)));
  pts[17] = Eigen::Vector3f(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f);  // not indexed, never returned
  const KdTree tree(pts, {8, 1});
  PointsT<3> queries = walk_queries(100, 0.05f, 1.0f, 5);
  const Eigen::Vector3f nan_q(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f);
  for (std::size_t i = 16; i < 48; ++i) queries[i] = nan_q;  // two whole groups of 16 without a finite query
  queries[60] = Eigen::Vector3f(std::numeric_limits<float>::infinity(), 0.0f, 0.0f);
  queries[61] = pts[17];
  expect_coherent_exact<3>(tree, queries, 0.3f, 4, nullptr, "non-finite queries");
  expect_coherent_exact<3>(tree, queries, 0.3f, 1000, nullptr, "max_k above the indexed points");

  // No query, an empty tree, a tree of only NaN points, a negative or NaN radius, max_k 0: nothing found.
  std::vector<Neighbor> out(queries.size() * 2);
  std::vector<std::uint32_t> counts(queries.size(), 7u);
  tree.hybrid_coherent(queries.data(), 0, 0.3f, 2, out.data(), counts.data());
  EXPECT_EQ(counts[0], 7u);
  const KdTree empty(PointsT<3>{}, {8, 1});
  const KdTree all_nan(PointsT<3>(5, nan_q), {8, 1});
  for (const KdTree* t : {&empty, &all_nan}) {
    std::fill(counts.begin(), counts.end(), 7u);
    t->hybrid_coherent(queries.data(), queries.size(), 0.3f, 2, out.data(), counts.data());
    EXPECT_TRUE(std::all_of(counts.begin(), counts.end(), [](std::uint32_t c) { return c == 0; }));
  }
  for (const float bad : {-1.0f, std::numeric_limits<float>::quiet_NaN()}) {
    std::fill(counts.begin(), counts.end(), 7u);
    tree.hybrid_coherent(queries.data(), queries.size(), bad, 2, out.data(), counts.data());
    EXPECT_TRUE(std::all_of(counts.begin(), counts.end(), [](std::uint32_t c) { return c == 0; })) << "radius " << bad;
  }
  std::fill(counts.begin(), counts.end(), 7u);
  tree.hybrid_coherent(queries.data(), queries.size(), 0.3f, 0, out.data(), counts.data());
  EXPECT_TRUE(std::all_of(counts.begin(), counts.end(), [](std::uint32_t c) { return c == 0; }));
}

TEST(KdTreeCoherent, TwoDimensionalGrid) {
  // A regular grid: many exact distance ties, broken by index.
  PointsT<2> pts;
  for (int x = 0; x < 40; ++x)
    for (int y = 0; y < 40; ++y) pts.emplace_back(0.1f * float(x), 0.1f * float(y));
  const KdTree2 tree(pts, {6, 1});
  PointsT<2> queries;
  for (int i = 0; i < 400; ++i) queries.emplace_back(0.05f * float(i % 80), 0.1f * float(i / 20) + 0.05f * float(i % 2));
  for (const std::size_t k : {std::size_t(1), std::size_t(4), std::size_t(9)})
    expect_coherent_exact<2>(tree, queries, 0.15f, k, nullptr, "grid k" + std::to_string(k));
}

}  // namespace
}  // namespace rpk
