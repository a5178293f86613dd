// Ground-truth tests of GRF matching and strategy switching (thesis seed 003, chapter 3): planar patch
// edge directions of a rotated square, the dominant-normal rate of a box vs a sphere, a plate-like part
// at a known pose on a floor and in a simulated bin (ADD / ADD-S < 10 % D), two plates 4 mm apart as two
// patches, bins where flanges lie flat side by side (every visible one found) and where L-brackets were
// turned end for end or into the floor (no wrong detection), washers on nuts lying flat giving way to the
// nuts' face matches, and bad input.
#include <gtest/gtest.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include "recognition/internal/explained_points.hpp"
#include "recognition/recognition_scenes.hpp"
#include "rpk/core/error.hpp"
#include "rpk/recognition/bin_evaluation.hpp"
#include "rpk/recognition/grf_detector.hpp"
#include "rpk/recognition/grf_strategy.hpp"
#include "rpk/recognition/grf_switching.hpp"
#include "rpk/recognition/vector_pair_model.hpp"
#include "rpk/sim/bin_scene.hpp"
#include "rpk/sim/mesh_tools.hpp"
#include "rpk/sim/parts.hpp"
#include "rpk/sim/primitives.hpp"

namespace rpk::recognition {
namespace {

using test_scenes::kSensor;
using test_scenes::scan_scene;

GrfDetectSettings grf_settings() {
  GrfDetectSettings d;
  d.sensor_position = kSensor.cast<float>();
  return d;
}

// Angle between two in-plane line directions, modulo pi.
double line_angle(const Vector3f& a, const Vector3f& b) { return std::acos(std::min(1.0f, std::abs(a.normalized().dot(b.normalized())))); }

// A 40 x 30 mm rectangle sampled on a 1 mm grid, rotated by 30 deg about z: two edge directions, at 30
// and 120 deg, and one patch with the plane's normal.
TEST(GrfPatches, RectangleEdgeDirectionsAtKnownAngle) {
  const double a = 30.0 * std::numbers::pi / 180.0;
  const Eigen::Matrix3f R = Eigen::AngleAxisf(float(a), Vector3f::UnitZ()).toRotationMatrix();
  PointCloud c;
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 30; ++j) {
      c.positions.push_back(R * Vector3f(0.001f * float(i), 0.001f * float(j), 0.0f));
      c.normals.push_back(Vector3f::UnitZ());
    }
  PlanarPatchSettings s;
  s.spacing = 0.001f;
  const auto patches = extract_planar_patches(c, build_kd_tree(c), s);
  ASSERT_EQ(patches.size(), 1u);
  EXPECT_EQ(patches[0].indices.size(), c.size());
  EXPECT_NEAR(patches[0].normal.z(), 1.0f, 1e-5f);
  EXPECT_NEAR(patches[0].area, 41.0 * 31.0 * 1e-6, 1e-9);
  EXPECT_EQ(patches[0].boundary_points, std::size_t(2 * 41 + 2 * 29));
  ASSERT_EQ(patches[0].edge_directions.size(), 2u);
  const Vector3f ex = R * Vector3f::UnitX(), ey = R * Vector3f::UnitY();
  const auto& d = patches[0].edge_directions;
  const double err = std::min(line_angle(d[0], ex) + line_angle(d[1], ey), line_angle(d[0], ey) + line_angle(d[1], ex));
  EXPECT_LT(err, 0.05) << "edge directions off by " << err << " rad";
}

// Two 40 x 30 mm plates in one plane, sampled on a 2 mm grid (the scene voxel), 5 mm apart edge to edge
// (flanges lying side by side in a bin): two patches of 21 x 16 points, not one 85 mm patch (the link of
// 3 spacings before bridged the gap).
TEST(GrfPatches, PlatesSideBySideAreSeparatePatches) {
  PointCloud c;
  for (int plate = 0; plate < 2; ++plate)
    for (int i = 0; i <= 20; ++i)
      for (int j = 0; j <= 15; ++j) {
        c.positions.push_back(Vector3f(0.002f * float(i) + 0.045f * float(plate), 0.002f * float(j), 0.0f));
        c.normals.push_back(Vector3f::UnitZ());
      }
  PlanarPatchSettings s;
  s.spacing = 0.002f;
  const auto patches = extract_planar_patches(c, build_kd_tree(c), s);
  ASSERT_EQ(patches.size(), 2u);
  for (const auto& p : patches) {
    EXPECT_EQ(p.indices.size(), 21u * 16u);
    float xmin = 1.0f, xmax = -1.0f;
    for (auto i : p.indices) {
      xmin = std::min(xmin, c.positions[i].x());
      xmax = std::max(xmax, c.positions[i].x());
    }
    EXPECT_NEAR(xmax - xmin, 0.040f, 1e-5f);
  }
}

TEST(GrfStrategy, DominantNormalRateOfBoxVsSphere) {
  const auto box = dominant_normal_rate(sim::make_box({0.04, 0.03, 0.01}));
  // Six exact face clusters; the four largest: 2 x 12 + 2 x 4 of 2 x (12 + 4 + 3) cm^2 = 32 / 38.
  ASSERT_EQ(box.clusters.size(), 6u);
  EXPECT_NEAR(box.rate, 32.0 / 38.0, 1e-6);
  EXPECT_TRUE(box.use_grf);
  const auto sphere = dominant_normal_rate(sim::make_sphere(0.02));
  EXPECT_LT(sphere.rate, 0.15);
  EXPECT_FALSE(sphere.use_grf);
  DominantNormalSettings s;
  s.dominant_clusters = 2;
  EXPECT_NEAR(dominant_normal_rate(sim::make_box({0.04, 0.03, 0.01}), s).rate, 24.0 / 38.0, 1e-6);
  // Catalogue: the flat parts are plane-like, the bolt and the pipe elbow are not.
  EXPECT_TRUE(dominant_normal_rate(sim::make_l_bracket()).use_grf);
  EXPECT_TRUE(dominant_normal_rate(sim::make_flange()).use_grf);
  EXPECT_FALSE(dominant_normal_rate(sim::make_pipe_elbow()).use_grf);
  // Of the plane-like parts the washer, a solid of revolution, is matched by vector pairs too.
  EXPECT_FALSE(dominant_normal_rate(sim::make_flange()).also_vector_pairs);
  EXPECT_TRUE(dominant_normal_rate(sim::make_washer()).also_vector_pairs);
  EXPECT_FALSE(dominant_normal_rate(sim::make_l_bracket()).also_vector_pairs);
  EXPECT_FALSE(dominant_normal_rate(sim::make_pipe_elbow()).also_vector_pairs);
}

TEST(GrfTraining, LBracketFacesAndEdges) {
  const GrfModel m = train_grf_model(sim::make_l_bracket(), "l_bracket");
  ASSERT_GE(m.faces.size(), 4u);
  // Largest face: the base leg's underside (60 x 30 mm, normal -z) with edges along x and y.
  EXPECT_NEAR(m.faces[0].area, 0.060 * 0.030, 1e-7);
  EXPECT_NEAR(m.faces[0].normal.z(), -1.0f, 1e-5f);
  ASSERT_EQ(m.faces[0].edge_directions.size(), 2u);
  for (const auto& d : m.faces[0].edge_directions)
    EXPECT_LT(std::min(line_angle(d, Vector3f::UnitX()), line_angle(d, Vector3f::UnitY())), 0.02);
  EXPECT_GT(m.cloud.size(), 100u);
}

// One part on a floor at a known pose: the best detection is within ADD (ADD-S for the symmetric flange) < 10 % D.
void expect_found_at_known_pose(const std::string& name, const TriangleMesh& mesh, bool symmetric, const Isometry3d& T) {
  const GrfModel model = train_grf_model(mesh, name);
  const PointCloud scene = scan_scene(&mesh, T);
  ASSERT_GT(scene.size(), 1000u);
  const auto r = detect_grf(scene, {model}, grf_settings());
  ASSERT_FALSE(r.detections.empty()) << name << ": " << r.message;
  const auto& best = r.detections.front();
  const double err = symmetric ? adds_error(model.cloud, best.T_scene_model, T) : add_error(model.cloud, best.T_scene_model, T);
  EXPECT_LT(err, 0.1 * model.diameter) << name << ": error " << err << " m, diameter " << model.diameter;
  EXPECT_GT(r.reference_points, 0u);  // planar patches
}

TEST(GrfDetection, PlateLikePartsAtKnownPose) {
  Isometry3d tilted = Isometry3d::Identity();
  tilted.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()))
                        .toRotationMatrix();
  tilted.translation() = Eigen::Vector3d(0.03, -0.02, 0.03);
  Isometry3d lying = Isometry3d::Identity();  // resting on its base leg, turned by 0.7 rad
  lying.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  lying.translation() = Eigen::Vector3d(-0.02, 0.03, 0.0);
  expect_found_at_known_pose("l_bracket", sim::make_l_bracket(), false, lying);
  expect_found_at_known_pose("flange", sim::make_flange(), true, tilted);
}

