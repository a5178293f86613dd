// Tests of the pieces the vector-pair and PPF detectors share (src/recognition/internal): bin structure
// removal on analytic floor + wall + rim + part scenes and on a simulated bin with known labels,
// sensor-facing support on hand-computed cases, strided index sampling, refinement of a coarse pose
// hypothesis.
#include <gtest/gtest.h>
#include <array>
#include "rpk/sim/bin_scene.hpp"
#include "recognition/internal/bin_structure.hpp"
#include "recognition/internal/hypothesis_refinement.hpp"
#include "recognition/internal/strided_indices.hpp"
#include "rpk/registration/registration_target.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition {
namespace {

// Floor z = 0 (0.3 x 0.3 m), wall x = 0.15 (0.3 x 0.1 m), and a 4 cm cube resting on the floor: its top
// face z = 0.04 is planar but small and must survive; floor and wall are bin structure. Labels: 0 floor,
// 1 wall, 2 cube.
PointCloud floor_wall_cube() {
  PointCloud c;
  const float h = 0.004f;
  for (float x = -0.15f; x <= 0.15f; x += h)
    for (float y = -0.15f; y <= 0.15f; y += h) {
      if (std::abs(x) < 0.02f && std::abs(y) < 0.02f) continue;  // under the cube
      c.positions.push_back({x, y, 0.0f});
      c.labels.push_back(0);
    }
  for (float y = -0.15f; y <= 0.15f; y += h)
    for (float z = h; z <= 0.1f; z += h) {
      c.positions.push_back({0.15f + h, y, z});
      c.labels.push_back(1);
    }
  const float s = 0.02f, hc = 0.002f;
  for (float u = -s; u <= s + 1e-6f; u += hc)
    for (float v = -s; v <= s + 1e-6f; v += hc) {
      c.positions.push_back({u, v, 2.0f * s});  // top
      c.labels.push_back(2);
      if (s + v < 0.003f) continue;  // the sides' bottom rows lie in the floor plane, touching the floor
      c.positions.push_back({s, u, s + v});     // +x side
      c.labels.push_back(2);
      c.positions.push_back({u, -s, s + v});    // -y side
      c.labels.push_back(2);
    }
  return c;
}

TEST(BinStructure, RemovesFloorAndWallKeepsThePartsPlanarFace) {
  const PointCloud scene = floor_wall_cube();
  internal::BinStructureSettings s;
  s.plane_distance = 0.001f;
  s.min_extent = 1.5 * 0.07;  // 1.5 x the cube's diameter
  s.connect_gap = 0.012f;
  s.sensor_position = Vector3f(0.0f, 0.0f, 0.6f);
  const auto r = internal::remove_bin_structure(scene, s);  // outline rule: the wall reaches the outline
  std::size_t kept[3] = {0, 0, 0}, total[3] = {0, 0, 0};
  for (std::size_t i = 0; i < scene.size(); ++i) ++total[scene.labels[i]];
  for (std::size_t i : r.keep) ++kept[scene.labels[i]];
  EXPECT_EQ(kept[0], 0u);
  EXPECT_EQ(kept[1], 0u);
  EXPECT_EQ(kept[2], total[2]);  // the cube's top and sides are smaller than min_extent
  EXPECT_EQ(r.removed, total[0] + total[1]);
  EXPECT_EQ(r.keep.size() + r.removed, scene.size());
  // Deterministic for a fixed seed; the size rule gives the same here, and a huge min_extent removes
  // nothing under the size rule.
  EXPECT_EQ(internal::remove_bin_structure(scene, s).keep, r.keep);
  s.rule = internal::BinStructureRule::size;
  EXPECT_EQ(internal::remove_bin_structure(scene, s).keep, r.keep);
  s.min_extent = 10.0;
  EXPECT_EQ(internal::remove_bin_structure(scene, s).removed, 0u);
}

// A bin as the scanner sees it from 0.6 m above its centre: floor z = 0 (0.30 x 0.22 m, 2 mm grid),
// inner wall faces (rows 6 mm apart: seen at a grazing angle), rims z = 0.1 (0.02 m wide, the cloud's
// outline), and two flat plates (70 x 50 x 10 mm) touching side by side, whose coplanar top faces form one
// planar region of 0.15 m, larger than 1.5 x the plate's diameter (0.13 m). Labels: 0 floor, 1 wall,
// 2 rim, 3 plates.
PointCloud bin_with_two_flat_plates() {
  PointCloud c;
  auto add = [&](float x, float y, float z, int label) {
    c.positions.push_back({x, y, z});
    c.labels.push_back(label);
  };
  const float bx = 0.15f, by = 0.11f, t = 0.02f, h = 0.1f, g = 0.002f;
  for (float x = -bx + g; x < bx; x += g)
    for (float y = -by + g; y < by; y += g) {
      const bool under_plates = x > -0.07f && x < 0.07f && y > -0.025f && y < 0.025f;
      if (!under_plates) add(x, y, 0.0f, 0);
    }
  for (float z = 0.006f; z < h - 0.002f; z += 0.006f) {
    for (float x = -bx + g; x < bx; x += g) {
      add(x, -by, z, 1);
      add(x, by, z, 1);
    }
    for (float y = -by + g; y < by; y += g) {
      add(-bx, y, z, 1);
      add(bx, y, z, 1);
    }
  }
  for (float x = -bx - t; x <= bx + t + 1e-6f; x += g)
    for (float y = -by - t; y <= by + t + 1e-6f; y += g)
      if (std::abs(x) > bx || std::abs(y) > by) add(x, y, h, 2);
  for (float x = -0.07f; x <= 0.07f + 1e-6f; x += g)
    for (float y = -0.025f; y <= 0.025f + 1e-6f; y += g) add(x, y, 0.01f, 3);  // both tops
  for (float z = 0.004f; z < 0.0095f; z += g)  // long sides, above the floor plane's gate
    for (float x = -0.07f; x <= 0.07f + 1e-6f; x += g) {
      add(x, -0.025f, z, 3);
      add(x, 0.025f, z, 3);
    }
  return c;
}

std::array<std::size_t, 4> kept_per_label(const PointCloud& scene, const internal::BinStructureResult& r) {
  std::array<std::size_t, 4> kept{0, 0, 0, 0};
  for (std::size_t i : r.keep) ++kept[std::size_t(scene.labels[i])];
  return kept;
}

TEST(BinStructure, TwoFlatPartsSideBySideAreKeptWallsRimsAndFloorRemoved) {
  const PointCloud scene = bin_with_two_flat_plates();
  std::array<std::size_t, 4> total{0, 0, 0, 0};
  for (int l : scene.labels) ++total[std::size_t(l)];
  internal::BinStructureSettings s;
  s.plane_distance = 0.001f;
  s.connect_gap = 0.003f;
  s.min_extent = 1.5 * 0.0866;  // 1.5 x the plate's diameter
  s.sensor_position = Vector3f(0.0f, 0.0f, 0.6f);
  const auto r = internal::remove_bin_structure(scene, s);
  const auto kept = kept_per_label(scene, r);
  EXPECT_EQ(kept[0], 0u) << "floor";
  EXPECT_EQ(kept[1], 0u) << "walls";
  EXPECT_EQ(kept[2], 0u) << "rims";
  EXPECT_EQ(kept[3], total[3]) << "plates";
  EXPECT_GE(r.floor_plane, 0);
  // The size rule removes the plates' joint top face (larger than 1.5 D) like a wall: the weakness the
  // outline rule fixes.
  s.rule = internal::BinStructureRule::size;
  const auto by_size = kept_per_label(scene, internal::remove_bin_structure(scene, s));
  EXPECT_LT(by_size[3], total[3] / 2);
}

// Simulated small bin (rpk sim, seed 8: flanges lying flat side by side) with exact labels: scan points
// of parts have their instance id (> 0), bin points -1.
TEST(BinStructure, SimulatedBinLosesItsStructureKeepsItsParts) {
  sim::BinSettings bs = sim::bin_preset("small");
  bs.part_types = {"flange", "l_bracket", "hex_nut"};
  bs.seed = 8;
  const sim::BinScene sc = sim::simulate_bin(bs);
  double dmax = 0.0;
  for (const auto& m : sc.models) dmax = std::max(dmax, double(bounding_box(m.mesh).diagonal()));
  const PointCloud& c = sc.scan.cloud;
  ASSERT_TRUE(c.has_labels());
  internal::BinStructureSettings s;
  s.plane_distance = 0.001f;
  s.connect_gap = 0.003f;
  s.min_extent = 1.5 * dmax;
  s.sensor_position = sc.T_scene_scanner.translation().cast<float>();
  auto count = [&](const internal::BinStructureResult& r, std::size_t& bin_kept, std::size_t& part_kept) {
    bin_kept = part_kept = 0;
    for (std::size_t i : r.keep) (c.labels[i] > 0 ? part_kept : bin_kept) += 1;
  };
  std::size_t bin_total = 0, part_total = 0;
  for (int l : c.labels) (l > 0 ? part_total : bin_total) += 1;
  std::size_t bin_kept, part_kept;
  count(internal::remove_bin_structure(c, s), bin_kept, part_kept);
  EXPECT_LT(double(bin_kept), 0.002 * double(bin_total));  // floor patches seen through holes may stay
  EXPECT_EQ(part_kept, part_total);
  s.rule = internal::BinStructureRule::size;  // keeps wall pieces, removes the flat flanges' tops
  count(internal::remove_bin_structure(c, s), bin_kept, part_kept);
  EXPECT_GT(double(bin_kept), 0.02 * double(bin_total));
  EXPECT_LT(double(part_kept), 0.8 * double(part_total));
}

TEST(BinStructure, TinySceneIsReturnedWhole) {
  PointCloud c({Vector3f(0, 0, 0), Vector3f(1, 0, 0), Vector3f(0, 1, 0)});
  const auto r = internal::remove_bin_structure(c, {});
  EXPECT_EQ(r.keep.size(), 3u);
  EXPECT_EQ(r.removed, 0u);
}

TEST(FacingSupport, HandComputedCases) {
  // Model: p0 at the origin facing +z (toward the sensor), p1 facing -z (away: not expected).
  PointCloud model({Vector3f(0, 0, 0), Vector3f(0.01f, 0, 0)});
  model.normals = {Vector3f::UnitZ(), -Vector3f::UnitZ()};
  PointCloud scene({Vector3f(0, 0, 0.0005f)});
  scene.normals = {Vector3f::UnitZ()};
  const KdTree tree = build_kd_tree(scene);
  internal::SupportSettings s;
  s.sensor_position = Vector3f(0, 0, 1);
  s.gate = 0.002f;
  s.cos_normal = 0.8f;
  std::vector<std::size_t> facing;
  auto r = internal::facing_support(model, Isometry3d::Identity(), tree, scene, s, &facing);
  EXPECT_EQ(r.facing, 1);
  EXPECT_EQ(r.supported, 1);
  EXPECT_EQ(facing, std::vector<std::size_t>{0});
  Isometry3d up = Isometry3d::Identity();
  up.translation() = Eigen::Vector3d(0, 0, 0.01);  // 9.5 mm from the scene point: beyond the gate
  EXPECT_EQ(internal::facing_support(model, up, tree, scene, s).supported, 0);
  scene.normals[0] = -Vector3f::UnitZ();  // flipped scene normal
  EXPECT_EQ(internal::facing_support(model, Isometry3d::Identity(), tree, scene, s).supported, 0);
  s.ignore_normal_sign = true;
  EXPECT_EQ(internal::facing_support(model, Isometry3d::Identity(), tree, scene, s).supported, 1);
}

TEST(StridedIndices, EvenAndComplete) {
  EXPECT_EQ(internal::strided_indices(3, 5), (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(internal::strided_indices(10, 4), (std::vector<std::size_t>{0, 2, 5, 7}));
  EXPECT_TRUE(internal::strided_indices(0, 4).empty());
}

// Three faces of a 4 cm cube corner (1 mm grid, outward normals), all facing a sensor on the diagonal.
PointCloud cube_corner() {
  PointCloud c;
  const float h = 0.001f, a = 0.04f;
  for (float u = 0.0f; u < a; u += h)
    for (float v = 0.0f; v < a; v += h) {
      c.positions.push_back(Vector3f(u, v, a));
      c.normals.push_back(Vector3f::UnitZ());
      c.positions.push_back(Vector3f(a, u, v));
      c.normals.push_back(Vector3f::UnitX());
      c.positions.push_back(Vector3f(u, a, v));
      c.normals.push_back(Vector3f::UnitY());
    }
  return c;
}

TEST(HypothesisRefinement, CoarsePoseConvergesUnderShrinkingGate) {
  // Scene: the corner at a known pose; hypothesis: 10 deg and 6 mm off (about 0.15 of the 69 mm
  // diameter), as coarse as a vector-pair cluster pose. Few model points lie within twice the support
  // gate of the scene, so the hypothesis must not be dropped before ICP, and the ICP gate must start
  // wide (0.1 D) and shrink to the fine gate.
  const PointCloud model = cube_corner();
  Isometry3d T_gt = Isometry3d::Identity();
  T_gt.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 0.5, 1.0).normalized()).toRotationMatrix();
  T_gt.translation() = Eigen::Vector3d(0.01, -0.02, 0.3);
  PointCloud scene = model;
  for (std::size_t i = 0; i < scene.size(); ++i) {
    scene.positions[i] = (T_gt * model.positions[i].cast<double>()).cast<float>();
    scene.normals[i] = (T_gt.linear() * model.normals[i].cast<double>()).cast<float>();
  }
  const KdTree tree = build_kd_tree(scene);
  registration::RegistrationTargetSettings rts;
  rts.need_normals = true;
  const registration::RegistrationTarget target(scene, rts);
  const internal::ScoringScene scoring{scene, tree, target};
  internal::RefinementSettings s;
  s.support.sensor_position = (T_gt * Eigen::Vector3d(1.0, 1.0, 1.0)).cast<float>();
  s.support.gate = 0.001f;
  s.support.cos_normal = 0.9f;
  s.icp.max_iterations = 40;
  s.icp.max_correspondence_distance = 0.1 * 0.069;
  s.icp.distance_shrink_factor = 0.85;
  s.icp.min_correspondence_distance = 0.003;
  s.initial_support_fraction = 0.0;
  s.min_support = 2000;
  Isometry3d T0 = T_gt;
  T0.linear() = Eigen::AngleAxisd(0.17, Eigen::Vector3d(1.0, -0.3, 0.4).normalized()).toRotationMatrix() * T_gt.linear();
  T0.translation() += Eigen::Vector3d(0.004, -0.003, 0.003);
  Detection d;
  ASSERT_TRUE(internal::refine_hypothesis(model, T0, scoring, s, d));
  EXPECT_LT((d.T_scene_model.translation() - T_gt.translation()).norm(), 1e-4);
  EXPECT_LT(Eigen::AngleAxisd(d.T_scene_model.linear().transpose() * T_gt.linear()).angle(), 0.005);
  EXPECT_GT(d.score, 0.95);
  // The pre-ICP gate: T0 is dropped when it needs more supported points (at twice the gate) than it has.
  internal::SupportSettings wide = s.support;
  wide.gate *= 2.0f;
  const int s0 = internal::facing_support(model, T0, tree, scene, wide).supported;
  ASSERT_LT(s0, 0.8 * s.min_support);  // most of the corner is off by more than 2 mm at T0
  s.initial_support_fraction = (double(s0) + 1.5) / double(s.min_support);  // threshold s0 + 1
  EXPECT_FALSE(internal::refine_hypothesis(model, T0, scoring, s, d));
  s.initial_support_fraction = (double(s0) + 0.5) / double(s.min_support);  // threshold s0
  EXPECT_TRUE(internal::refine_hypothesis(model, T0, scoring, s, d));

  // Coarse-to-fine: the schedule on 100 facing points, 3 iterations on 400, lands as close; a pose half a
  // diameter off is dropped.
  s.initial_support_fraction = 0.0;
  s.coarse_points = 100;
  s.fine_points = 400;
  s.fine_iterations = 3;
  s.min_support = 200;
  ASSERT_GT(internal::facing_indices(model, T0, s.support.sensor_position).size(), 400u);
  Detection two;
  ASSERT_TRUE(internal::refine_hypothesis(model, T0, scoring, s, two));
  EXPECT_LT((two.T_scene_model.translation() - T_gt.translation()).norm(), 5e-4);
  EXPECT_LT(Eigen::AngleAxisd(two.T_scene_model.linear().transpose() * T_gt.linear()).angle(), 0.01);
  EXPECT_GT(two.score, 0.9);
  Isometry3d far = T0;
  far.translation() += Eigen::Vector3d(0.035, 0.0, 0.0);
  EXPECT_FALSE(internal::refine_hypothesis(model, far, scoring, s, two));
}

}  // namespace
}  // namespace rpk::recognition
