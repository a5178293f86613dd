// Tests of vector-pair descriptors, model training and the .rpkm model file.
#include <fstream>
#include <gtest/gtest.h>
#include "recognition/internal/pose_clustering.hpp"
#include "recognition/internal/sphere_shell.hpp"
#include "pose_clustering_reference.hpp"
#include "rpk/search/kd_tree.hpp"
#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/recognition/vector_pair_model.hpp"
#include "rpk/sim/parts.hpp"
#include "rpk/sim/primitives.hpp"
#include "testing/shared_data.hpp"

namespace rpk::recognition {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(VectorPairDescriptor, HandComputedAngles) {
  // Plane P Q1 Q2 = xy plane, plane normal +z; normals +z (0), +x (90 deg), -z (180 deg).
  const std::array<Vector3f, 3> p{Vector3f(0, 0, 0), Vector3f(1, 0, 0), Vector3f(0, 1, 0)};
  const std::array<Vector3f, 3> n{Vector3f(0, 0, 1), Vector3f(1, 0, 0), Vector3f(0, 0, -1)};
  std::uint32_t key = 0;
  std::array<float, 3> ang{};
  ASSERT_TRUE(vector_pair_key(p, n, kPi / 6.0, key, &ang));  // 6 bins
  EXPECT_NEAR(ang[0], 0.0, 1e-5);
  EXPECT_NEAR(ang[1], kPi / 2, 1e-5);
  EXPECT_NEAR(ang[2], kPi, 1e-5);
  EXPECT_EQ(key, 0u + 6u * 3u + 36u * 5u);
  // Collinear triplet: no plane.
  const std::array<Vector3f, 3> c{Vector3f(0, 0, 0), Vector3f(1, 0, 0), Vector3f(2, 0, 0)};
  EXPECT_FALSE(vector_pair_key(c, n, kPi / 6.0, key));
}

TEST(VectorPairDescriptor, InvariantUnderRigidMotion) {
  const std::array<Vector3f, 3> p{Vector3f(0.1f, 0.2f, 0), Vector3f(1, 0.3f, 0.2f), Vector3f(0.2f, 1, -0.4f)};
  const std::array<Vector3f, 3> n{Vector3f(0.3f, 0.1f, 1).normalized(), Vector3f(1, 0.5f, 0).normalized(),
                                  Vector3f(-0.2f, 0.4f, -1).normalized()};
  const Eigen::Matrix3f R = Eigen::AngleAxisf(1.1f, Vector3f(0.2f, -0.7f, 0.4f).normalized()).toRotationMatrix();
  std::array<Vector3f, 3> p2, n2;
  for (int i = 0; i < 3; ++i) {
    p2[std::size_t(i)] = R * p[std::size_t(i)] + Vector3f(3, -2, 1);
    n2[std::size_t(i)] = R * n[std::size_t(i)];
  }
  std::uint32_t k1, k2;
  std::array<float, 3> a1, a2;
  ASSERT_TRUE(vector_pair_key(p, n, 0.2, k1, &a1));
  ASSERT_TRUE(vector_pair_key(p2, n2, 0.2, k2, &a2));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a1[std::size_t(i)], a2[std::size_t(i)], 1e-4);
  EXPECT_EQ(k1, k2);
}

VectorPairTrainSettings fast_train() {
  VectorPairTrainSettings s;
  s.surface_samples = 3000;
  s.viewpoints = 40;
  return s;
}

