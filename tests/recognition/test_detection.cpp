// Ground-truth tests of vector-pair detection: a part at a known pose in a scanned scene, a small
// simulated bin, and bad inputs (no object, mismatched units).
#include <gtest/gtest.h>
#include <numbers>
#include "recognition/recognition_scenes.hpp"
#include "rpk/core/error.hpp"
#include "rpk/recognition/bin_evaluation.hpp"
#include "rpk/recognition/grf_switching.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/sim/bin_scene.hpp"
#include "rpk/sim/mesh_tools.hpp"
#include "rpk/sim/parts.hpp"
#include "rpk/sim/primitives.hpp"
#include "rpk/sim/raycast_scene.hpp"
#include "rpk/sim/structured_light_scanner.hpp"

namespace rpk::recognition {
namespace {

using test_scenes::kSensor;
using test_scenes::scan_scene;

VectorPairTrainSettings fast_train() {
  VectorPairTrainSettings s;
  s.surface_samples = 3000;
  s.viewpoints = 40;
  return s;
}

DetectSettings detect_settings() {
  DetectSettings d;
  d.sensor_position = kSensor.cast<float>();
  return d;
}

// One part on a floor, scanned from above at a known pose: the best detection is within ADD-S < 10 %.
void expect_single_part_found(const std::string& name, const TriangleMesh& mesh, bool symmetric) {
  const auto model = train_vector_pair_model(mesh, name, fast_train());
  Isometry3d T = Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.03, -0.02, 0.03);
  const PointCloud scene = scan_scene(&mesh, T);
  ASSERT_GT(scene.size(), 1000u);
  const auto r = detect_vector_pairs(scene, {model}, detect_settings());
  ASSERT_FALSE(r.detections.empty()) << name << ": " << r.message;
  const auto& best = r.detections.front();
  const double err = symmetric ? adds_error(model.cloud, best.T_scene_model, T) : add_error(model.cloud, best.T_scene_model, T);
  EXPECT_LT(err, 0.1 * model.diameter) << name << ": error " << err << " m, diameter " << model.diameter;
  ASSERT_EQ(r.pick_order.size(), r.detections.size());
  // Stage timings: each measured, together within the total.
  for (double t : {r.preparation_seconds, r.matching_seconds, r.clustering_seconds, r.refinement_seconds, r.verification_seconds})
    EXPECT_GE(t, 0.0);
  EXPECT_GT(r.matching_seconds, 0.0);
  EXPECT_GT(r.clustering_seconds, 0.0);
  EXPECT_LE(r.preparation_seconds + r.matching_seconds + r.clustering_seconds + r.refinement_seconds + r.verification_seconds,
            r.seconds + 1e-6);
}

TEST(VectorPairDetection, SingleFlangeAtKnownPose) { expect_single_part_found("flange", sim::make_flange(), true); }

// A scene without a floor (the table cut away, or a range scan of one object) has no bin: nothing is removed
// as bin structure, and the part is still found.
TEST(VectorPairDetection, SceneWithoutFloorKeepsAllItsPoints) {
  const TriangleMesh mesh = sim::make_flange();
  const auto model = train_vector_pair_model(mesh, "flange", fast_train());
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.03, -0.02, 0.03);
  const PointCloud scan = scan_scene(&mesh, T);
  std::vector<std::size_t> above;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (scan.positions[i].z() > 0.003f) above.push_back(i);  // the floor's top is z = 0
  const PointCloud scene = select(scan, above);
  ASSERT_GT(scene.size(), 300u);
  const auto r = detect_vector_pairs(scene, {model}, detect_settings());
  EXPECT_EQ(r.plane_points_removed, 0u);
  ASSERT_FALSE(r.detections.empty()) << r.message;
  EXPECT_LT(adds_error(model.cloud, r.detections.front().T_scene_model, T), 0.1 * model.diameter);
}

TEST(VectorPairDetection, NoObjectGivesNoDetections) {
  const auto model = train_vector_pair_model(sim::make_l_bracket(), "l_bracket", fast_train());
  const PointCloud scene = scan_scene(nullptr, Isometry3d::Identity());  // floor only
  const auto r = detect_vector_pairs(scene, {model}, detect_settings());
  EXPECT_TRUE(r.detections.empty());
  EXPECT_NE(r.message.find("no detections"), std::string::npos) << r.message;
}