// A simulated bin of L-brackets (seed 2): the most visible instance is found within ADD < 10 % D and
// the best-scored detection is correct.
TEST(GrfDetection, FindsLBracketInSimulatedBin) {
  sim::BinSettings bs = sim::bin_preset("small");
  bs.part_types = {"l_bracket"};
  bs.part_count = 3;
  bs.seed = 2;
  const sim::BinScene bin = sim::simulate_bin(bs);
  const GrfModel model = train_grf_model(sim::make_l_bracket(), "l_bracket");
  GrfDetectSettings d;
  d.sensor_position = bin.T_scene_scanner.translation().cast<float>();
  const auto r = detect_grf(bin.scan.cloud, {model}, d);
  ASSERT_FALSE(r.detections.empty()) << r.message;
  const sim::BinPart* most = nullptr;
  for (const auto& p : bin.parts)
    if (!most || p.visibility > most->visibility) most = &p;
  ASSERT_NE(most, nullptr);
  ASSERT_GT(most->visibility, 0.25);
  double best_err = 1e9, top_err = 1e9;
  for (const auto& det : r.detections) best_err = std::min(best_err, add_error(model.cloud, det.T_scene_model, most->T_scene_model));
  for (const auto& p : bin.parts) top_err = std::min(top_err, add_error(model.cloud, r.detections.front().T_scene_model, p.T_scene_model));
  EXPECT_LT(best_err, 0.1 * model.diameter) << "most visible instance (visibility " << most->visibility << ") missed";
  EXPECT_LT(top_err, 0.1 * model.diameter) << "best-scored detection is wrong";
}

