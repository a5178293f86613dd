// The fast paths of global registration against ground truth: the blocked brute-force descriptor
// matcher equals a plain nearest-neighbour reference (ties to the smallest index, empty descriptors
// skipped, any thread count), and RANSAC (with its early-abandoned inlier counts) and FGR (with its
// counter-based parallel tuple test) recover a known transform from synthetic correspondences with a
// known inlier set, identically for any thread count.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "registration/registration_scenes.hpp"
#include "rpk/registration/correspondences.hpp"
#include "rpk/registration/fgr.hpp"
#include "rpk/registration/global_ransac.hpp"
#include "testing/scenes.hpp"

namespace reg = rpk::registration;
using rpk::FpfhDescriptor;
using rpk::Isometry3d;
using rpk::test::rotation_error_deg;
using rpk::test::translation_error;

namespace {

/// Small-integer descriptors: every squared distance is an exact integer in float, so ties are exact
/// and the reference below is the ground truth bit for bit. `duplicates` copies earlier descriptors
/// (exact ties), `zeros` leaves some all-zero (must be skipped).
std::vector<FpfhDescriptor> integer_descriptors(std::size_t n, std::uint64_t seed, std::size_t duplicates, std::size_t zeros) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> bin(0, 6);
  std::vector<FpfhDescriptor> d(n);
  for (auto& x : d)
    for (auto& v : x) v = float(bin(rng));
  for (std::size_t k = 0; k < duplicates; ++k) d[(k * 37 + 11) % n] = d[(k * 13) % n];
  for (std::size_t k = 0; k < zeros; ++k) d[(k * 29 + 5) % n] = FpfhDescriptor{};
  return d;
}

bool is_zero(const FpfhDescriptor& d) {
  for (float v : d)
    if (v != 0.0f) return false;
  return true;
}

/// Nearest non-empty descriptor of `to` for `q` (exact integer distances), ties to the smallest index.
std::int64_t nearest(const FpfhDescriptor& q, const std::vector<FpfhDescriptor>& to, double* d2_out) {
  std::int64_t best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < to.size(); ++j) {
    if (is_zero(to[j])) continue;
    double d2 = 0.0;
    for (std::size_t c = 0; c < q.size(); ++c) d2 += (double(q[c]) - double(to[j][c])) * (double(q[c]) - double(to[j][c]));
    if (d2 < best_d2) {
      best_d2 = d2;
      best = std::int64_t(j);
    }
  }
  if (d2_out) *d2_out = best_d2;
  return best;
}

std::vector<reg::Correspondence> reference_matches(const std::vector<FpfhDescriptor>& s, const std::vector<FpfhDescriptor>& t,
                                                   bool mutual) {
  std::vector<reg::Correspondence> out;
  std::vector<std::int64_t> t2s(t.size(), -1);
  for (std::size_t j = 0; j < t.size(); ++j)
    if (mutual && !is_zero(t[j])) t2s[j] = nearest(t[j], s, nullptr);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (is_zero(s[i])) continue;
    double d2 = 0.0;
    const std::int64_t j = nearest(s[i], t, &d2);
    if (j < 0) continue;
    if (mutual && t2s[std::size_t(j)] != std::int64_t(i)) continue;
    out.push_back({std::uint32_t(i), std::uint32_t(j), float(std::sqrt(d2))});
  }
  return out;
}

/// Source points in a 1 m cube, the first `num_inliers` correspondences exact under T_gt (plus noise),
/// the rest pointing at random target points far apart.
struct SyntheticPairs {
  rpk::PointCloud source, target;
  std::vector<reg::Correspondence> correspondences;
  Isometry3d T_gt;
};

SyntheticPairs synthetic_pairs(std::size_t num_inliers, std::size_t num_outliers, double noise, std::uint64_t seed) {
  SyntheticPairs p;
  p.T_gt = rpk::test::random_transform(2.8, 1.0, seed);  // up to ~160 deg
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::normal_distribution<float> g(0.0f, float(noise));
  const std::size_t n = num_inliers + num_outliers;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f s(u(rng), u(rng), u(rng));
    p.source.positions.push_back(s);
    Eigen::Vector3f t = (p.T_gt * s.cast<double>()).cast<float>() + Eigen::Vector3f(g(rng), g(rng), g(rng));
    if (i >= num_inliers) t = (p.T_gt * Eigen::Vector3d(u(rng), u(rng), u(rng))).cast<float>();  // a wrong partner
    p.target.positions.push_back(t);
    p.correspondences.push_back({std::uint32_t(i), std::uint32_t(i), 0.0f});
  }
  // Shuffle so inliers are spread over the blocks of the inlier count.
  std::shuffle(p.correspondences.begin(), p.correspondences.end(), rng);
  return p;
}

}  // namespace

