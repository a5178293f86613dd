// Ground-truth tests of hypothesis verification (thesis seed 003, chapter 5): two boxes scanned on a floor
// at known poses; among candidates with the true poses, a duplicate that collides with a true one, a box
// floating in front of the measured surface and a box sunk where nothing is seen, exactly the true ones
// must be chosen. An L-bracket turned over onto its visible base face (its upright leg pushed 39 mm into
// the floor, hidden behind the base) explains the scan as the true pose does; with the floor known it is
// rejected. A pipe elbow hidden behind its own wall is not taken for a part sunk inside another. A stepped
// shaft explains more than the shaft that is its first two steps, though its model is sparser, and of two
// hypotheses explaining the same pixels the one claiming less unmeasured surface is chosen. Bad inputs throw.
#include <gtest/gtest.h>
#include <algorithm>
#include <limits>
#include <numbers>
#include "recognition/internal/detection_selection.hpp"
#include "recognition/recognition_scenes.hpp"
#include "rpk/core/error.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/recognition/hypothesis_verification.hpp"
#include "rpk/sim/mesh_tools.hpp"
#include "rpk/sim/parts.hpp"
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
    scene = test_scenes::scan_from(rc, kSensor,
                                   PinholeCamera{.width = 320, .height = 240, .fx = 300.0, .fy = 300.0, .cx = 159.5, .cy = 119.5});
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
  EXPECT_EQ(r.outline_pixels[0], 0);  // a 30 mm box: too thick for the outline test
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
  EXPECT_EQ(r.colliding, (std::vector<std::pair<int, int>>{{0, 1}}));
}

// Of accepted candidates that collide, the better-ranked (score x support) stays; the others are untouched.
TEST(HypothesisVerification, OfTwoCollidingAcceptedPartsTheBetterStays) {
  std::vector<Detection> c(4);
  const double score[] = {0.5, 0.9, 0.7, 0.8};
  for (std::size_t i = 0; i < c.size(); ++i) {
    c[i].score = score[i];
    c[i].support = 100;
  }
  EXPECT_EQ(internal::without_colliding(c, {0, 1, 2, 3}, {{0, 1}, {2, 3}}), (std::vector<int>{1, 3}));
  EXPECT_EQ(internal::without_colliding(c, {0, 2}, {{0, 1}, {2, 3}}), (std::vector<int>{0, 2}));  // 1, 3 not accepted
}

// A box turned a right angle on its true place overhangs the floor: 0.29 of the pixels it shows lie in front of
// the floor (conflicts), but it alone explains the rest of the true box's top face. It is not chosen
// (max_conflict_fraction); the true pose, with few conflicts, is.
TEST(HypothesisVerification, HypothesisLargelyInFrontOfTheSurfaceIsNotChosen) {
  const Fixture f;
  Isometry3d turned = f.truth[0];
  turned.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() * turned.linear();
  const std::vector<Detection> c{f.candidate(turned), f.candidate(f.truth[1])};
  HypothesisVerificationSettings any = settings();
  any.max_conflict_fraction = 1.0;
  const auto r = verify_hypotheses(f.scene, c, {f.model}, any);
  ASSERT_GT(r.conflict_pixels[0], settings().max_conflict_fraction * r.visible_pixels[0]);
  EXPECT_EQ(r.accepted, (std::vector<int>{0, 1}));
  EXPECT_EQ(verify_hypotheses(f.scene, c, {f.model}, settings()).accepted, (std::vector<int>{1}));
  const auto truth = verify_hypotheses(f.scene, {f.candidate(f.truth[0]), f.candidate(f.truth[1])}, {f.model}, settings());
  EXPECT_EQ(truth.accepted, (std::vector<int>{0, 1}));
  EXPECT_LT(truth.conflict_pixels[0], 0.1 * truth.visible_pixels[0]);
}