// GRF on a simulated small bin (flange, L-bracket and hex nut, as `rpk recognize eval` simulates them) with
// the flange and L-bracket models: instances with visibility > `min_visibility` of `type` must be found
// (ADD, ADD-S for the flange, < 10 % D) and every detection of `type` must be correct.
void expect_bin_solved(std::uint64_t seed, const std::string& type, double min_visibility) {
  sim::BinSettings bs = sim::bin_preset("small");
  bs.part_types = {"flange", "l_bracket", "hex_nut"};
  bs.seed = seed;
  const sim::BinScene bin = sim::simulate_bin(bs);
  const std::vector<GrfModel> models{train_grf_model(sim::make_flange(), "flange"), train_grf_model(sim::make_l_bracket(), "l_bracket")};
  GrfDetectSettings d;
  d.sensor_position = bin.T_scene_scanner.translation().cast<float>();
  const auto r = detect_grf(bin.scan.cloud, models, d);
  const GrfModel& m = models[type == "flange" ? 0 : 1];
  auto error = [&](const Detection& det, const sim::BinPart& p) {
    return (type == "flange" ? adds_error(m.cloud, det.T_scene_model, p.T_scene_model) : add_error(m.cloud, det.T_scene_model, p.T_scene_model)) /
           m.diameter;
  };
  int visible = 0;
  for (const auto& p : bin.parts) {
    if (p.type != type || p.visibility <= min_visibility) continue;
    ++visible;
    double best = 1e9;
    for (const auto& det : r.detections)
      if (det.model == type) best = std::min(best, error(det, p));
    EXPECT_LT(best, 0.1) << "seed " << seed << ": " << type << " " << p.instance_id << " (visibility " << p.visibility << ") missed";
  }
  EXPECT_GT(visible, 1) << "seed " << seed << " should hold several visible " << type << "s";
  for (const auto& det : r.detections) {
    if (det.model != type) continue;
    double best = 1e9;
    for (const auto& p : bin.parts)
      if (p.type == type) best = std::min(best, error(det, p));
    EXPECT_LT(best, 0.1) << "seed " << seed << ": wrong " << type << " detection (score " << det.score << ")";
  }
}

// Seed 15: four flanges lying flat, two pairs 4 mm and 14 mm apart (with the hex nut's finer voxel in
// `--method auto` their rotated copies filled all 25 hypothesis slots); seed 69: flanges 3 mm apart, whose
// top faces merge into one patch (before merged patches were matched: 2 of 5 found here).
TEST(GrfDetection, FlangesLyingSideBySideAreAllFound) {
  expect_bin_solved(15, "flange", 0.25);
  expect_bin_solved(69, "flange", 0.25);
}

// Seed 80: two L-brackets standing on their bases, both reported turned end for end (0.6 D off) by
// `--method auto` before its joint verification did the NMS; seeds 16 and 19: brackets reported turned over
// onto their base faces with the upright in the floor (seed 19 also here before the floor test: 2/3, 1 wrong).
TEST(GrfDetection, LBracketsAreNotTurnedOverOrEndForEnd) {
  expect_bin_solved(80, "l_bracket", 0.2);
  expect_bin_solved(16, "l_bracket", 0.2);
  expect_bin_solved(19, "l_bracket", 0.2);
}

TEST(GrfSwitching, MergeKeepsIndicesScoresAndPickOrder) {
  DetectResult a, b;
  Detection d1, d2, d3;
  d1.model = "plate";
  d1.model_index = 0;
  d1.score = 0.5;
  d1.visibility = 0.5;
  d2.model = "bolt";
  d2.model_index = 1;
  d2.score = 0.9;
  d2.visibility = 0.4;
  d3.model = "bolt";
  d3.model_index = 0;
  d3.score = 0.7;
  d3.visibility = 0.8;
  a.detections = {d1};
  b.detections = {d2, d3};
  a.seconds = 1.0;
  b.seconds = 2.0;
  const auto m = merge_detect_results({a, b}, {0, 3}, Vector3f::Zero());
  ASSERT_EQ(m.detections.size(), 3u);
  EXPECT_EQ(m.detections[0].model_index, 4);  // bolt index 1 + offset 3, best score first
  EXPECT_EQ(m.detections[1].model_index, 3);
  EXPECT_EQ(m.detections[2].model_index, 0);
  EXPECT_EQ(m.pick_order, (std::vector<int>{1, 2, 0}));  // visibility 0.8, 0.5, 0.4
  EXPECT_DOUBLE_EQ(m.seconds, 3.0);
  EXPECT_THROW(merge_detect_results({a}, {}, Vector3f::Zero()), InvalidArgument);
  EXPECT_THROW(detect_with_strategy_switching(PointCloud{}, SwitchingModels{}), InvalidArgument);
}

// `rpk recognize eval --preset medium --types flange,l_bracket,hex_nut --method auto` on one seed: flange and
// L-bracket by GRF, hex nut by vector pairs, one joint verification.
DetectResult detect_medium_bin(std::uint64_t seed, sim::BinScene& bin, SwitchingModels& models, SwitchingSettings s = {},
                               int parts = 0) {
  sim::BinSettings bs = sim::bin_preset("medium");
  bs.part_types = {"flange", "l_bracket", "hex_nut"};
  bs.seed = seed;
  if (parts > 0) bs.part_count = parts;
  bin = sim::simulate_bin(bs);
  models.grf = {train_grf_model(sim::make_flange(), "flange"), train_grf_model(sim::make_l_bracket(), "l_bracket")};
  models.vector_pairs = {train_vector_pair_model(sim::make_hex_nut(), "hex_nut")};
  s.sensor_position = bin.T_scene_scanner.translation().cast<float>();
  return detect_with_strategy_switching(bin.scan.cloud, models, s);
}

// Smallest ADD-S / D of `det` (a flange or hex nut, both symmetric) to the parts of its type.
double best_error(const Detection& det, const PointCloud& model, double diameter, const sim::BinScene& bin) {
  double best = 1e9;
  for (const auto& p : bin.parts)
    if (p.type == det.model) best = std::min(best, adds_error(model, det.T_scene_model, p.T_scene_model) / diameter);
  return best;
}

