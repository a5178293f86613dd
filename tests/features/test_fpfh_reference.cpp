// FPFH against a direct transcription of Rusu et al. 2009: brute-force radius neighbourhoods, the pair
// features of point_pair_features (theta from std::atan2), 11-bin histograms normalized to 100 per block
// (the SPFH), and Eq. (3) with weights 1 / distance. compute_fpfh (k-d tree, the polynomial atan2 for
// the theta bin) must give the same descriptors, and its polynomial atan2 must bin like std::atan2.
#include <array>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "registration/registration_scenes.hpp"
#include "rpk/features/fpfh.hpp"
#include "testing/scenes.hpp"

namespace {

constexpr float kPi = 3.14159265358979323846f;

int reference_bin(float value, float lo, float hi) {
  const int b = int(std::floor(11.0f * (value - lo) / (hi - lo)));
  return std::clamp(b, 0, 10);
}

std::vector<rpk::FpfhDescriptor> reference_fpfh(const rpk::PointCloud& cloud, float radius) {
  const std::size_t n = cloud.size();
  std::vector<std::vector<std::size_t>> nb(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (j != i && (cloud.positions[i] - cloud.positions[j]).squaredNorm() <= radius * radius) nb[i].push_back(j);
  std::vector<std::array<double, 33>> spfh(n);
  std::vector<bool> has(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    std::array<double, 33> h{};
    int count = 0;
    for (std::size_t j : nb[i]) {
      Eigen::Vector4f f;
      if (!rpk::point_pair_features(cloud.positions[i], cloud.normals[i], cloud.positions[j], cloud.normals[j], f)) continue;
      h[std::size_t(reference_bin(f[0], -kPi, kPi))] += 1.0;
      h[std::size_t(11 + reference_bin(f[1], -1.0f, 1.0f))] += 1.0;
      h[std::size_t(22 + reference_bin(f[2], -1.0f, 1.0f))] += 1.0;
      ++count;
    }
    if (count > 0) {
      for (auto& x : h) x *= 100.0 / count;
      has[i] = true;
    }
    spfh[i] = h;
  }
  std::vector<rpk::FpfhDescriptor> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!has[i]) continue;
    std::array<double, 33> acc{};
    for (std::size_t j : nb[i]) {
      if (!has[j]) continue;
      const double w = 1.0 / (cloud.positions[i] - cloud.positions[j]).cast<double>().norm();  // Eq. (3)
      for (std::size_t c = 0; c < 33; ++c) acc[c] += w * spfh[j][c];
    }
    for (std::size_t block = 0; block < 3; ++block) {
      double sum = 0.0;
      for (std::size_t c = 0; c < 11; ++c) sum += acc[block * 11 + c];
      for (std::size_t c = 0; c < 11; ++c) {
        const std::size_t k = block * 11 + c;
        out[i][k] = float(spfh[i][k] + (sum > 0.0 ? 100.0 * acc[k] / sum : 0.0));
      }
    }
  }
  return out;
}

}  // namespace

TEST(FpfhReference, EqualsADirectTranscriptionOfThePaper) {
  const auto cloud = rpk::test::bumpy_blob_view(700, Eigen::Vector3d(1, 0, 0), 0.3, 0.0, 8);
  ASSERT_TRUE(cloud.has_normals());
  rpk::FpfhSettings s;
  s.radius = 0.25f;
  s.max_neighbors = 1000;  // no truncation: the neighbourhoods are the radius balls
  const auto got = rpk::compute_fpfh(cloud, s);
  const auto ref = reference_fpfh(cloud, s.radius);
  ASSERT_EQ(got.descriptors.size(), ref.size());
  std::size_t identical = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    double l1 = 0.0;
    for (std::size_t c = 0; c < 33; ++c) l1 += std::abs(double(got.descriptors[i][c]) - double(ref[i][c]));
    worst = std::max(worst, l1);
    identical += l1 < 1e-3 ? 1 : 0;  // of a total mass of 600: only float rounding
  }
  // Points exactly on the radius may fall in or out under float rounding (tree vs brute force), and a
  // theta within ~3e-7 rad of a bin edge may bin either way; anything else is a real difference.
  EXPECT_GE(double(identical) / double(ref.size()), 0.995) << "worst L1 " << worst;
}

TEST(FpfhReference, ThetaBinsOfAllDirectionsMatchStdAtan2) {
  // Two-point clouds whose second normal runs over a dense grid of the sphere, so theta covers the whole
  // circle (with and without the source / target swap of Eq. (1)). Point 0's descriptor is its SPFH
  // (100 in the pair's theta bin) plus the neighbour's normalized SPFH (the same pair: 100 in the same
  // bin), so all 200 of block 0 must sit in the bin of std::atan2's theta.
  int mismatches = 0, pairs = 0;
  std::array<int, 11> hits{};
  rpk::FpfhSettings s;
  s.radius = 2.0f;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) {
      const float polar = kPi * (float(i) + 0.5f) / 60.0f, azimuth = 2.0f * kPi * (float(j) + 0.37f) / 60.0f;
      rpk::PointCloud two;
      two.positions = {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 0.1f, -0.2f)};
      two.normals = {Eigen::Vector3f(0.5f, 0.2f, 0.8f).normalized(),
                     Eigen::Vector3f(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth), std::cos(polar))};
      Eigen::Vector4f f;
      if (!rpk::point_pair_features(two.positions[0], two.normals[0], two.positions[1], two.normals[1], f)) continue;
      const int bin = reference_bin(f[0], -kPi, kPi);
      const auto d = rpk::compute_fpfh(two, s).descriptors[0];
      ++pairs;
      ++hits[std::size_t(bin)];
      mismatches += std::abs(d[std::size_t(bin)] - 200.0f) < 1e-3f ? 0 : 1;
    }
  EXPECT_GT(pairs, 3500);
  for (int b = 0; b < 11; ++b) EXPECT_GT(hits[std::size_t(b)], 15) << "theta bin " << b << " barely exercised";
  EXPECT_EQ(mismatches, 0);
}