// Splats: a model on a 4 mm grid (2.4 pixels here) explains most of the pixels a dense one does. One pixel
// per point, it covers a fifth of its face, and a duplicate of it shares few pixels with the original.
TEST(HypothesisVerification, SparseModelExplainsItsWholeFace) {
  const Fixture f;
  VoxelDownsampleSettings grid;
  grid.voxel_size = 0.004f;
  PointCloud sparse = voxel_downsample(f.model, grid).cloud;
  ASSERT_TRUE(sparse.has_normals());
  const std::vector<Detection> c{f.candidate(f.truth[0])};
  const auto dense = verify_hypotheses(f.scene, c, {f.model}, settings());
  const auto splats = verify_hypotheses(f.scene, c, {sparse}, settings());
  HypothesisVerificationSettings points = settings();
  points.splat_radius = 0.0;
  const auto single = verify_hypotheses(f.scene, c, {sparse}, points);
  EXPECT_GT(splats.explained_pixels[0], 0.7 * dense.explained_pixels[0]);
  EXPECT_LT(single.explained_pixels[0], 0.5 * dense.explained_pixels[0]);
  EXPECT_LT(splats.conflict_pixels[0], splats.explained_pixels[0] / 10);
}

// A box sunk into the floor with its top face flush with it, where nothing stands: its top face "explains"
// floor pixels and its sides are hidden behind the floor, which continues that face. The true boxes show
// 0.22 (top face) to 0.5 (one view of a convex solid) of their surface, and nothing flush hides them.
TEST(HypothesisVerification, FlushPartIsSeenAndFloorAsBackgroundExplainsNothing) {
  const Fixture f;
  const Detection flush = f.candidate(pose(0.13, -0.13, -0.015, 0.2));
  const std::vector<Detection> c{f.candidate(f.truth[0]), f.candidate(f.truth[1]), flush,
                                 f.candidate(pose(0.0, -0.1, 0.08, 0.0))};  // 3: floating (conflict)
  const auto r = verify_hypotheses(f.scene, c, {f.model}, settings());
  EXPECT_EQ(r.accepted, (std::vector<int>{0, 1, 2}));
  EXPECT_GT(r.explained_pixels[2], 200);
  EXPECT_GT(r.flush_hidden_pixels[2], r.explained_pixels[2] / 6);  // above the report threshold 0.15
  for (int i : {0, 1}) {
    EXPECT_GT(r.visibility[std::size_t(i)], 0.2) << i;
    EXPECT_LT(r.visibility[std::size_t(i)], 0.5) << i;
    EXPECT_LT(r.flush_hidden_pixels[std::size_t(i)], r.explained_pixels[std::size_t(i)] / 20) << i;
  }
  // The floor as background: depth for the conflict test, evidence for no part.
  std::vector<std::size_t> on_floor, off_floor;
  for (std::size_t i = 0; i < f.scene.size(); ++i) (f.scene.positions[i].z() < 0.001f ? on_floor : off_floor).push_back(i);
  const PointCloud background = select(f.scene, on_floor);
  auto s = settings();
  s.background = &background;
  const auto b = verify_hypotheses(select(f.scene, off_floor), c, {f.model}, s);
  EXPECT_EQ(b.accepted, (std::vector<int>{0, 1}));
  EXPECT_EQ(b.explained_pixels[2], 0);
  EXPECT_EQ(b.visibility[2], 0.0);
  EXPECT_GT(b.conflict_pixels[3], 200);
  EXPECT_NEAR(b.explained_pixels[0], r.explained_pixels[0], r.explained_pixels[0] / 20);
}

