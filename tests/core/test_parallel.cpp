#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "rpk/core/parallel.hpp"
#include "rpk/core/random.hpp"

using namespace rpk;

TEST(Parallel, ForCoversEveryIndexOnce) {
  std::vector<std::atomic<int>> hits(10007);
  parallel_for(hits.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) hits[i]++;
  }, {.num_threads = 2, .grain = 100});
  for (auto& h : hits) EXPECT_EQ(h.load(), 1);
}

TEST(Parallel, ReductionIsIdenticalForAnyThreadCount) {
  std::vector<double> x(100000);
  Rng rng(7);
  for (auto& v : x) v = rng.normal(0, 1e6);
  auto sum = [&](int threads) {
    return parallel_reduce(
        x.size(), 0.0,
        [&](std::size_t b, std::size_t e) {
          double s = 0;
          for (std::size_t i = b; i < e; ++i) s += x[i];
          return s;
        },
        [](double a, double b) { return a + b; }, {.num_threads = threads, .grain = 333});
  };
  const double s1 = sum(1);
  EXPECT_EQ(s1, sum(2));
  EXPECT_EQ(s1, sum(4));
}

TEST(Parallel, ExceptionsPropagate) {
  EXPECT_THROW(parallel_for(1000, [](std::size_t b, std::size_t) { if (b >= 500) throw std::runtime_error("x"); },
                            {.num_threads = 2, .grain = 10}),
               std::runtime_error);
}

TEST(Random, SeededAndDistinctSamples) {
  Rng a(3), b(3);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.uniform(), b.uniform());
  auto idx = a.sample_indices(100, 100);
  std::sort(idx.begin(), idx.end());
  for (std::size_t i = 0; i < 100; ++i) EXPECT_EQ(idx[i], i);
  double m = 0, s = 0;
  Rng r(11);
  for (int i = 0; i < 20000; ++i) {
    const double v = r.normal();
    m += v;
    s += v * v;
  }
  EXPECT_NEAR(m / 20000, 0.0, 0.03);
  EXPECT_NEAR(s / 20000, 1.0, 0.05);
}
