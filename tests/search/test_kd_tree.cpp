// KdTree against brute force on random 3D and 2D sets: exact index sets, sorted distances, batched ==
// single queries, identical results for 1 and 2 threads, empty trees and non-finite points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk {
namespace {

template <int Dim>
std::vector<Eigen::Matrix<float, Dim, 1>> random_points(std::size_t n, std::uint64_t seed, float half = 1.0f) {
  Rng rng(seed);
  std::vector<Eigen::Matrix<float, Dim, 1>> pts(n);
  for (auto& p : pts)
    for (int d = 0; d < Dim; ++d) p[d] = float(rng.uniform(-half, half));
  return pts;
}

template <int Dim>
float sq_dist(const Eigen::Matrix<float, Dim, 1>& a, const Eigen::Matrix<float, Dim, 1>& b) {
  float s = 0.0f;
  for (int d = 0; d < Dim; ++d) {
    const float diff = a[d] - b[d];
    s += diff * diff;
  }
  return s;
}

/// All (distance, index) pairs sorted; optionally restricted to a radius and truncated to k.
template <int Dim>
std::vector<Neighbor> brute_force(const std::vector<Eigen::Matrix<float, Dim, 1>>& pts, const Eigen::Matrix<float, Dim, 1>& q,
                                  std::size_t k, float radius) {
  std::vector<Neighbor> all;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) continue;
    const float d = sq_dist<Dim>(pts[i], q);
    if (radius < 0.0f || d <= radius * radius) all.push_back({std::uint32_t(i), d});
  }
  std::sort(all.begin(), all.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.squared_distance < b.squared_distance || (a.squared_distance == b.squared_distance && a.index < b.index);
  });
  if (all.size() > k) all.resize(k);
  return all;
}

std::vector<std::uint32_t> sorted_indices(const std::vector<Neighbor>& v) {
  std::vector<std::uint32_t> out;
  for (const auto& n : v) out.push_back(n.index);
  std::sort(out.begin(), out.end());
  return out;
}

void expect_sorted(const std::vector<Neighbor>& v) {
  for (std::size_t i = 1; i < v.size(); ++i) EXPECT_LE(v[i - 1].squared_distance, v[i].squared_distance);
}

template <int Dim>
void check_against_brute_force(std::size_t n, std::uint64_t seed) {
  const auto pts = random_points<Dim>(n, seed);
  const auto queries = random_points<Dim>(60, seed + 100, 1.2f);
  KdTreeT<Dim> tree(pts, {.leaf_size = 8});
  ASSERT_EQ(tree.size(), n);
  for (const auto& q : queries) {
    for (std::size_t k : {std::size_t(1), std::size_t(7), std::size_t(30)}) {
      const auto got = tree.knn(q, k);
      const auto want = brute_force<Dim>(pts, q, k, -1.0f);
      ASSERT_EQ(got.size(), want.size());
      EXPECT_EQ(sorted_indices(got), sorted_indices(want));
      expect_sorted(got);
      for (std::size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i].squared_distance, want[i].squared_distance, 1e-6f);
    }
    const float r = Dim == 3 ? 0.25f : 0.12f;
    const auto got_r = tree.radius(q, r);
    const auto want_r = brute_force<Dim>(pts, q, n, r);
    EXPECT_EQ(sorted_indices(got_r), sorted_indices(want_r));
    expect_sorted(got_r);
    const auto got_h = tree.hybrid(q, r, 5);
    const auto want_h = brute_force<Dim>(pts, q, 5, r);
    EXPECT_EQ(sorted_indices(got_h), sorted_indices(want_h));
    expect_sorted(got_h);
    Neighbor nn{};
    ASSERT_TRUE(tree.nearest(q, nn));
    EXPECT_EQ(nn.index, want_r.empty() ? brute_force<Dim>(pts, q, 1, -1.0f)[0].index : want_r[0].index);
  }
}

TEST(KdTree, MatchesBruteForce3D) { check_against_brute_force<3>(2000, 11); }
TEST(KdTree, MatchesBruteForce2D) { check_against_brute_force<2>(1500, 12); }