// A pipe elbow lying on the floor, its model as sparse as a trained one (1.6 mm points on 0.9 mm pixels):
// through the gaps between the outer wall's splats and past its grazing sides its inner wall shows, hidden
// behind the outer wall. That surface is the pipe's own, not one flush with a face of a part sunk inside
// another: not counted (own_surface_gate; without it, in medium bins, 0.44 of a true pipe's explained pixels
// were flush-hidden and every pipe was left out).
TEST(HypothesisVerification, PipeHiddenBehindItsOwnWallIsNotFlush) {
  const TriangleMesh pipe = sim::make_pipe_elbow();
  const Isometry3d truth = pose(-0.02, -0.02, 0.014, 0.4);
  const PointCloud scene = test_scenes::scan_scene(
      &pipe, truth, PinholeCamera{.width = 640, .height = 480, .fx = 600.0, .fy = 600.0, .cx = 319.5, .cy = 239.5});
  VoxelDownsampleSettings grid;
  grid.voxel_size = 0.0016f;
  const PointCloud model = voxel_downsample(sim::sample_surface(pipe, 20000, 5), grid).cloud;
  Detection d;
  d.model = "pipe_elbow";
  d.T_scene_model = truth;
  auto hv = settings();
  hv.sensor_position = test_scenes::kSensor.cast<float>();
  const auto r = verify_hypotheses(scene, {d}, {model}, hv);
  ASSERT_EQ(r.accepted, (std::vector<int>{0}));
  EXPECT_GT(r.explained_pixels[0], 300);
  EXPECT_LT(r.flush_hidden_pixels[0], r.explained_pixels[0] / 20);
  hv.own_surface_gate = 0.0;
  const auto any = verify_hypotheses(scene, {d}, {model}, hv);
  EXPECT_GT(any.flush_hidden_pixels[0], any.explained_pixels[0] / 5);
}

// Shafts in the trained models' sampling: the stepped shaft (a shaft with a third, thinner step) at 1.5 mm,
// the shaft at 1.2 mm, on 0.9 mm pixels.
struct ShaftPair {
  PointCloud shaft, stepped;
  TriangleMesh stepped_mesh;
  ShaftPair() {
    sim::ShaftSettings st;
    st.steps.push_back({0.005, 0.015});
    stepped_mesh = sim::make_shaft(st);
    VoxelDownsampleSettings grid;
    grid.voxel_size = 0.0012f;
    shaft = voxel_downsample(sim::sample_surface(sim::make_shaft(), 20000, 5), grid).cloud;
    grid.voxel_size = 0.0015f;
    stepped = voxel_downsample(sim::sample_surface(stepped_mesh, 20000, 5), grid).cloud;
  }
};

Isometry3d lying_shaft() {  // axis along x, resting on the floor
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-0.035, 0.01, 0.01);
  return T;
}

Detection on(const char* model, int index, const Isometry3d& T) {
  Detection d;
  d.model = model;
  d.model_index = index;
  d.T_scene_model = T;
  return d;
}

// A washer lying on a plate, scanned on 0.8 mm pixels, and a washer hypothesis sunk into the plate elsewhere
// with its top face flush with the plate's. The flush one explains plate pixels no other hypothesis does, and
// a 2.5 mm washer's sides hidden inside the plate are within the depth tolerance of its face; but all around
// its outline the plate continues its face, where around the true washer's the plate lies 2.5 mm lower.
TEST(HypothesisVerification, WasherWhoseOutlineTheSurfaceContinuesIsNotChosen) {
  const TriangleMesh washer = sim::make_washer();
  sim::RaycastScene rc;
  sim::SceneObject floor, plate, part;
  floor.T_scene_model = pose(0, 0, -0.005, 0);
  rc.add(sim::make_box({0.4, 0.4, 0.01}), floor);
  plate.T_scene_model = pose(0, 0, 0.005, 0.1);  // top at z = 0.01
  rc.add(sim::make_box({0.12, 0.12, 0.01}), plate);
  const Isometry3d truth = pose(0.025, 0.01, 0.01, 0.0);
  part.instance_id = 1;
  part.T_scene_model = truth;
  rc.add(washer, part);
  const PointCloud scene =
      test_scenes::scan_from(rc, kSensor, PinholeCamera{.width = 640, .height = 480, .fx = 600.0, .fy = 600.0, .cx = 319.5,
                                                        .cy = 239.5});
  VoxelDownsampleSettings grid;
  grid.voxel_size = 0.001f;
  const PointCloud model = voxel_downsample(sim::sample_surface(washer, 20000, 5), grid).cloud;
  const std::vector<Detection> c{on("washer", 0, truth), on("washer", 0, pose(-0.025, -0.02, 0.0075, 0.0))};
  HypothesisVerificationSettings any = settings();
  any.max_flush_outline_share = std::numeric_limits<double>::infinity();
  const auto r = verify_hypotheses(scene, c, {model}, any);
  auto chosen = [](const std::vector<int>& accepted, int i) {
    return std::count(accepted.begin(), accepted.end(), i) == 1;
  };
  ASSERT_TRUE(chosen(r.accepted, 0));
  ASSERT_TRUE(chosen(r.accepted, 1));  // without the outline test
  ASSERT_GT(r.outline_pixels[0], 20);
  ASSERT_GT(r.outline_pixels[1], 20);
  EXPECT_LT(r.flush_outline_pixels[0], r.outline_pixels[0] / 5);
  EXPECT_GT(r.flush_outline_pixels[1], 0.8 * r.outline_pixels[1]);
  const auto with_test = verify_hypotheses(scene, c, {model}, settings()).accepted;
  EXPECT_TRUE(chosen(with_test, 0));
  EXPECT_FALSE(chosen(with_test, 1));
}