TEST(GlobalSolversExact, BruteForceMatcherEqualsNearestNeighbourReference) {
  // Sizes that are not multiples of the 8-lane blocks, the 4-row steps or the 64-row chunks; the
  // second source is large enough for chunks of more than 64 rows (at most 64 chunks).
  const auto s = integer_descriptors(203, 1, 25, 7);
  const auto t = integer_descriptors(157, 2, 20, 5);
  const auto s_large = integer_descriptors(4203, 4, 300, 11);
  for (bool mutual : {true, false})
    for (const auto* src : {&s, &s_large}) {
      const auto ref = reference_matches(*src, t, mutual);
      ASSERT_GT(ref.size(), mutual ? 10u : 150u);
      for (int threads : {1, 2, 3}) {
        const auto got = reg::match_features(*src, t, {mutual, threads});
        ASSERT_EQ(got.size(), ref.size()) << "mutual " << mutual << " threads " << threads;
        for (std::size_t k = 0; k < ref.size(); ++k) {
          EXPECT_EQ(got[k].source, ref[k].source) << k;
          EXPECT_EQ(got[k].target, ref[k].target) << k;
          EXPECT_FLOAT_EQ(got[k].feature_distance, ref[k].feature_distance) << k;
        }
      }
    }
  // A permuted copy of the target: every source descriptor finds its own copy (distance 0).
  auto unique = integer_descriptors(150, 3, 0, 0);
  std::vector<FpfhDescriptor> permuted(unique.size());
  for (std::size_t i = 0; i < unique.size(); ++i) permuted[(i * 7 + 3) % unique.size()] = unique[i];
  const auto m = reg::match_features(unique, permuted);
  ASSERT_EQ(m.size(), unique.size());
  for (const auto& c : m) {
    EXPECT_EQ(c.target, (c.source * 7 + 3) % unique.size());
    EXPECT_EQ(c.feature_distance, 0.0f);
  }
  // All-zero on one side: nothing to match, no throw.
  EXPECT_TRUE(reg::match_features(s, std::vector<FpfhDescriptor>(9, FpfhDescriptor{})).empty());
}

TEST(GlobalSolversExact, RansacFindsTheKnownInlierSetAtAnyThreadCount) {
  // 10 % inliers: the confidence bound needs thousands of hypotheses, so most inlier counts are
  // abandoned early against the best of the previous batches; the answer must still be the true pose
  // with exactly the planted inliers.
  const auto p = synthetic_pairs(60, 540, 0.0005, 21);
  reg::RansacSettings rs;
  rs.max_correspondence_distance = 0.01;
  rs.num_threads = 1;
  const auto a = reg::ransac_registration(p.source, p.target, p.correspondences, rs);
  ASSERT_TRUE(a.success) << a.message;
  EXPECT_LT(rotation_error_deg(a.T_target_source, p.T_gt), 0.2);
  EXPECT_LT(translation_error(a.T_target_source, p.T_gt), 0.002);
  EXPECT_EQ(a.num_inlier_correspondences, 60u);
  EXPECT_GT(a.iterations, 1000);
  for (int threads : {2, 3}) {
    rs.num_threads = threads;
    const auto b = reg::ransac_registration(p.source, p.target, p.correspondences, rs);
    EXPECT_EQ(a.T_target_source.matrix(), b.T_target_source.matrix()) << threads;
    EXPECT_EQ(a.iterations, b.iterations) << threads;
  }
}

TEST(GlobalSolversExact, FgrRecoversTheKnownPoseAtAnyThreadCount) {
  const auto p = synthetic_pairs(150, 150, 0.0005, 33);
  reg::FgrSettings fg;
  fg.max_correspondence_distance = 0.01;
  fg.num_threads = 1;
  const auto a = reg::fgr_registration(p.source, p.target, p.correspondences, fg);
  ASSERT_TRUE(a.success) << a.message;
  EXPECT_LT(rotation_error_deg(a.T_target_source, p.T_gt), 0.2);
  EXPECT_LT(translation_error(a.T_target_source, p.T_gt), 0.002);
  // The tuple test keeps (nearly) all planted inliers and drops most outliers.
  EXPECT_GE(a.num_inlier_correspondences, 145u);
  EXPECT_LT(a.num_correspondences, 250u);
  for (int threads : {2, 3}) {
    fg.num_threads = threads;
    const auto b = reg::fgr_registration(p.source, p.target, p.correspondences, fg);
    EXPECT_EQ(a.num_correspondences, b.num_correspondences) << threads;
    EXPECT_EQ(a.T_target_source.matrix(), b.T_target_source.matrix()) << threads;
  }
}

TEST(GlobalSolversExact, RansacPrefersTheLargerOfTwoConsistentGroups) {
  // Two planted groups agree with two different poses (30 and 33 pairs) among 400 outliers. Whichever
  // group is found first, the larger one must win: an inlier count abandoned too eagerly (against a
  // bound above the best so far) would keep the smaller group when it happens to be found first.
  for (std::uint64_t seed = 3; seed < 13; ++seed) {
    auto a = synthetic_pairs(30, 0, 0.0002, seed);
    const auto b = synthetic_pairs(33, 400, 0.0002, seed + 100);
    const std::uint32_t offset = std::uint32_t(a.source.size());
    for (std::size_t i = 0; i < b.source.size(); ++i) {
      a.source.positions.push_back(b.source.positions[i] + Eigen::Vector3f(3.0f, 0.0f, 0.0f));  // disjoint region
      a.target.positions.push_back(b.target.positions[i]);
    }
    // Group B's source points were shifted by +3 m in x: its pose is T_b * translate(-3, 0, 0).
    Isometry3d shift = Isometry3d::Identity();
    shift.translation() = Eigen::Vector3d(-3.0, 0.0, 0.0);
    const Isometry3d T_b = b.T_gt * shift;
    for (const auto& c : b.correspondences) a.correspondences.push_back({c.source + offset, c.target + offset, 0.0f});
    reg::RansacSettings rs;
    rs.max_correspondence_distance = 0.01;
    rs.seed = seed;
    const auto r = reg::ransac_registration(a.source, a.target, a.correspondences, rs);
    ASSERT_TRUE(r.success) << r.message;
    EXPECT_EQ(r.num_inlier_correspondences, 33u) << "seed " << seed;
    EXPECT_LT(rotation_error_deg(r.T_target_source, T_b), 0.1) << "seed " << seed;
  }
}