// Instances of `type` with visibility > 0.25 (counted into *visible) that a detection of that type matches
// within 10 % D: ADD for the L-bracket, ADD-S for the symmetric flange and hex nut.
int visible_found(const DetectResult& r, const sim::BinScene& bin, const std::string& type, const PointCloud& model,
                  double diameter, int* visible) {
  int found = 0;
  *visible = 0;
  for (const auto& p : bin.parts) {
    if (p.type != type || p.visibility <= 0.25) continue;
    ++*visible;
    double best = 1e9;
    for (const auto& det : r.detections)
      if (det.model == type)
        best = std::min(best, (type == "l_bracket" ? add_error(model, det.T_scene_model, p.T_scene_model)
                                                   : adds_error(model, det.T_scene_model, p.T_scene_model)) / diameter);
    found += best < 0.1;
  }
  return found;
}

// Medium bin, seed 32: flat flanges cover most of the floor. On the joint verification's 1 mm grid (the
// hex nut's voxel) the bin rim, 0.1 m up, was taken for the floor and every candidate lay below it: no
// detection at all. With the GRF detector's floor all six visible flanges are found.
TEST(GrfSwitching, JointVerificationUsesTheDetectorsFloor) {
  sim::BinScene bin;
  SwitchingModels models;
  const DetectResult r = detect_medium_bin(32, bin, models);
  ASSERT_TRUE(r.floor.allFinite());
  EXPECT_GT(r.floor.head<3>().dot(Vector3f::UnitZ()), 0.99f);
  EXPECT_LT(std::abs(r.floor[3]), 0.01f) << "floor at z = " << -r.floor[3];
  int visible = 0;
  EXPECT_EQ(visible_found(r, bin, "flange", models.grf[0].cloud, models.grf[0].diameter, &visible), visible);
  EXPECT_EQ(visible, 6);
}

// Medium bin, seed 5: a hex-nut hypothesis sunk into flange 7 (its leftover pixels on an almost hidden
// L-bracket) was accepted beside the flange while collisions cost as little as within one model. With
// HypothesisVerificationSettings::cross_model_collision_factor every nut is a true one and the flanges stay.
TEST(GrfSwitching, PartsOfDifferentModelsDoNotInterpenetrate) {
  sim::BinScene bin;
  SwitchingModels models;
  const DetectResult r = detect_medium_bin(5, bin, models);
  int flanges = 0, nuts = 0;
  for (const auto& det : r.detections) {
    if (det.model == "hex_nut") {
      ++nuts;
      EXPECT_LT(best_error(det, models.vector_pairs[0].cloud, models.vector_pairs[0].diameter, bin), 0.1) << "wrong hex nut, score " << det.score;
    } else if (det.model == "flange") {
      flanges += best_error(det, models.grf[0].cloud, models.grf[0].diameter, bin) < 0.1;
    }
  }
  EXPECT_GE(nuts, 1);
  EXPECT_EQ(flanges, 3);
}

// Medium bin, seed 49: flat flanges lie in a heap (tops 21-35 mm up) over most of the floor. No floor region
// was large enough and the bin rim, 0.1 m up, was taken for the floor: every flange and the true hex nut lay
// below it and were dropped. A floor with more than 1 % of the scene beyond it is not the floor.
TEST(GrfSwitching, LayerOfPartsOverTheFloorIsNotTheFloor) {
  sim::BinScene bin;
  SwitchingModels models;
  const DetectResult r = detect_medium_bin(49, bin, models);
  if (r.floor.allFinite()) {
    EXPECT_LT(std::abs(r.floor[3]), 0.005f) << "floor at z = " << -r.floor[3] << " (the real floor is at 0)";
  }
  int visible = 0;
  const int found = visible_found(r, bin, "flange", models.grf[0].cloud, models.grf[0].diameter, &visible);
  EXPECT_EQ(visible, 8);
  EXPECT_GE(found, 7);
}

// Medium bin, seed 28: 300 reference points over 15 parts' worth of surface left the visible hex nut
// (visibility 0.40) without a reference point that matched, and it was missed. With
// DetectSettings::reference_points_per_model_area the scene gets ~1000 and it is found. (On the whole
// scene in one look: with SwitchingSettings::explained_gate or the second look, 300 find it too.)
TEST(GrfSwitching, ManyPartsGetMoreReferencePoints) {
  auto nuts_found = [](const DetectSettings& vp, int* visible, std::size_t* reference_points) {
    sim::BinScene bin;
    SwitchingModels models;
    SwitchingSettings s;
    s.vector_pairs = vp;
    s.vector_pairs.second_look_gate = 0.0;
    s.explained_gate = 0.0;
    const DetectResult r = detect_medium_bin(28, bin, models, s);
    *reference_points = r.reference_points;
    return visible_found(r, bin, "hex_nut", models.vector_pairs[0].cloud, models.vector_pairs[0].diameter, visible);
  };
  std::size_t refs = 0, fixed_refs = 0;  // both detectors' reference points
  int visible = 0;
  EXPECT_EQ(nuts_found(DetectSettings{}, &visible, &refs), visible);
  EXPECT_GE(visible, 1);
  DetectSettings fixed;
  fixed.reference_points_per_model_area = 0.0;  // always max_reference_points
  EXPECT_LT(nuts_found(fixed, &visible, &fixed_refs), visible);
  EXPECT_GT(refs, fixed_refs + 300);
}