TEST(VectorPairTraining, BracketPairsHaveTheRequestedGeometry) {
  const auto m = train_vector_pair_model(sim::make_l_bracket(), "l_bracket", fast_train());
  ASSERT_GT(m.pairs.size(), 100u);
  EXPECT_NEAR(m.diameter, std::sqrt(0.06 * 0.06 + 0.045 * 0.045 + 0.03 * 0.03), 0.004);
  EXPECT_NEAR(m.l1, 0.45 * m.diameter, 1e-9);
  const double tol = m.shell_tolerance * m.diameter + 1e-6;
  for (const auto& p : m.pairs) {
    const Vector3f a = p.points[1] - p.points[0], b = p.points[2] - p.points[0];
    EXPECT_NEAR(a.norm(), m.l1, tol);
    EXPECT_NEAR(b.norm(), m.l2, tol);
    EXPECT_NEAR(std::acos(a.normalized().dot(b.normalized())), m.theta, m.theta_tolerance + 1e-4);
    EXPECT_GE(p.observability, 0.0f);
    EXPECT_LE(p.observability, 1.0f);
  }
  // Selection is by the integrated score: the kept pairs score at least as well as the average.
  double mean_obs = 0;
  for (float o : m.point_observability) mean_obs += o;
  mean_obs /= double(m.point_observability.size());
  EXPECT_GT(mean_obs, 0.2);  // outward normals: about half the sphere sees a convex-ish point
  EXPECT_LT(mean_obs, 0.6);
}

TEST(VectorPairTraining, Deterministic) {
  const auto a = train_vector_pair_model(sim::make_hex_nut(), "hex_nut", fast_train());
  const auto b = train_vector_pair_model(sim::make_hex_nut(), "hex_nut", fast_train());
  ASSERT_EQ(a.pairs.size(), b.pairs.size());
  for (std::size_t i = 0; i < a.pairs.size(); ++i) EXPECT_EQ(a.pairs[i].key, b.pairs[i].key);
}

TEST(VectorPairTraining, BadModels) {
  // Flat plate: degenerate.
  try {
    train_vector_pair_model(sim::make_box({0.1, 0.1, 0.0004}), "plate", fast_train());
    FAIL() << "flat plate accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("degenerate"), std::string::npos) << e.what();
  }
  // Too few points.
  PointCloud tiny;
  for (int i = 0; i < 20; ++i) {
    tiny.positions.emplace_back(float(i) * 0.01f, float(i % 3) * 0.01f, float(i % 5) * 0.01f);
    tiny.normals.emplace_back(0, 0, 1);
  }
  try {
    train_vector_pair_model(tiny, "tiny", fast_train());
    FAIL() << "tiny model accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("too few points"), std::string::npos) << e.what();
  }
  EXPECT_THROW(train_vector_pair_model(TriangleMesh{}, "empty", fast_train()), InvalidArgument);
}