TEST(VectorPairDetection, MismatchedUnitsAreReported) {
  const auto model = train_vector_pair_model(sim::make_l_bracket(), "l_bracket", fast_train());
  PointCloud scene = scan_scene(nullptr, Isometry3d::Identity());
  for (auto& p : scene.positions) p *= 1000.0f;  // scene in mm, model in m
  try {
    detect_vector_pairs(scene, {model}, detect_settings());
    FAIL() << "unit mismatch not detected";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("units"), std::string::npos) << e.what();
  }
  EXPECT_THROW(detect_vector_pairs(PointCloud{}, {model}, detect_settings()), InvalidArgument);
  EXPECT_THROW(detect_vector_pairs(scene, {}, detect_settings()), InvalidArgument);
}

// Every visible instance found and every detection correct (the scene's record on failure).
void expect_every_part_found_and_none_wrong(const BinEvaluationResult& r) {
  EXPECT_EQ(r.found, r.instances) << r.per_scene.front();
  EXPECT_EQ(r.correct_detections, r.detections) << r.per_scene.front();
}

// A small simulated bin with ground truth (seed 1: three visible flanges and a mostly hidden hex nut):
// every instance with visibility > 50 % of what one view can show is found and no detection is wrong.
TEST(VectorPairDetection, SmallBinFindsAllVisibleInstancesWithoutFalsePositives) {
  BinEvaluationSettings s;
  s.scenes = 1;
  s.part_types = {"flange", "l_bracket", "hex_nut"};
  s.first_seed = 1;
  s.train = fast_train();
  const auto r = evaluate_on_bins(s);
  ASSERT_EQ(r.instances, 3) << r.per_scene.front();
  expect_every_part_found_and_none_wrong(r);
  EXPECT_EQ(r.instance_records.size(), 5u);
  for (const auto& ir : r.instance_records)
    if (ir.found) {
      EXPECT_LT(ir.error, 0.1);
    }
}

// One medium bin (15 parts) of flanges and hex nuts, vector pairs alone, scored against its ground truth.
BinEvaluationResult evaluate_medium_bin(std::uint64_t seed, const std::vector<std::string>& types, const DetectSettings& detect = {}) {
  BinEvaluationSettings s;
  s.detect = detect;
  s.preset = "medium";
  s.scenes = 1;
  s.part_types = types;
  s.first_seed = seed;
  return evaluate_on_bins(s);
}

BinEvaluationResult evaluate_medium_flange_nut_bin(std::uint64_t seed, const DetectSettings& detect = {}) {
  return evaluate_medium_bin(seed, {"flange", "hex_nut"}, detect);
}

// Medium bin, seed 2 (flanges and hex nuts): the parts cover the floor and no piece of it between them spans
// 1.5 flange diameters. No floor was found, so no bin structure was removed and 17 hex nuts were "found"
// along the rim: 1 of 7 visible parts, 1 of 22 detections correct. The floor's pieces together span the bin
// (6 of 7 found, 7 of 9 correct since the voting cells grow with the scene).
TEST(VectorPairDetection, FloorCoveredByPartsIsFoundFromItsPieces) {
  const auto r = evaluate_medium_flange_nut_bin(2);
  ASSERT_EQ(r.instances, 7) << r.per_scene.front();
  EXPECT_GE(r.found, 6) << r.per_scene.front();
  EXPECT_LE(r.detections - r.correct_detections, 2) << r.per_scene.front();  // 21 without the floor
}

// Medium bin, seed 16 (flanges and hex nuts), vector pairs alone: with the 40 heaviest translation cells
// the votes of three flanges lying flat between the others never reached rotation clustering (5 of 8
// found). The cells now grow with the hypotheses per model (DetectSettings::voting_cells): all 8.
TEST(VectorPairDetection, VotingCellsGrowWithTheScene) {
  const auto r = evaluate_medium_flange_nut_bin(16);
  ASSERT_EQ(r.instances, 8) << r.per_scene.front();
  expect_every_part_found_and_none_wrong(r);
}

