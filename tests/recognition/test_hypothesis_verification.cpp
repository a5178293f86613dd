// Ground-truth tests of hypothesis verification (thesis seed 003, chapter 5): two boxes scanned on a floor
// at known poses; among candidates with the true poses, a duplicate that collides with a true one, a box
// floating in front of the measured surface and a box sunk where nothing is seen, exactly the true ones
// must be chosen. Bad inputs throw.
#include <gtest/gtest.h>
#include "rpk/core/error.hpp"
#include "rpk/recognition/hypothesis_verification.hpp"
#include "rpk/sim/mesh_tools.hpp"
#include "rpk/sim/primitives.hpp"
#include "rpk/sim/raycast_scene.hpp"
#include "rpk/sim/structured_light_scanner.hpp"

namespace rpk::recognition {
namespace {

const Eigen::Vector3d kSensor(0.0, 0.0, 0.5);

Isometry3d pose(double x, double y, double z, double yaw) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

struct Fixture {
  TriangleMesh box = sim::make_box({0.06, 0.04, 0.03});  // centred on its origin
  PointCloud model;
  PointCloud scene;
  std::vector<Isometry3d> truth{pose(-0.05, 0.0, 0.015, 0.3), pose(0.06, 0.02, 0.015, -0.5)};
  Fixture() {
    model = sim::sample_surface(box, 3000, 3);
    sim::RaycastScene rc;
    sim::SceneObject floor;
    floor.T_scene_model = pose(0, 0, -0.005, 0);
    rc.add(sim::make_box({0.4, 0.4, 0.01}), floor);
    for (std::size_t i = 0; i < truth.size(); ++i) {
      sim::SceneObject o;
      o.instance_id = int(i) + 1;
      o.T_scene_model = truth[i];
      rc.add(box, o);
    }
    Isometry3d T_scene_camera = Isometry3d::Identity();
    T_scene_camera.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
    T_scene_camera.translation() = kSensor;
    sim::StructuredLightSettings ss;
    ss.camera = PinholeCamera{.width = 320, .height = 240, .fx = 300.0, .fy = 300.0, .cx = 159.5, .cy = 119.5};
    scene = sim::scan_structured_light(rc, T_scene_camera, ss).cloud;
  }
  Detection candidate(const Isometry3d& T) const {
    Detection d;
    d.model = "box";
    d.T_scene_model = T;
    return d;
  }
};

HypothesisVerificationSettings settings() {
  HypothesisVerificationSettings s;
  s.sensor_position = kSensor.cast<float>();
  return s;
}

TEST(HypothesisVerification, KeepsExactlyTheTrueBoxes) {
  const Fixture f;
  ASSERT_GT(f.scene.size(), 5000u);
  std::vector<Detection> c;
  c.push_back(f.candidate(f.truth[0]));
  c.push_back(f.candidate(pose(-0.04, 0.01, 0.015, 0.5)));  // 1: overlaps box 0 (collision, explains less)
  c.push_back(f.candidate(f.truth[1]));
  c.push_back(f.candidate(pose(0.0, -0.1, 0.08, 0.0)));     // 3: floating above the floor (conflict)
  c.push_back(f.candidate(pose(0.0, 0.12, -0.03, 0.0)));    // 4: under the floor (hidden: no evidence)
  const auto r = verify_hypotheses(f.scene, c, {f.model}, settings());
  EXPECT_EQ(r.accepted, (std::vector<int>{0, 2}));
  EXPECT_GT(r.collisions, 0);
  EXPECT_GT(r.conflict_pixels[3], r.explained_pixels[3]);
  EXPECT_EQ(r.explained_pixels[4], 0);
  EXPECT_GT(r.explained_pixels[0], 200);
  EXPECT_LT(r.conflict_pixels[0], r.explained_pixels[0] / 10);
}

TEST(HypothesisVerification, DuplicateOfOneBoxIsDropped) {
  const Fixture f;
  Isometry3d nudged = f.truth[1];
  nudged.translation() += Eigen::Vector3d(0.002, 0.0, 0.0);  // same box, 2 mm off: explains the same pixels
  const auto r = verify_hypotheses(f.scene, {f.candidate(f.truth[1]), f.candidate(nudged)}, {f.model}, settings());
  ASSERT_EQ(r.accepted.size(), 1u);
  EXPECT_EQ(r.collisions, 1);
}

TEST(HypothesisVerification, DeterministicAndEmptyInputs) {
  const Fixture f;
  std::vector<Detection> c{f.candidate(f.truth[0]), f.candidate(f.truth[1]), f.candidate(pose(-0.045, 0.0, 0.02, 0.4))};
  const auto a = verify_hypotheses(f.scene, c, {f.model}, settings());
  const auto b = verify_hypotheses(f.scene, c, {f.model}, settings());
  EXPECT_EQ(a.accepted, b.accepted);
  EXPECT_DOUBLE_EQ(a.cost, b.cost);
  EXPECT_TRUE(verify_hypotheses(f.scene, {}, {f.model}, settings()).accepted.empty());
}

TEST(HypothesisVerification, BadInputsThrow) {
  const Fixture f;
  Detection d = f.candidate(f.truth[0]);
  d.model_index = 3;
  EXPECT_THROW(verify_hypotheses(f.scene, {d}, {f.model}, settings()), InvalidArgument);
  PointCloud no_normals;
  no_normals.positions = f.model.positions;
  EXPECT_THROW(verify_hypotheses(f.scene, {f.candidate(f.truth[0])}, {no_normals}, settings()), InvalidArgument);
  EXPECT_THROW(verify_hypotheses(PointCloud{}, {f.candidate(f.truth[0])}, {f.model}, settings()), InvalidArgument);
  auto s = settings();
  s.weight = 1.5;
  EXPECT_THROW(verify_hypotheses(f.scene, {f.candidate(f.truth[0])}, {f.model}, s), InvalidArgument);
}

}  // namespace
}  // namespace rpk::recognition