// A stepped shaft lying on the floor, and the shaft that is its first two steps, both at its pose. The whole
// part explains every pixel its sub-part does and more, but its sparser model's splats leave more gaps: one
// pixel per gap, the shaft explained more (908 against 845 pixels here) and was chosen. With the one-pixel
// gaps between splats closed (fill_splat_gaps) the stepped shaft explains more and is chosen.
TEST(HypothesisVerification, WholePartOutExplainsItsSubPartInASparserModel) {
  const ShaftPair m;
  const PinholeCamera medium{.width = 640, .height = 480, .fx = 600.0, .fy = 600.0, .cx = 319.5, .cy = 239.5};
  const PointCloud scene = test_scenes::scan_scene(&m.stepped_mesh, lying_shaft(), medium);
  auto hv = settings();
  hv.sensor_position = test_scenes::kSensor.cast<float>();
  const std::vector<Detection> c{on("stepped_shaft", 0, lying_shaft()), on("shaft", 1, lying_shaft())};
  const auto r = verify_hypotheses(scene, c, {m.stepped, m.shaft}, hv);
  EXPECT_EQ(r.accepted, (std::vector<int>{0}));
  EXPECT_GT(r.explained_pixels[0], r.explained_pixels[1] * 11 / 10);
  EXPECT_LT(r.conflict_pixels[0], r.explained_pixels[0] / 20);
  hv.fill_splat_gaps = false;
  const auto gaps = verify_hypotheses(scene, c, {m.stepped, m.shaft}, hv);
  EXPECT_LT(gaps.explained_pixels[0], gaps.explained_pixels[1]);
}

// A shaft lying on the floor with no measurement beyond its thin end (the projector's shadow, as beside
// parts in bins), and a stepped shaft made of the shaft's own points plus a third step reaching into that
// shadow: both explain exactly the same pixels. The third step claims surface nothing measured; at 0.2 per
// such pixel the shaft is chosen (on 2 mm pixels, a stepped shaft explaining 1 % more pixels than the true
// shaft it lay on beat it by that 1 % in two small bins of the whole catalogue).
TEST(HypothesisVerification, SurfaceClaimedWhereNothingWasMeasuredCosts) {
  const ShaftPair m;
  const TriangleMesh shaft_mesh = sim::make_shaft();
  const PinholeCamera medium{.width = 640, .height = 480, .fx = 600.0, .fy = 600.0, .cx = 319.5, .cy = 239.5};
  const PointCloud scanned = test_scenes::scan_scene(&shaft_mesh, lying_shaft(), medium);
  std::vector<std::size_t> lit;  // the shaft ends at x = 0.02; the shadow spans 0.02-0.045
  for (std::size_t i = 0; i < scanned.size(); ++i) {
    const Vector3f p = scanned.positions[i];
    if (!(p.x() > 0.0205f && p.x() < 0.045f && std::abs(p.y() - 0.01f) < 0.015f)) lit.push_back(i);
  }
  const PointCloud scene = select(scanned, lit);
  PointCloud longer = m.shaft;
  for (std::size_t i = 0; i < m.stepped.size(); ++i)
    if (m.stepped.positions[i].z() > 0.0555f) {
      longer.positions.push_back(m.stepped.positions[i]);
      longer.normals.push_back(m.stepped.normals[i]);
    }
  auto hv = settings();
  hv.sensor_position = test_scenes::kSensor.cast<float>();
  const std::vector<Detection> c{on("stepped_shaft", 0, lying_shaft()), on("shaft", 1, lying_shaft())};
  const auto r = verify_hypotheses(scene, c, {longer, m.shaft}, hv);
  EXPECT_EQ(r.explained_pixels[0], r.explained_pixels[1]);
  EXPECT_GT(r.unmeasured_pixels[0], r.unmeasured_pixels[1] + 50);
  EXPECT_EQ(r.accepted, (std::vector<int>{1}));
  hv.unmeasured_weight = 0.0;  // a tie: the first candidate stays
  EXPECT_EQ(verify_hypotheses(scene, c, {longer, m.shaft}, hv).accepted, (std::vector<int>{0}));
}