TEST(KdTree, RadiusHitsAtLeastOneTrueNeighbour) {
  // Radius searches around data points must find the point itself at distance 0.
  const auto pts = random_points<3>(500, 3);
  KdTree tree(pts);
  for (std::size_t i = 0; i < pts.size(); i += 37) {
    const auto r = tree.radius(pts[i], 0.0f);
    ASSERT_FALSE(r.empty());
    EXPECT_EQ(r[0].squared_distance, 0.0f);
  }
}

TEST(KdTree, UnsortedRadiusHoldsTheSameNeighbours) {
  const auto pts = random_points<3>(3000, 5);
  KdTree tree(pts);
  std::vector<Neighbor> unsorted;
  std::size_t total = 0;
  for (std::size_t i = 0; i < pts.size(); i += 53) {
    const auto sorted = tree.radius(pts[i], 0.3f);
    tree.radius_unsorted(pts[i], 0.3f, unsorted);
    auto by_index = [](const Neighbor& a, const Neighbor& b) { return a.index < b.index; };
    std::sort(unsorted.begin(), unsorted.end(), by_index);
    auto expected = sorted;
    std::sort(expected.begin(), expected.end(), by_index);
    ASSERT_EQ(unsorted.size(), expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k) {
      EXPECT_EQ(unsorted[k].index, expected[k].index);
      EXPECT_EQ(unsorted[k].squared_distance, expected[k].squared_distance);
    }
    total += expected.size();
  }
  EXPECT_GT(total, 1000u);
}

TEST(KdTree, TiesAreBrokenByIndex) {
  // A 2D grid with duplicates: many equal distances; the answer must be the smallest indices.
  std::vector<Eigen::Vector2f> pts;
  for (int rep = 0; rep < 3; ++rep)
    for (int y = 0; y < 10; ++y)
      for (int x = 0; x < 10; ++x) pts.emplace_back(float(x), float(y));
  KdTree2 tree(pts, {.leaf_size = 4});
  const Eigen::Vector2f q(4.0f, 4.0f);
  const auto got = tree.knn(q, 7);
  const auto want = brute_force<2>(pts, q, 7, -1.0f);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].index, want[i].index) << i;
    EXPECT_EQ(got[i].squared_distance, want[i].squared_distance);
  }
}

// Integer grid with duplicates: distances are exact small integers, so many neighbours sit exactly on the
// radius and at equal distances. Pruning must keep every point at distance <= radius (inclusive) and the
// smaller indices on ties, for queries inside, on split planes and outside the bounding box.
TEST(KdTree, ExactBoundariesAndTiesOnAGrid3D) {
  std::vector<Eigen::Vector3f> pts;
  for (int rep = 0; rep < 2; ++rep)
    for (int x = 0; x < 9; ++x)
      for (int y = 0; y < 7; ++y)
        for (int z = 0; z < 5; ++z) pts.emplace_back(float(x), float(y), float(z));
  const std::vector<Eigen::Vector3f> queries = {{4, 3, 2}, {4.5f, 3, 2}, {0, 0, 0}, {-2, 3, 2}, {12, -1, 7}, {3.5f, 2.5f, 1.5f}};
  for (const int leaf : {1, 5, 16}) {
    const KdTree tree(pts, {.leaf_size = leaf});
    for (const auto& q : queries) {
      for (const float r : {0.0f, 1.0f, 2.0f, 3.0f, 5.0f}) {
        const auto got = tree.radius(q, r);
        const auto want = brute_force<3>(pts, q, pts.size(), r);
        ASSERT_EQ(got.size(), want.size()) << "leaf " << leaf << " r " << r;
        for (std::size_t i = 0; i < got.size(); ++i) {
          EXPECT_EQ(got[i].index, want[i].index);
          EXPECT_EQ(got[i].squared_distance, want[i].squared_distance);
        }
        const auto hyb = tree.hybrid(q, r, 11);
        const auto want_h = brute_force<3>(pts, q, 11, r);
        ASSERT_EQ(hyb.size(), want_h.size());
        for (std::size_t i = 0; i < hyb.size(); ++i) EXPECT_EQ(hyb[i].index, want_h[i].index);
      }
      for (const std::size_t k : {std::size_t(1), std::size_t(9), std::size_t(27), std::size_t(100)}) {
        const auto got = tree.knn(q, k);
        const auto want = brute_force<3>(pts, q, k, -1.0f);
        ASSERT_EQ(got.size(), want.size());
        for (std::size_t i = 0; i < got.size(); ++i) {
          EXPECT_EQ(got[i].index, want[i].index) << "leaf " << leaf << " k " << k << " i " << i;
          EXPECT_EQ(got[i].squared_distance, want[i].squared_distance);
        }
      }
    }
  }
}