TEST(VectorPairModelFile, RoundTripAndErrors) {
  const auto m = train_vector_pair_model(sim::make_hex_nut(), "hex_nut", fast_train());
  const auto dir = test::scratch_dir("recognition_model_file");
  const auto path = dir / "nut.rpkm";
  write_vector_pair_model(path, m);
  const auto r = read_vector_pair_model(path);
  EXPECT_EQ(r.name, "hex_nut");
  EXPECT_DOUBLE_EQ(r.diameter, m.diameter);
  EXPECT_DOUBLE_EQ(r.l2, m.l2);
  ASSERT_EQ(r.pairs.size(), m.pairs.size());
  ASSERT_EQ(r.cloud.size(), m.cloud.size());
  for (std::size_t i = 0; i < m.pairs.size(); ++i) {
    EXPECT_EQ(r.pairs[i].key, m.pairs[i].key);
    EXPECT_EQ(r.pairs[i].points[2], m.pairs[i].points[2]);
  }
  // Version mismatch.
  std::string bytes;
  {
    std::ifstream f(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  auto write = [&](const std::string& name, const std::string& data) {
    std::ofstream f(dir / name, std::ios::binary);
    f << data;
    return dir / name;
  };
  std::string v2 = bytes;
  v2[4] = 2;
  try {
    read_vector_pair_model(write("v2.rpkm", v2));
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("version 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_vector_pair_model(write("trunc.rpkm", bytes.substr(0, bytes.size() / 2))), ParseError);
  EXPECT_THROW(read_vector_pair_model(write("magic.rpkm", "PLY not a model")), ParseError);
  EXPECT_THROW(read_vector_pair_model(dir / "missing.rpkm"), IoError);
}

// Pose clustering: noisy votes around three known poses (200, 120, 60 votes) in 400 uniform outliers.
// The top three clusters are the true poses in weight order, within the noise; repeatable; bad settings throw.
TEST(PoseClustering, RecoversKnownPosesByWeight) {
  Rng rng(5);
  const std::array<Isometry3d, 3> truth{
      Isometry3d(Eigen::Translation3d(0.1, 0.0, 0.02) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())),
      Isometry3d(Eigen::Translation3d(-0.1, 0.05, 0.03) * Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 1, 0).normalized())),
      Isometry3d(Eigen::Translation3d(0.0, -0.08, 0.01) * Eigen::AngleAxisd(-1.0, Eigen::Vector3d::UnitX()))};
  const std::array<int, 3> counts{200, 120, 60};
  std::vector<internal::PoseVote> votes;
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < counts[std::size_t(k)]; ++i) {
      const Eigen::Vector3d dphi(rng.normal(0, 0.05), rng.normal(0, 0.05), rng.normal(0, 0.05));
      Isometry3d T = truth[std::size_t(k)];
      T.linear() = T.linear() * so3_exp(dphi);
      T.translation() += Eigen::Vector3d(rng.normal(0, 0.002), rng.normal(0, 0.002), rng.normal(0, 0.002));
      votes.push_back({T, 1.0f});
    }
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d phi(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
    Isometry3d T = Isometry3d::Identity();
    T.linear() = so3_exp(phi);
    T.translation() = Eigen::Vector3d(rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15), rng.uniform(0, 0.1));
    votes.push_back({T, 1.0f});
  }
  internal::PoseClusteringSettings s;
  s.translation_cell = 0.01;
  s.rotation_radius = 0.35;
  const auto c = internal::cluster_poses(votes, s);
  ASSERT_GE(c.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const auto& T = c[std::size_t(k)].T_scene_model;
    EXPECT_LT((T.translation() - truth[std::size_t(k)].translation()).norm(), 0.002) << k;
    EXPECT_LT(Eigen::AngleAxisd(T.linear().transpose() * truth[std::size_t(k)].linear()).angle(), 0.03) << k;
    EXPECT_GE(c[std::size_t(k)].votes, counts[std::size_t(k)] * 8 / 10) << k;
  }
  for (std::size_t k = 1; k < c.size(); ++k) EXPECT_GE(c[k - 1].weight, c[k].weight);
  const auto again = internal::cluster_poses(votes, s);
  ASSERT_EQ(again.size(), c.size());
  EXPECT_TRUE(again[0].T_scene_model.isApprox(c[0].T_scene_model));
  EXPECT_TRUE(internal::cluster_poses({}, s).empty());
  s.translation_cell = 0.0;
  EXPECT_THROW(internal::cluster_poses(votes, s), InvalidArgument);
}

