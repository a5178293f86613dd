// Ground-truth tests of vector-pair detection: a part at a known pose in a scanned scene, a small
// simulated bin, and bad inputs (no object, mismatched units).
#include <gtest/gtest.h>
#include "rpk/core/error.hpp"
#include "rpk/recognition/bin_evaluation.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/sim/parts.hpp"
#include "rpk/sim/primitives.hpp"
#include "rpk/sim/raycast_scene.hpp"
#include "rpk/sim/structured_light_scanner.hpp"

namespace rpk::recognition {
namespace {

const Eigen::Vector3d kSensor(0.0, 0.0, 0.45);

// Scanner straight down from kSensor; floor at z = 0, the part posed by T (if given).
PointCloud scan_scene(const TriangleMesh* part, const Isometry3d& T) {
  sim::RaycastScene rc;
  Isometry3d floor = Isometry3d::Identity();
  floor.translation() = Eigen::Vector3d(0, 0, -0.005);
  sim::SceneObject fo;
  fo.T_scene_model = floor;
  rc.add(sim::make_box({0.3, 0.3, 0.01}), fo);
  if (part) {
    sim::SceneObject po;
    po.instance_id = 1;
    po.T_scene_model = T;
    rc.add(*part, po);
  }
  Isometry3d T_scene_camera = Isometry3d::Identity();
  T_scene_camera.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  T_scene_camera.translation() = kSensor;
  sim::StructuredLightSettings ss;
  ss.camera = PinholeCamera{.width = 320, .height = 240, .fx = 300.0, .fy = 300.0, .cx = 159.5, .cy = 119.5};
  return sim::scan_structured_light(rc, T_scene_camera, ss).cloud;
}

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
}

TEST(VectorPairDetection, SingleFlangeAtKnownPose) { expect_single_part_found("flange", sim::make_flange(), true); }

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

// A small simulated bin with ground truth. The goal (most visible instances found) is NOT met yet
// (recall ~1/3 here, see docs/recognition.md); this checks that correct instances are found and that
// detections are mostly correct, with reduced settings to keep the suite fast.
TEST(VectorPairDetection, SmallBinFindsVisibleInstancesPrecisely) {
  BinEvaluationSettings s;
  s.scenes = 1;
  s.part_types = {"l_bracket", "flange"};
  s.part_count = 3;
  s.first_seed = 3;
  s.train = fast_train();
  s.detect.max_reference_points = 300;
  s.detect.candidates_per_shell = 20;
  s.detect.max_hypotheses = 12;
  const auto r = evaluate_on_bins(s);
  ASSERT_GT(r.instances, 0);
  EXPECT_GE(r.found, 1) << r.per_scene.front();
  EXPECT_GE(r.precision(), 0.5) << r.per_scene.front();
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

}  // namespace
}  // namespace rpk::recognition