// Medium bin with 30 parts, seed 7: on the hex nut's 1 mm grid the heaps' slopes were the planes RANSAC
// found before the floor, so the vector-pair detector found no floor, removed no bin structure, and 11
// hex nuts were accepted on the rim (z ~ 0.1 m). The GRF detector's floor (its 2 mm grid finds it) is now
// passed to the vector-pair detector (DetectSettings::floor).
TEST(GrfSwitching, VectorPairsTakeTheGrfDetectorsFloor) {
  sim::BinScene bin;
  SwitchingModels models;
  const DetectResult r = detect_medium_bin(7, bin, models, {}, 30);
  ASSERT_TRUE(r.floor.allFinite());
  EXPECT_LT(std::abs(r.floor[3]), 0.005f) << "floor at z = " << -r.floor[3];
  int nuts = 0, on_rim = 0;
  for (const auto& det : r.detections) {
    if (det.model != "hex_nut") continue;
    ++nuts;
    on_rim += det.T_scene_model.translation().z() > 0.08;
  }
  EXPECT_EQ(on_rim, 0) << "of " << nuts << " hex nuts";
  EXPECT_GE(nuts, 1);
}

// Medium bin with 30 parts, seed 4: 54 planar patches, and 25 clusters per model left a visible L-bracket
// unhypothesised. GrfDetectSettings::hypotheses_per_patch gives the scene ~100.
TEST(GrfSwitching, ManyFacesGetMoreGrfHypotheses) {
  auto brackets_found = [](double hypotheses_per_patch, int* visible) {
    sim::BinScene bin;
    SwitchingModels models;
    SwitchingSettings s;
    s.grf.hypotheses_per_patch = hypotheses_per_patch;
    s.vector_pairs.second_look_gate = 0.0;  // the first look alone
    const DetectResult r = detect_medium_bin(4, bin, models, s, 30);
    return visible_found(r, bin, "l_bracket", models.grf[1].cloud, models.grf[1].diameter, visible);
  };
  int visible = 0;
  const int found = brackets_found(GrfDetectSettings{}.hypotheses_per_patch, &visible);
  EXPECT_GE(visible, 5);
  EXPECT_GE(found, visible - 1);
  EXPECT_LT(brackets_found(0.0, &visible), found);
}

// Medium bin with 30 parts, seed 20: the two visible hex nuts (visibility 0.34, 0.35) were outvoted by
// triplets on flanges and L-brackets. With SwitchingSettings::explained_gate the vector pairs run on what the
// verified GRF detections leave, and both are found.
TEST(GrfSwitching, VectorPairsLookWhereGrfDetectionsLeaveTheSceneUnexplained) {
  auto nuts_found = [](double explained_gate, int* visible) {
    sim::BinScene bin;
    SwitchingModels models;
    SwitchingSettings s;
    s.explained_gate = explained_gate;
    s.vector_pairs.second_look_gate = 0.0;  // the first look alone
    s.vector_pairs.hypotheses_per_model_area = 5.0;  // the budget this was found with: at 15 both find the nuts
    const DetectResult r = detect_medium_bin(20, bin, models, s, 30);
    return visible_found(r, bin, "hex_nut", models.vector_pairs[0].cloud, models.vector_pairs[0].diameter, visible);
  };
  int visible = 0;
  EXPECT_EQ(nuts_found(SwitchingSettings{}.explained_gate, &visible), visible);
  EXPECT_EQ(visible, 2);
  EXPECT_EQ(nuts_found(0.0, &visible), 0);
}

// Medium bin with 30 parts, seed 8: after the joint verification one visible hex nut of four was still
// missing and two wrong nuts were accepted. The second look (DetectSettings::second_look_gate) runs both
// detectors on what the chosen detections leave: all four found, no wrong nut.
TEST(GrfSwitching, SecondLookAfterTheJointVerification) {
  auto nuts = [](double second_look_gate, int* visible, int* wrong) {
    sim::BinScene bin;
    SwitchingModels models;
    SwitchingSettings s;
    s.vector_pairs.second_look_gate = second_look_gate;
    s.vector_pairs.hypotheses_per_model_area = 5.0;  // the budget this was found with: at 15 both find the nuts
    // and GRF's report threshold: at switching's 0.05 one of the four nuts, beside a part of its height, hides
    // more than that behind it and goes unreported either way
    s.max_flush_hidden_share = GrfDetectSettings{}.max_flush_hidden_share;
    const DetectResult r = detect_medium_bin(8, bin, models, s, 30);
    *wrong = 0;
    for (const auto& det : r.detections)
      if (det.model == "hex_nut") *wrong += best_error(det, models.vector_pairs[0].cloud, models.vector_pairs[0].diameter, bin) >= 0.1;
    return visible_found(r, bin, "hex_nut", models.vector_pairs[0].cloud, models.vector_pairs[0].diameter, visible);
  };
  int visible = 0, wrong = 0;
  EXPECT_EQ(nuts(DetectSettings{}.second_look_gate, &visible, &wrong), visible);
  EXPECT_EQ(visible, 4);
  EXPECT_EQ(wrong, 0);
  EXPECT_LT(nuts(0.0, &visible, &wrong), visible);
}

