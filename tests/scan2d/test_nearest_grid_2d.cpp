// NearestGrid2d (the 2D ICP's nearest-neighbour grid) against brute force on random and scan-like point
// sets: exact nearest, radius bound, seeded search; and coarse-to-fine 2D ICP recovering a known motion.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/registration/icp_2d.hpp"
#include "rpk/registration/nearest_grid_2d.hpp"

using namespace rpk;
using namespace rpk::registration;

namespace {
long brute(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& q, double max_d, double& d2) {
  long best = -1;
  double bd = max_d * max_d;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double d = (pts[i] - q).squaredNorm();
    if (d <= bd && (best < 0 || d < bd)) {
      bd = d;
      best = long(i);
    }
  }
  d2 = bd;
  return best;
}
}  // namespace

TEST(NearestGrid2d, MatchesBruteForceWithRadiusAndSeed) {
  Rng rng(4);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 600; ++i) pts.push_back({rng.uniform(-8, 8), rng.uniform(-3, 5)});
  for (int i = 0; i < 200; ++i) pts.push_back({2.0 + 0.03 * i, -1.0});  // a dense wall
  const NearestGrid2d grid(pts, 0.2);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d q(rng.uniform(-12, 12), rng.uniform(-7, 9));
    for (double r : {0.05, 0.3, 1.0, std::numeric_limits<double>::infinity()}) {
      double want = 0.0, got = -1.0;
      const long b = brute(pts, q, r, want);
      const long g = grid.nearest(q, got, r);
      ASSERT_EQ(g >= 0, b >= 0) << "q " << q.transpose() << " r " << r;
      if (b < 0) continue;
      EXPECT_DOUBLE_EQ(got, want);
      // Seeded with any point: still the exact nearest distance.
      const long seed = long(rng.uniform_int(0, int(pts.size()) - 1));
      double seeded = -1.0;
      const long s = grid.nearest(q, seeded, r, seed, (pts[std::size_t(seed)] - q).squaredNorm());
      ASSERT_GE(s, 0);
      EXPECT_DOUBLE_EQ(seeded, want);
    }
  }
  double d2 = 0.0;
  EXPECT_EQ(NearestGrid2d().nearest({0, 0}, d2), -1);
  EXPECT_THROW(NearestGrid2d(pts, 0.0), InvalidArgument);
  EXPECT_THROW(NearestGrid2d({{0.0, std::nan("")}}, 0.1), InvalidArgument);
}

TEST(NearestGrid2d, CoarseToFineIcpRecoversKnownMotion) {
  // Outline of an asymmetric room, 2 cm spacing; the source is the room seen from a moved pose.
  const std::vector<Eigen::Vector2d> c{{0, 0}, {5, 0}, {5, 2}, {3, 2}, {3, 4}, {1.5, 4.5}, {0, 4}};
  std::vector<Eigen::Vector2d> target;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector2d a = c[i], b = c[(i + 1) % c.size()];
    const int n = int((b - a).norm() / 0.02);
    for (int k = 0; k < n; ++k) target.push_back(a + (b - a) * (double(k) / n));
  }
  const SE2 T{0.12, -0.08, 0.05};
  Rng rng(2);
  std::vector<Eigen::Vector2d> source;
  for (std::size_t i = 0; i < target.size(); i += 3)
    source.push_back(T.inverse() * (target[i] + Eigen::Vector2d(rng.normal(0, 0.003), rng.normal(0, 0.003))));
  Icp2dSettings s;
  s.coarse_points = 100;  // ~430 source points: stride 4 first
  const auto r = icp_2d(source, target, SE2{}, s);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_NEAR(r.T_target_source.x, T.x, 3e-3);
  EXPECT_NEAR(r.T_target_source.y, T.y, 3e-3);
  EXPECT_NEAR(r.T_target_source.theta, T.theta, 2e-3);
  EXPECT_GT(r.inlier_fraction, 0.85);  // the last iterations used every point
}