// Medium bin, seed 10 (flanges and hex nuts), vector pairs alone: the first pass finds 7 of 8 visible parts.
// The second look (DetectSettings::second_look_gate), on the scene without what the first pass's verified
// detections explain, finds the rest: every visible part, none wrong. (Seed 1, where a flange lying flat
// between the others was outvoted in the first pass, needs it no more since flat parts are slid within their
// plane; seed 34 keeps two flanges unfound since a flange's pose with a third of its pixels in front of the
// surface is not chosen, HypothesisVerificationSettings::max_conflict_fraction.)
TEST(VectorPairDetection, SecondLookFindsWhatTheFirstPassLeft) {
  const auto r = evaluate_medium_flange_nut_bin(10);
  expect_every_part_found_and_none_wrong(r);
  DetectSettings one_pass;
  one_pass.second_look_gate = 0.0;
  const auto once = evaluate_medium_flange_nut_bin(10, one_pass);
  EXPECT_EQ(once.instances, r.instances);
  EXPECT_LT(once.found, r.found) << once.per_scene.front();
}

// Medium bin, seed 72 (flanges and hex nuts), vector pairs alone: without a support floor a hex nut (score
// 0.95, visibility 0.18) is accepted where no nut lies, 0.52 D from the nearest one, and a visible part is
// lost. DetectSettings::min_support_fraction (15 % of the model's points) rejects it: every visible part
// found, none wrong. (Seed 54, where the floor first rejected a nut on a flange's face, needs it no more since
// verification closes the gaps between splats; seed 83 lost a flange when verification began to render splats.)
TEST(VectorPairDetection, PartsOnAlmostHiddenNeighboursNeedTheirShareOfSupport) {
  const auto r = evaluate_medium_flange_nut_bin(72);
  expect_every_part_found_and_none_wrong(r);
  DetectSettings any_support;
  any_support.min_support_fraction = 0.0;
  const auto loose = evaluate_medium_flange_nut_bin(72, any_support);
  EXPECT_GT(loose.detections, loose.correct_detections) << loose.per_scene.front();
  EXPECT_LT(loose.found, r.found) << loose.per_scene.front();
}

// Medium bin, seed 3, shafts only (15 parts, all visible), vector pairs alone. A shaft's pair votes spread
// around its axis, and rotation clustering split each shaft's votes into weak clusters (13 of 15 found under
// --method auto, where the shaft is matched by vector pairs too). Votes turned to one canonical pose of each
// symmetric family (DetectSettings::symmetry_tolerance): all 15.
TEST(VectorPairDetection, VotesOfASolidOfRevolutionGatherInOneCluster) {
  const auto r = evaluate_medium_bin(3, {"shaft"});
  ASSERT_EQ(r.instances, 15) << r.per_scene.front();
  expect_every_part_found_and_none_wrong(r);
  DetectSettings spread;
  spread.symmetry_tolerance = 0.0;
  const auto off = evaluate_medium_bin(3, {"shaft"}, spread);
  EXPECT_LT(off.found, r.found) << off.per_scene.front();
}

// Medium bin, seed 17, stepped shafts only (`--types stepped_shaft --preset medium --first-seed 17`): cluster
// poses laid a stepped shaft a step (12-25 mm) along its axis off the part, and ICP does not move a cylinder
// along its axis; 9 of 15 found. Slid along the axis to the best-supported offset
// (DetectSettings::axial_search): 13 found, none wrong.
TEST(VectorPairDetection, SolidsOfRevolutionAreSlidAlongTheirAxis) {
  const auto r = evaluate_medium_bin(17, {"stepped_shaft"});
  ASSERT_EQ(r.instances, 15) << r.per_scene.front();
  EXPECT_GE(r.found, 13) << r.per_scene.front();
  EXPECT_EQ(r.correct_detections, r.detections) << r.per_scene.front();
  DetectSettings fixed;
  fixed.axial_search = false;
  const auto off = evaluate_medium_bin(17, {"stepped_shaft"}, fixed);
  EXPECT_LE(off.found, r.found - 3) << off.per_scene.front();
}