// Medium bin with 30 parts, seed 3: parts lie on each other, their centres closer than 0.4 x the smaller
// diameter. After verification the NMS (that centre distance) dropped one of each such pair; verification
// already weighs overlapping candidates, and only the worse of two colliding ones goes after it. Every
// visible flange is found, and two correct detections are that close.
TEST(GrfSwitching, PartsLyingOnEachOtherAreBothKept) {
  sim::BinScene bin;
  SwitchingModels models;
  const DetectResult r = detect_medium_bin(3, bin, models, {}, 30);
  const GrfModel& flange = models.grf[0];
  int visible = 0;
  EXPECT_EQ(visible_found(r, bin, "flange", flange.cloud, flange.diameter, &visible), visible);
  EXPECT_GE(visible, 4);
  struct Placed {
    Eigen::Vector3d centre;
    double diameter;
  };
  std::vector<Placed> correct;
  for (const auto& det : r.detections) {
    const PointCloud* cloud = nullptr;
    Vector3f centroid = Vector3f::Zero();
    double diameter = 0.0;
    for (const auto& m : models.grf)
      if (m.name == det.model) cloud = &m.cloud, centroid = m.centroid, diameter = m.diameter;
    for (const auto& m : models.vector_pairs)
      if (m.name == det.model) cloud = &m.cloud, centroid = m.centroid, diameter = m.diameter;
    ASSERT_NE(cloud, nullptr);
    double best = 1e9;
    for (const auto& p : bin.parts)
      if (p.type == det.model)
        best = std::min(best, (det.model == "l_bracket" ? add_error(*cloud, det.T_scene_model, p.T_scene_model)
                                                        : adds_error(*cloud, det.T_scene_model, p.T_scene_model)) / diameter);
    if (best < 0.1) correct.push_back({det.T_scene_model * centroid.cast<double>(), diameter});
  }
  double closest = 1e9;
  for (std::size_t i = 0; i < correct.size(); ++i)
    for (std::size_t j = i + 1; j < correct.size(); ++j)
      closest = std::min(closest, (correct[i].centre - correct[j].centre).norm() / std::min(correct[i].diameter, correct[j].diameter));
  EXPECT_LT(closest, 0.4);
}

// 30-part seed 32: a hex nut matched onto the face of a flange of visibility 0.19, its sides hidden inside
// that flange behind the face around its outline, is not reported (without the two report filters it is), and
// no reported part shows less than 0.15 of itself. The visibility estimate of correct detections follows the
// simulator's ground truth.
TEST(GrfSwitching, FlushAndBarelyVisiblePartsAreNotReported) {
  sim::BinScene bin;
  SwitchingModels models;
  const DetectResult r = detect_medium_bin(32, bin, models, {}, 30);
  SwitchingSettings unfiltered;
  unfiltered.grf.min_reported_visibility = unfiltered.vector_pairs.min_reported_visibility = 0.0;
  unfiltered.grf.max_flush_hidden_share = unfiltered.vector_pairs.max_flush_hidden_share = unfiltered.max_flush_hidden_share =
      std::numeric_limits<double>::infinity();
  const DetectResult all = detect_medium_bin(32, bin, models, unfiltered, 30);
  // Per detection: ADD (L-bracket) or ADD-S / D to the nearest part of its type, and that part.
  auto nearest = [&](const Detection& det, const sim::BinPart** part) {
    const PointCloud* cloud = nullptr;
    double diameter = 0.0;
    for (const auto& m : models.grf)
      if (m.name == det.model) cloud = &m.cloud, diameter = m.diameter;
    for (const auto& m : models.vector_pairs)
      if (m.name == det.model) cloud = &m.cloud, diameter = m.diameter;
    double best = 1e9;
    for (const auto& p : bin.parts) {
      if (p.type != det.model) continue;
      const double e = (det.model == "l_bracket" ? add_error(*cloud, det.T_scene_model, p.T_scene_model)
                                                 : adds_error(*cloud, det.T_scene_model, p.T_scene_model)) / diameter;
      if (e < best) best = e, *part = &p;
    }
    return best;
  };
  auto phantom_nuts = [&](const DetectResult& d) {
    int n = 0;
    for (const auto& det : d.detections) {
      const sim::BinPart* p = nullptr;
      n += det.model == "hex_nut" && nearest(det, &p) > 0.5;
    }
    return n;
  };
  EXPECT_EQ(phantom_nuts(r), 0);
  EXPECT_GE(phantom_nuts(all), 1);
  double least = 1.0, least_unfiltered = 1.0;
  for (const auto& det : r.detections) least = std::min(least, det.visibility);
  for (const auto& det : all.detections) least_unfiltered = std::min(least_unfiltered, det.visibility);
  EXPECT_GE(least, 0.15);
  EXPECT_LT(least_unfiltered, 0.15);
  std::vector<double> gap;
  for (const auto& det : r.detections) {
    const sim::BinPart* p = nullptr;
    if (nearest(det, &p) < 0.1) gap.push_back(std::abs(det.visibility - p->visibility));
  }
  ASSERT_GE(gap.size(), 12u);
  std::sort(gap.begin(), gap.end());
  EXPECT_LT(gap[gap.size() / 2], 0.03);
  EXPECT_LT(gap[gap.size() * 9 / 10], 0.08);
}

// The models `rpk recognize eval --method auto` trains for the part types in the bin, without the vector-pair
// models of GRF parts (DominantNormalResult::also_vector_pairs) unless `also_vector_pairs`.
SwitchingModels catalogue_models(const sim::BinScene& bin, bool also_vector_pairs) {
  SwitchingModels models;
  for (const std::string& type : sim::builtin_part_names()) {
    if (std::none_of(bin.parts.begin(), bin.parts.end(), [&](const sim::BinPart& p) { return p.type == type; })) continue;
    const TriangleMesh mesh = sim::builtin_part(type).mesh;
    const DominantNormalResult rate = dominant_normal_rate(mesh);
    if (rate.use_grf) models.grf.push_back(train_grf_model(mesh, type));
    if (!rate.use_grf || (also_vector_pairs && rate.also_vector_pairs)) models.vector_pairs.push_back(train_vector_pair_model(mesh, type));
    if (rate.face_only_grf) models.face_only.push_back(train_grf_model(mesh, type));
  }
  return models;
}