// A hex nut lying flat shows its top face only, and a washer lying on it explains that face: the washer is
// reported. A face match of the nut (SwitchingModels::face_only), tested with it in one more verification,
// explains the face better (the washer claims a ring over the nut's wider bore), and the washer is dropped.
// A true washer on the floor stays: a nut with its top face on the washer's reaches 10.5 mm into the floor.
TEST(HypothesisVerification, FaceMatchOfAnotherPartDropsADetectionOnItsFace) {
  const TriangleMesh nut_mesh = sim::make_hex_nut(), washer_mesh = sim::make_washer();
  const PointCloud nut = sim::sample_surface(nut_mesh, 6000, 3), washer = sim::sample_surface(washer_mesh, 4000, 4);
  const std::vector<internal::SelectionModel> models{{&washer, Vector3f::Zero(), bounding_box(washer).diagonal()},
                                                     {&nut, Vector3f::Zero(), bounding_box(nut).diagonal()}};
  internal::SelectionSettings s;
  s.sensor_position = test_scenes::kSensor.cast<float>();
  s.floor = Eigen::Vector4f(0, 0, 1, 0);
  const Isometry3d flat = pose(0.02, -0.01, 0.0, 0.3);
  const Isometry3d on_top = pose(0.02, -0.01, 0.013 - 0.0025, 0.0);  // the washer's top face on the nut's
  auto run = [&](const PointCloud& scene, const Isometry3d& washer_pose, const Isometry3d& nut_pose) {
    DetectResult r;
    std::vector<Detection> unreported;
    internal::select_detections(scene, {on("washer", 0, washer_pose)}, models, s, r, &unreported);
    const std::size_t before = r.detections.size();
    internal::veto_by_face_matches(scene, r, unreported, {on("hex_nut", 1, nut_pose)}, models, s);
    return std::make_pair(before, r);
  };
  const auto [reported, r] = run(test_scenes::scan_scene(&nut_mesh, flat), on_top, flat);
  EXPECT_EQ(reported, 1u);
  EXPECT_TRUE(r.detections.empty());
  EXPECT_TRUE(r.pick_order.empty());
  const Isometry3d lying = pose(-0.03, 0.02, 0.0, 0.0);
  const Isometry3d nut_under = pose(-0.03, 0.02, 0.0025 - 0.013, 0.1);
  const auto [true_reported, t] = run(test_scenes::scan_scene(&washer_mesh, lying), lying, nut_under);
  EXPECT_EQ(true_reported, 1u);
  ASSERT_EQ(t.detections.size(), 1u);
  EXPECT_EQ(t.detections[0].model, "washer");
  EXPECT_EQ(t.pick_order, (std::vector<int>{0}));
}