template <class Tree, class Points>
void expect_batch_equals_single(const Tree& tree, const Points& queries) {
  const auto knn = tree.knn_batch(queries, 12);
  const auto rad = tree.radius_batch(queries, 0.2f);
  const auto hyb = tree.hybrid_batch(queries, 0.2f, 6);
  ASSERT_EQ(knn.num_queries(), queries.size());
  ASSERT_EQ(rad.num_queries(), queries.size());
  ASSERT_EQ(hyb.num_queries(), queries.size());
  for (std::size_t q = 0; q < queries.size(); ++q) {
    auto check = [&](const NeighborLists& lists, const std::vector<Neighbor>& single) {
      ASSERT_EQ(lists.count(q), single.size());
      for (std::size_t j = 0; j < single.size(); ++j) {
        EXPECT_EQ(lists.indices[lists.offsets[q] + j], single[j].index);
        EXPECT_EQ(lists.squared_distances[lists.offsets[q] + j], single[j].squared_distance);
      }
    };
    check(knn, tree.knn(queries[q], 12));
    check(rad, tree.radius(queries[q], 0.2f));
    check(hyb, tree.hybrid(queries[q], 0.2f, 6));
  }
}

// The tree's own build must stay exact on inputs that strain a sliding-midpoint split: many identical
// points (more than a leaf, no split possible), points on a line, values a float ulp apart, and
// exponentially spaced coordinates (a deep, one-sided tree).
TEST(KdTree, DegenerateInputsStayExact) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 200; ++i) pts.emplace_back(1.0f, 2.0f, 3.0f);
  for (int i = 0; i < 200; ++i) pts.emplace_back(0.01f * float(i), 0.0f, 0.0f);
  float ulp = 5.0f;
  for (int i = 0; i < 40; ++i, ulp = std::nextafter(ulp, 10.0f)) pts.emplace_back(ulp, 5.0f, 5.0f);
  for (int i = 0; i < 120; ++i) pts.emplace_back(std::ldexp(1.0f, -i), std::ldexp(1.0f, -(i % 60)), -1.0f);
  const std::vector<Eigen::Vector3f> queries = {{1, 2, 3}, {0.5f, 0, 0}, {5, 5, 5}, {0, 0, -1}, {1e-20f, 1e-10f, -1}, {3, 3, 3}};
  for (const int leaf : {1, 4, 16}) {
    const KdTree tree(pts, {.leaf_size = leaf});
    ASSERT_EQ(tree.num_indexed(), pts.size());
    for (const auto& q : queries)
      for (const std::size_t k : {std::size_t(1), std::size_t(10), std::size_t(250)}) {
        const auto got = tree.knn(q, k);
        const auto want = brute_force<3>(pts, q, k, -1.0f);
        ASSERT_EQ(got.size(), want.size());
        for (std::size_t i = 0; i < got.size(); ++i) {
          EXPECT_EQ(got[i].index, want[i].index) << "leaf " << leaf << " k " << k << " i " << i;
          EXPECT_EQ(got[i].squared_distance, want[i].squared_distance);
        }
      }
  }
}

TEST(KdTree, BatchedEqualsSingleAndIsThreadCountIndependent) {
  const auto pts = random_points<3>(3000, 21);
  auto queries = random_points<3>(5000, 22);  // >= 4096: the Morton-ordered batch path
  queries[17] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());  // answered with an empty list
  KdTree one(pts, {.leaf_size = 16, .num_threads = 1});
  KdTree two(pts, {.leaf_size = 16, .num_threads = 2});
  expect_batch_equals_single(one, queries);
  const auto a = one.knn_batch(queries, 10);
  const auto b = two.knn_batch(queries, 10);
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_EQ(a.squared_distances, b.squared_distances);
  const auto ra = one.radius_batch(queries, 0.15f);
  const auto rb = two.radius_batch(queries, 0.15f);
  EXPECT_EQ(ra.offsets, rb.offsets);
  EXPECT_EQ(ra.indices, rb.indices);
  const auto sa = one.knn_self(8);
  const auto sb = two.knn_self(8);
  EXPECT_EQ(sa.indices, sb.indices);
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(sa.indices[sa.offsets[i]], i);  // self first
}