// Medium bin of the whole catalogue, seed 55 (`rpk recognize eval --method auto --preset medium --first-seed 55
// --scenes 1`): two shafts were reported lying in pipe elbows that were not chosen, 1.5 and 2 diameters from
// any shaft. Each hides about 0.06 of its explained pixels behind the pipe's wall, which is flush with its
// own visible face: reported at GRF's 0.15 (GrfDetectSettings::max_flush_hidden_share), not at switching's
// 0.05. The true shafts are reported either way.
TEST(GrfSwitching, ShaftsLyingInPipeElbowsAreNotReported) {
  sim::BinSettings bs = sim::bin_preset("medium");
  bs.seed = 55;
  const sim::BinScene bin = sim::simulate_bin(bs);
  const SwitchingModels models = catalogue_models(bin, true);
  const VectorPairModel* shaft = nullptr;
  for (const auto& m : models.vector_pairs)
    if (m.name == "shaft") shaft = &m;
  ASSERT_NE(shaft, nullptr);
  SwitchingSettings s;
  s.sensor_position = bin.T_scene_scanner.translation().cast<float>();
  SwitchingSettings grf_share = s;
  grf_share.max_flush_hidden_share = GrfDetectSettings{}.max_flush_hidden_share;
  auto shafts = [&](const DetectResult& r, bool correct) {
    int n = 0;
    for (const auto& det : r.detections)
      if (det.model == "shaft") n += (best_error(det, shaft->cloud, shaft->diameter, bin) < 0.1) == correct;
    return n;
  };
  const DetectResult strict = detect_with_strategy_switching(bin.scan.cloud, models, s);
  const DetectResult loose = detect_with_strategy_switching(bin.scan.cloud, models, grf_share);
  EXPECT_GE(shafts(loose, false), 1);
  EXPECT_EQ(shafts(strict, false), 0);
  EXPECT_GE(shafts(strict, true), 1);
  EXPECT_EQ(shafts(strict, true), shafts(loose, true));
}

// Small bin of the whole catalogue, seed 46 (`rpk recognize eval --method auto --first-seed 46 --scenes 1`): a
// hex nut and a thin nut lie flat (visibility 0.13 and 0.18), and a washer was reported on the top face of
// each. The nuts' face matches (SwitchingModels::face_only, GRF models of the nuts) win that face in one more
// verification, and both washers are dropped; the two true washers and the hex bolt stay. (Without the face
// matches one of the two is now dropped anyway: a quarter of its pixels lie in front of the surface,
// HypothesisVerificationSettings::max_conflict_fraction.)
TEST(GrfSwitching, WashersOnNutsLyingFlatGiveWayToTheNutsFaceMatches) {
  sim::BinSettings bs = sim::bin_preset("small");
  bs.seed = 46;
  const sim::BinScene bin = sim::simulate_bin(bs);
  const SwitchingModels models = catalogue_models(bin, false);
  ASSERT_EQ(models.face_only.size(), 2u);  // hex nut, thin nut
  SwitchingSettings s;
  s.sensor_position = bin.T_scene_scanner.translation().cast<float>();
  SwitchingModels without = models;
  without.face_only.clear();
  const GrfModel* washer = nullptr;
  for (const auto& m : models.grf)
    if (m.name == "washer") washer = &m;
  ASSERT_NE(washer, nullptr);
  auto washers = [&](const DetectResult& r, bool on_a_washer) {
    int n = 0;
    for (const auto& det : r.detections)
      if (det.model == "washer") n += (best_error(det, washer->cloud, washer->diameter, bin) < 0.1) == on_a_washer;
    return n;
  };
  const DetectResult with = detect_with_strategy_switching(bin.scan.cloud, models, s);
  const DetectResult plain = detect_with_strategy_switching(bin.scan.cloud, without, s);
  EXPECT_EQ(washers(plain, false), 1);
  EXPECT_EQ(washers(with, false), 0);
  EXPECT_EQ(washers(with, true), 2);
  EXPECT_EQ(with.detections.size(), 3u);
  EXPECT_EQ(with.pick_order.size(), with.detections.size());
}

// Medium bin of the whole catalogue, seed 1 (`rpk recognize eval --method auto --preset medium --first-seed 1
// --scenes 1`): a washer stands on its rim (visibility 0.45), its faces seen at a grazing angle, and GRF does not
// match it. With a vector-pair model of the washer as well (DominantNormalResult::also_vector_pairs)
// it is found, and no wrong washer comes with it.
TEST(GrfSwitching, WasherStandingOnItsRimIsFoundByVectorPairs) {
  sim::BinSettings bs = sim::bin_preset("medium");
  bs.seed = 1;
  const sim::BinScene bin = sim::simulate_bin(bs);
  const SwitchingModels models = catalogue_models(bin, true), grf_only = catalogue_models(bin, false);
  ASSERT_EQ(grf_only.vector_pairs.size() + 1, models.vector_pairs.size());  // the washer
  SwitchingSettings s;
  s.sensor_position = bin.T_scene_scanner.translation().cast<float>();
  const GrfModel* washer = nullptr;
  for (const auto& m : models.grf)
    if (m.name == "washer") washer = &m;
  ASSERT_NE(washer, nullptr);
  const auto standing = std::find_if(bin.parts.begin(), bin.parts.end(), [](const sim::BinPart& p) {
    return p.type == "washer" && p.visibility > 0.4 && std::abs(p.T_scene_model.linear()(2, 2)) < 0.3;
  });
  ASSERT_NE(standing, bin.parts.end());
  auto on_it = [&](const DetectResult& r) {
    for (const auto& det : r.detections)
      if (det.model == "washer" && adds_error(washer->cloud, det.T_scene_model, standing->T_scene_model) < 0.1 * washer->diameter)
        return true;
    return false;
  };
  auto wrong = [&](const DetectResult& r) {
    int n = 0;
    for (const auto& det : r.detections)
      for (const auto& m : models.grf)
        if (m.name == det.model && m.name == "washer") n += best_error(det, m.cloud, m.diameter, bin) >= 0.1;
    return n;
  };
  const DetectResult with = detect_with_strategy_switching(bin.scan.cloud, models, s);
  const DetectResult plain = detect_with_strategy_switching(bin.scan.cloud, grf_only, s);
  EXPECT_FALSE(on_it(plain));
  EXPECT_TRUE(on_it(with));
  EXPECT_LE(wrong(with), wrong(plain));
}