// Selection reports neither a part flush with the surface around it nor one showing too little of itself.
TEST(HypothesisVerification, FlushOrBarelyVisiblePartsAreNotReported) {
  const Fixture f;
  const std::vector<internal::SelectionModel> models{{&f.model, Vector3f::Zero(), bounding_box(f.model).diagonal()}};
  internal::SelectionSettings s;
  s.sensor_position = kSensor.cast<float>();
  auto detections = [&](const std::vector<Detection>& c) {
    DetectResult r;
    internal::select_detections(f.scene, c, models, s, r);
    return r.detections.size();
  };
  const std::vector<Detection> flush{f.candidate(pose(0.13, -0.13, -0.015, 0.2))};
  const std::vector<Detection> box{f.candidate(f.truth[0])};
  EXPECT_EQ(detections(flush), 1u);
  s.max_flush_hidden_share = 0.15;
  EXPECT_EQ(detections(flush), 0u);
  EXPECT_EQ(detections(box), 1u);
  s.min_reported_visibility = 0.15;
  EXPECT_EQ(detections(box), 1u);
  s.min_reported_visibility = 0.6;
  EXPECT_EQ(detections(box), 0u);
  // Left out of the report, it is still accepted: where a detector looks again it explains the scene.
  DetectResult r;
  std::vector<Detection> unreported;
  internal::select_detections(f.scene, box, models, s, r, &unreported);
  EXPECT_TRUE(r.detections.empty());
  ASSERT_EQ(unreported.size(), 1u);
  EXPECT_EQ(internal::all_accepted(r, unreported).size(), 1u);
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

TEST(HypothesisVerification, DepthBelowPlaneHandComputed) {
  PointCloud c;
  c.positions = {Vector3f(0, 0, 0.01f), Vector3f(0, 0, -0.02f), Vector3f(0.1f, 0, -0.005f)};
  const Eigen::Vector4f floor(0, 0, 1, 0);  // z = 0, parts above
  EXPECT_NEAR(depth_below_plane(c, Isometry3d::Identity(), floor), 0.02, 1e-6);
  Isometry3d up = Isometry3d::Identity();
  up.translation() = Eigen::Vector3d(0, 0, 0.03);
  EXPECT_EQ(depth_below_plane(c, up, floor), 0.0);  // all points above
  EXPECT_NEAR(depth_below_plane(c, Isometry3d::Identity(), Eigen::Vector4f(0, 0, 1, -0.01f)), 0.03, 1e-6);  // floor at z = 0.01
  EXPECT_EQ(depth_below_plane(c, Isometry3d::Identity(), Eigen::Vector4f::Constant(std::numeric_limits<float>::quiet_NaN())), 0.0);
}

// L-bracket (base 60 mm along x, upright 45 mm along z, 6 mm thick) resting on its base, scanned from above.
// Turned over by pi about its width axis and shifted by (63, 0, 6) mm in its own frame, its base lies where the
// true base is, upside down, and its upright hangs 39 mm below the floor behind the base.
TEST(HypothesisVerification, BracketTurnedIntoTheFloorIsRejected) {
  const TriangleMesh bracket = sim::make_l_bracket();
  const PointCloud model = sim::sample_surface(bracket, 4000, 5);
  Isometry3d truth = Isometry3d::Identity();
  truth.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  truth.translation() = Eigen::Vector3d(-0.02, 0.01, 0.0);
  const PointCloud scene = test_scenes::scan_scene(&bracket, truth);
  Isometry3d turn = Isometry3d::Identity();
  turn.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitY()).toRotationMatrix();
  turn.translation() = Eigen::Vector3d(0.063, 0.0, 0.006);
  Detection wrong;
  wrong.model = "l_bracket";
  wrong.T_scene_model = truth * turn;
  Detection right = wrong;
  right.T_scene_model = truth;
  auto s = settings();
  s.sensor_position = test_scenes::kSensor.cast<float>();
  // Without the floor, the turned pose alone is accepted: rendering cannot see the sunk leg.
  const auto blind = verify_hypotheses(scene, {wrong}, {model}, s);
  EXPECT_EQ(blind.accepted, (std::vector<int>{0}));
  EXPECT_GT(blind.explained_pixels[0], 5 * blind.conflict_pixels[0]);
  s.floor = Eigen::Vector4f(0, 0, 1, 0);
  const auto r = verify_hypotheses(scene, {wrong, right}, {model}, s);
  EXPECT_EQ(r.accepted, (std::vector<int>{1}));
  EXPECT_EQ(r.below_floor, 1);
  EXPECT_NEAR(r.floor_depth[0], 0.039, 0.001);  // 45 - 6 mm
  EXPECT_LT(r.floor_depth[1], 1e-4);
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