TEST(KdTree, SpatialOrderIsAPermutationOfIndexedPoints) {
  auto pts = random_points<3>(1000, 61);
  pts[5] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  KdTree tree(pts, {.leaf_size = 10});
  auto order = tree.spatial_order();
  ASSERT_EQ(order.size(), 999u);
  // Consecutive entries are spatially close: mean step far below the mean random pair distance (~1.3).
  double step = 0.0;
  for (std::size_t i = 1; i < order.size(); ++i) step += (pts[order[i]] - pts[order[i - 1]]).norm();
  EXPECT_LT(step / double(order.size() - 1), 0.5);
  std::sort(order.begin(), order.end());
  for (std::size_t i = 0, j = 0; i < 1000; ++i) {
    if (i == 5) continue;
    EXPECT_EQ(order[j++], i);
  }
}

TEST(KdTree, BatchedEqualsSingle2D) {
  const auto pts = random_points<2>(2000, 31);
  const auto queries = random_points<2>(4500, 32);
  KdTree2 tree(pts, {.num_threads = 2});
  expect_batch_equals_single(tree, queries);
}

TEST(KdTree, EmptyTree) {
  KdTree tree(std::vector<Eigen::Vector3f>{});
  EXPECT_EQ(tree.size(), 0u);
  EXPECT_TRUE(tree.knn(Eigen::Vector3f::Zero(), 5).empty());
  EXPECT_TRUE(tree.radius(Eigen::Vector3f::Zero(), 1.0f).empty());
  EXPECT_TRUE(tree.hybrid(Eigen::Vector3f::Zero(), 1.0f, 3).empty());
  Neighbor nn{};
  EXPECT_FALSE(tree.nearest(Eigen::Vector3f::Zero(), nn));
  const auto lists = tree.knn_batch({Eigen::Vector3f::Zero(), Eigen::Vector3f::Ones()}, 4);
  ASSERT_EQ(lists.num_queries(), 2u);
  EXPECT_EQ(lists.count(0), 0u);
  EXPECT_TRUE(lists.indices.empty());
}

TEST(KdTree, FewerPointsThanK) {
  const auto pts = random_points<3>(5, 41);
  KdTree tree(pts);
  EXPECT_EQ(tree.knn(Eigen::Vector3f::Zero(), 30).size(), 5u);
  const auto lists = tree.knn_batch(pts, 30);
  for (std::size_t q = 0; q < pts.size(); ++q) EXPECT_EQ(lists.count(q), 5u);
}

TEST(KdTree, NonFinitePointsAreSkippedButIndicesStayAligned) {
  auto pts = random_points<3>(400, 51);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  pts[0] = Eigen::Vector3f(nan, 0, 0);
  pts[17] = Eigen::Vector3f(0, std::numeric_limits<float>::infinity(), 0);
  KdTree tree(pts);
  EXPECT_EQ(tree.size(), 400u);
  EXPECT_EQ(tree.num_indexed(), 398u);
  for (std::size_t i = 1; i < pts.size(); i += 13) {
    if (i == 17) continue;
    const auto got = tree.knn(pts[i], 10);
    const auto want = brute_force<3>(pts, pts[i], 10, -1.0f);
    EXPECT_EQ(sorted_indices(got), sorted_indices(want));
    EXPECT_EQ(got[0].index, i);
  }
  EXPECT_TRUE(tree.knn(pts[0], 3).empty());  // NaN query: no answer
}

TEST(KdTree, RejectsBadSettings) {
  EXPECT_THROW(KdTree(random_points<3>(10, 1), {.leaf_size = 0}), InvalidArgument);
}

}  // namespace
}  // namespace rpk