// The rotation-indexed clustering (internal::cluster_poses) gives exactly the clusters of the plain greedy
// loop (reference_cluster_poses): 3 true poses with 0.15 rad / 8 mm noise (many seeds per cell, so the lowest-index rule
// matters), 3000 random votes, mixed weights.
TEST(PoseClustering, IndexedClusteringEqualsThePlainGreedyLoop) {
  Rng rng(11);
  std::vector<internal::PoseVote> votes;
  for (int i = 0; i < 6000; ++i) {
    Isometry3d T = Isometry3d::Identity();
    if (i % 2 == 0) {
      const int k = int(rng.uniform_int(0, 2));
      T.linear() = so3_exp(Eigen::Vector3d(0.7 * k, -0.4, 0.2 * k)) *
                   so3_exp(Eigen::Vector3d(rng.normal(0, 0.15), rng.normal(0, 0.15), rng.normal(0, 0.15)));
      T.translation() = Eigen::Vector3d(0.05 * k, 0.02, 0.0) +
                        Eigen::Vector3d(rng.normal(0, 0.008), rng.normal(0, 0.008), rng.normal(0, 0.008));
    } else {
      T.linear() = so3_exp(Eigen::Vector3d(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3)));
      T.translation() = Eigen::Vector3d(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.05, 0.05));
    }
    votes.push_back({T, i % 3 == 0 ? 0.5f : 1.0f});
  }
  // A second kind of scene: many parts of a few rotations spread over a table (every seed index must
  // agree with the plain loop on both).
  std::vector<internal::PoseVote> table;
  for (int i = 0; i < 6000; ++i) {
    Isometry3d T = Isometry3d::Identity();
    const int part = int(rng.uniform_int(0, 39));
    T.linear() = so3_exp(Eigen::Vector3d(0.0, 0.0, 0.5 * (part % 3))) *
                 so3_exp(Eigen::Vector3d(rng.normal(0, 0.1), rng.normal(0, 0.1), rng.normal(0, 0.1)));
    T.translation() = Eigen::Vector3d(0.03 * (part % 8), 0.03 * (part / 8), 0.0) +
                      Eigen::Vector3d(rng.normal(0, 0.01), rng.normal(0, 0.01), rng.normal(0, 0.004));
    table.push_back({T, i % 5 == 0 ? 0.5f : 1.0f});
  }
  internal::PoseClusteringSettings s;
  s.translation_cell = 0.01;
  s.rotation_radius = 0.35;
  s.max_clusters = 100;
  for (const auto* set : {&votes, &table}) {
    const auto shared = internal::reference_cluster_poses(*set, s);
    ASSERT_GE(shared.size(), 50u);
    for (const auto index : {internal::SeedIndex::automatic, internal::SeedIndex::translation_cells, internal::SeedIndex::rotations}) {
      internal::PoseClusteringSettings si = s;
      si.index = index;
      const auto indexed = internal::cluster_poses(*set, si, 2);
      ASSERT_EQ(indexed.size(), shared.size()) << int(index);
      for (std::size_t k = 0; k < shared.size(); ++k) {
        EXPECT_EQ(indexed[k].votes, shared[k].votes) << k << " index " << int(index);
        EXPECT_EQ(indexed[k].weight, shared[k].weight) << k << " index " << int(index);
        EXPECT_TRUE(indexed[k].T_scene_model.matrix() == shared[k].T_scene_model.matrix()) << k << " index " << int(index);
      }
    }
  }
  EXPECT_TRUE(internal::cluster_poses({}, s).empty());
  s.rotation_radius = 0.0;
  EXPECT_THROW(internal::cluster_poses(votes, s), InvalidArgument);
}

// Both shells from one radius search are the lists (and orders) of two separate shell searches.
TEST(SphereShell, BothShellsFromOneSearchMatchSeparateSearches) {
  Rng rng(3);
  PointCloud cloud;
  for (int i = 0; i < 4000; ++i)
    cloud.positions.push_back(Vector3f(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(-0.1, 0.1))));
  const KdTree tree = build_kd_tree(cloud);
  std::vector<char> valid(cloud.size(), 1);
  for (std::size_t i = 0; i < valid.size(); i += 7) valid[i] = 0;
  std::vector<Neighbor> scratch;
  std::size_t total = 0;
  for (int k = 0; k < 20; ++k) {
    const Vector3f P = cloud.positions[std::size_t(k) * 101];
    const auto [a, b] = internal::sphere_shells(tree, P, 0.45, 0.3, 0.05f, scratch, &valid);
    EXPECT_EQ(a, internal::sphere_shell(tree, P, 0.45, 0.05f, scratch, &valid));
    EXPECT_EQ(b, internal::sphere_shell(tree, P, 0.3, 0.05f, scratch, &valid));
    // In the order of a sorted radius search (by distance, then index): only the shell is sorted now.
    std::vector<std::uint32_t> expected;
    for (const auto& x : tree.radius(P, 0.45f + 0.05f))
      if (valid[x.index] && std::abs(std::sqrt(x.squared_distance) - 0.45f) <= 0.05f) expected.push_back(x.index);
    EXPECT_EQ(a, expected);
    total += a.size() + b.size();
  }
  EXPECT_GT(total, 2000u);
}

}  // namespace
}  // namespace rpk::recognition