// Points within the gate of a detected model's surface go, the rest stay: a box detected at a known pose
// next to a sphere that no detection explains.
TEST(GrfSwitching, ExplainedPointsAreThoseOnADetectedSurface) {
  const PointCloud box_model = sim::sample_surface(sim::make_box({0.1, 0.06, 0.02}), 4000, 3);
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.2, -0.1, 0.5);
  PointCloud scene = transformed(sim::sample_surface(sim::make_box({0.1, 0.06, 0.02}), 3000, 7), T);
  const std::size_t on_box = scene.size();
  PointCloud ball = sim::sample_surface(sim::make_sphere(0.03), 1000, 5);
  for (auto& p : ball.positions) p += Vector3f(0.2f, 0.1f, 0.5f);
  scene.positions.insert(scene.positions.end(), ball.positions.begin(), ball.positions.end());
  scene.normals.clear();  // positions only: the sphere's normals are not appended
  scene.colors.clear();
  scene.labels.clear();
  Detection det;
  det.model_index = 0;
  det.T_scene_model = T;
  const double diameter = bounding_box(box_model).diagonal();
  const internal::ExplainingModels box{{&box_model}, {diameter}};
  const PointCloud left = internal::without_explained_points(scene, {det}, box, 0.03);
  EXPECT_EQ(left.size(), ball.size());
  for (const auto& p : left.positions) EXPECT_LT((p - Vector3f(0.2f, 0.1f, 0.5f)).norm(), 0.031f);
  EXPECT_EQ(internal::without_explained_points(scene, {}, box, 0.03).size(), on_box + ball.size());
  det.model_index = 1;
  EXPECT_THROW(internal::without_explained_points(scene, {det}, box, 0.03), InvalidArgument);
}

// A second look keeps a candidate only with support_fraction x its model's points supported; the model
// index is shifted into the joint list.
TEST(GrfSwitching, SecondLookKeepsOnlyWellSupportedCandidates) {
  const PointCloud small(std::vector<Vector3f>(1000, Vector3f::Zero())), large(std::vector<Vector3f>(4000, Vector3f::Zero()));
  const internal::ExplainingModels models{{&small, &large}, {0.05, 0.1}};
  Detection d;
  d.model_index = 0;
  d.support = 300;
  std::vector<Detection> kept;
  internal::append_well_supported({d}, 1, models, 0.05, kept);  // 300 >= 0.05 x 4000
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].model_index, 1);
  internal::append_well_supported({d}, 1, models, 0.1, kept);  // 300 < 0.1 x 4000
  internal::append_well_supported({d}, 0, models, 0.3, kept);  // 300 >= 0.3 x 1000
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[1].model_index, 0);
  EXPECT_THROW(internal::append_well_supported({d}, 2, models, 0.1, kept), InvalidArgument);
}

TEST(GrfBadInput, FlatPlateSphereFewPointsAndNoPlanes) {
  // A zero-thickness plate (two triangles): no 6-DoF pose.
  TriangleMesh plate;
  plate.vertices = {{0, 0, 0}, {0.05f, 0, 0}, {0.05f, 0.03f, 0}, {0, 0.03f, 0}};
  plate.triangles = {{0, 1, 2}, {0, 2, 3}};
  try {
    train_grf_model(plate, "plate");
    FAIL() << "flat plate accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("flat"), std::string::npos) << e.what();
  }
  try {
    train_grf_model(sim::make_sphere(0.02), "ball");
    FAIL() << "sphere accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("not plane-like"), std::string::npos) << e.what();
  }
  EXPECT_THROW(train_grf_model(TriangleMesh{}, "empty"), InvalidArgument);
  const GrfModel model = train_grf_model(sim::make_l_bracket(), "l_bracket");
  PointCloud few;
  for (int i = 0; i < 5; ++i) few.positions.push_back(Vector3f(0.01f * float(i), 0, 0));
  try {
    detect_grf(few, {model}, grf_settings());
    FAIL() << "5-point scene accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("finite points"), std::string::npos) << e.what();
  }
  EXPECT_THROW(detect_grf(scan_scene(nullptr, Isometry3d::Identity()), {}, grf_settings()), InvalidArgument);
  GrfModel untrained = model;
  untrained.faces.clear();
  EXPECT_THROW(detect_grf(scan_scene(nullptr, Isometry3d::Identity()), {untrained}, grf_settings()), InvalidArgument);
  // A bare floor (a flat plate without edges in view): no detections, and the message says why.
  const auto r = detect_grf(scan_scene(nullptr, Isometry3d::Identity()), {model}, grf_settings());
  EXPECT_TRUE(r.detections.empty());
  EXPECT_NE(r.message.find("no detections"), std::string::npos) << r.message;
  // Mismatched units.
  PointCloud mm = scan_scene(nullptr, Isometry3d::Identity());
  for (auto& p : mm.positions) p *= 1000.0f;
  try {
    detect_grf(mm, {model}, grf_settings());
    FAIL() << "unit mismatch not detected";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("units"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rpk::recognition