// Medium bin, seed 1, shafts and stepped shafts (`--types shaft,stepped_shaft --preset medium --first-seed 1
// --method vp`): the stepped shafts' own matches lay a step off or end for end, and the shaft, matched on
// their first two steps, explained them best; 9 of 15 found, 6 shafts reported on stepped shafts. Each axial
// model also tried on the axis of every axial candidate (DetectSettings::axis_seeds): 15 of 15, none wrong.
TEST(VectorPairDetection, StepwiseSolidsAreFoundOnTheAxesOfOtherCandidates) {
  const auto r = evaluate_medium_bin(1, {"shaft", "stepped_shaft"});
  ASSERT_EQ(r.instances, 15) << r.per_scene.front();
  EXPECT_GE(r.found, 14) << r.per_scene.front();
  EXPECT_EQ(r.correct_detections, r.detections) << r.per_scene.front();
  DetectSettings own;
  own.axis_seeds = false;
  const auto off = evaluate_medium_bin(1, {"shaft", "stepped_shaft"}, own);
  EXPECT_LE(off.found, r.found - 4) << off.per_scene.front();
}

// Medium bin, seed 1, pipe elbows only (`--types pipe_elbow --preset medium --first-seed 1`): 15 pipes are
// 5.2 parts' worth of surface, each showing a third of itself or less. At 5 clusters per part's worth (26)
// three of the 8 visible pipes, upright, had no cluster near them (5 of 8 found, 10 of 10 correct); at 15
// (DetectSettings::hypotheses_per_model_area, as strategy switching sets it) all 8, 15 of 15 correct.
TEST(VectorPairDetection, ClustersGrowWithThePartsABinHoldsNotItsSurface) {
  DetectSettings bin;
  bin.hypotheses_per_model_area = SwitchingSettings{}.vector_pairs.hypotheses_per_model_area;
  ASSERT_EQ(bin.hypotheses_per_model_area, 15.0);
  const auto r = evaluate_medium_bin(1, {"pipe_elbow"}, bin);
  EXPECT_GE(r.found, r.instances - 1) << r.per_scene.front();
  EXPECT_EQ(r.correct_detections, r.detections) << r.per_scene.front();
  DetectSettings fewer;
  fewer.hypotheses_per_model_area = 5.0;
  const auto tight = evaluate_medium_bin(1, {"pipe_elbow"}, fewer);
  EXPECT_LE(tight.found, r.found - 2) << tight.per_scene.front();
}

// Medium bin, seed 79 (flanges and hex nuts), vector pairs alone: ICP left flange poses several mm to 40 mm
// off within their plane, and 2 of 6 visible parts were found (3 of 4 detections correct). Slid within the
// plane to the best-supported offset (DetectSettings::planar_search): 5 of 6, none wrong.
TEST(VectorPairDetection, FlatPartsAreSlidWithinTheirPlane) {
  const auto r = evaluate_medium_flange_nut_bin(79);
  ASSERT_EQ(r.instances, 6) << r.per_scene.front();
  EXPECT_GE(r.found, 5) << r.per_scene.front();
  EXPECT_EQ(r.correct_detections, r.detections) << r.per_scene.front();
  DetectSettings fixed;
  fixed.planar_search = false;
  const auto off = evaluate_medium_flange_nut_bin(79, fixed);
  EXPECT_LE(off.found, 3) << off.per_scene.front();
}

// The evaluation takes any detector: one that reports every instance at its true pose scores 1 / 1,
// one that reports nothing scores recall 0. A second detection of a part already found is a false
// positive, however close its pose.
TEST(BinEvaluation, PluggableDetectorIsScoredAgainstGroundTruth) {
  BinEvaluationSettings s;
  s.scenes = 1;
  s.part_types = {"flange", "hex_nut"};
  s.part_count = 3;
  s.first_seed = 2;
  s.detector = [](const PointCloud&, const Vector3f&, const std::vector<sim::PartModel>&) { return DetectResult{}; };
  const auto none = evaluate_on_bins(s);
  EXPECT_EQ(none.found, 0);
  EXPECT_EQ(none.detections, 0);
  ASSERT_EQ(none.instance_records.size(), 3u);
  // Oracle: the same bin simulated here gives the true poses (simulation is deterministic); plus one
  // detection 5 cm off, which must count as wrong.
  sim::BinSettings bs = sim::bin_preset("small");
  bs.part_types = s.part_types;
  bs.part_count = 3;
  bs.seed = 2;
  const auto truth = sim::simulate_bin(bs).parts;
  s.detector = [&](const PointCloud&, const Vector3f&, const std::vector<sim::PartModel>&) {
    DetectResult r;
    for (const auto& p : truth) {
      Detection d;
      d.model = p.type;
      d.T_scene_model = p.T_scene_model;
      r.detections.push_back(d);
    }
    Detection wrong = r.detections.front();
    wrong.T_scene_model.translation() += Eigen::Vector3d(0.05, 0.0, 0.0);
    r.detections.push_back(wrong);
    Detection again = r.detections[1];
    again.score = -1.0;  // scored below the first: it is the duplicate
    again.T_scene_model.translation() += Eigen::Vector3d(0.0, 0.0, 0.001);
    r.detections.push_back(again);
    return r;
  };
  const auto oracle = evaluate_on_bins(s);
  EXPECT_EQ(oracle.found, oracle.instances);
  EXPECT_EQ(oracle.detections, 5);
  EXPECT_EQ(oracle.correct_detections, 3);
  ASSERT_EQ(oracle.detection_records.size(), 5u);
  EXPECT_TRUE(oracle.detection_records[1].correct);
  EXPECT_FALSE(oracle.detection_records[4].correct);
  for (const auto& ir : oracle.instance_records) EXPECT_LT(ir.error, 1e-6);
}

TEST(PoseError, AddAndAddS) {
  PointCloud m;
  for (int i = 0; i < 8; ++i) m.positions.emplace_back(std::cos(i * 0.785398f), std::sin(i * 0.785398f), 0.0f);
  Isometry3d a = Isometry3d::Identity(), b = Isometry3d::Identity();
  b.translation() = Eigen::Vector3d(0.1, 0, 0);
  EXPECT_NEAR(add_error(m, a, b), 0.1, 1e-6);
  b = Isometry3d(Eigen::AngleAxisd(0.785398163, Eigen::Vector3d::UnitZ()));  // symmetry of the octagon
  EXPECT_GT(add_error(m, a, b), 0.7);
  EXPECT_LT(adds_error(m, a, b), 1e-6);
}

// The pipe elbow turned half a turn about the bisector of its bend (in the bend plane) is itself again:
// its two open ends swap. ADD counts that pose 0.47 D off, so the evaluation scores the elbow by ADD-S; the
// L-bracket, whose legs differ, stays on ADD.
TEST(PoseError, PipeElbowHalfTurnIsASymmetry) {
  const sim::PipeElbowSettings es;
  const PointCloud elbow = sim::sample_surface(sim::make_pipe_elbow(es), 3000, 4);
  const double diameter = bounding_box(elbow).diagonal();
  const Eigen::Vector3d bisector(std::cos(0.5 * es.bend_angle), std::sin(0.5 * es.bend_angle), 0.0);
  const Isometry3d turned(Eigen::AngleAxisd(std::numbers::pi, bisector));
  EXPECT_GT(add_error(elbow, Isometry3d::Identity(), turned), 0.3 * diameter);
  EXPECT_LT(adds_error(elbow, Isometry3d::Identity(), turned), 0.02 * diameter);  // sampling: ~1 point spacing
  const Isometry3d quarter(Eigen::AngleAxisd(0.5 * std::numbers::pi, bisector));  // not a symmetry
  EXPECT_GT(adds_error(elbow, Isometry3d::Identity(), quarter), 0.05 * diameter);
  EXPECT_TRUE(is_symmetric_part("pipe_elbow"));
  EXPECT_FALSE(is_symmetric_part("l_bracket"));
}

}  // namespace
}  // namespace rpk::recognition
