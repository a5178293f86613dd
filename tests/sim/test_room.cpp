// The room scene: the camera path closes a loop, the TUM-layout output reads back through
// rpk::io::RgbdSequence with calib.json, depth and ground-truth poses agree across frames, masks mark
// exactly the people, and the thermal camera sees them warm where the extrinsics put them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include "rpk/io/image_io.hpp"
#include "rpk/io/rgbd_sequence.hpp"
#include "rpk/sim/primitives.hpp"
#include "rpk/sim/room_scene.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;
using namespace rpk::sim;

namespace {
RoomSettings tiny_room(int frames) {
  RoomSettings s = room_preset("small");
  s.frame_count = frames;
  return s;
}
std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST(RoomScene, CameraPathIsASmoothLoop) {
  RoomSettings s;
  const Isometry3d a = room_camera_pose(s, 0.0), b = room_camera_pose(s, 1.0);
  EXPECT_LT((a.translation() - b.translation()).norm(), 1e-9);
  EXPECT_LT(rotation_angle(a.inverse() * b), 1e-9);
  double max_step = 0, max_turn = 0;
  for (int i = 1; i <= 300; ++i) {
    const Isometry3d p = room_camera_pose(s, (i - 1) / 300.0), q = room_camera_pose(s, i / 300.0);
    max_step = std::max(max_step, (q.translation() - p.translation()).norm());
    max_turn = std::max(max_turn, rotation_angle(p.inverse() * q));
    EXPECT_NEAR(q.linear().determinant(), 1.0, 1e-9);
  }
  EXPECT_LT(max_step, 0.05);  // [m] per frame at 300 frames a loop
  EXPECT_LT(max_turn, 0.05);  // [rad]
  EXPECT_GT(max_step, 0.005);
}

class RoomOutputTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    settings_ = new RoomSettings(tiny_room(8));
    dir_ = new std::filesystem::path(rpk::test::scratch_dir("sim_room"));
    info_ = new RoomSequenceInfo(simulate_room(*settings_, *dir_));
  }
  static void TearDownTestSuite() {
    delete settings_;
    delete dir_;
    delete info_;
  }
  static RoomSettings* settings_;
  static std::filesystem::path* dir_;
  static RoomSequenceInfo* info_;
};
RoomSettings* RoomOutputTest::settings_ = nullptr;
std::filesystem::path* RoomOutputTest::dir_ = nullptr;
RoomSequenceInfo* RoomOutputTest::info_ = nullptr;

TEST_F(RoomOutputTest, TumLayoutReadsBackAndDepthAgreesAcrossFramesWithGroundTruth) {
  const auto seq = io::RgbdSequence::open(*dir_);
  ASSERT_EQ(seq.size(), 8u);
  EXPECT_EQ(seq.camera_source(), "calib.json");
  EXPECT_EQ(seq.camera().width, 320);
  EXPECT_DOUBLE_EQ(seq.camera().fx, settings_->rgbd.intrinsics.fx);
  EXPECT_DOUBLE_EQ(seq.depth_scale(), 5000.0);
  ASSERT_TRUE(seq.has_groundtruth());
  const auto f0 = seq.frame(0), f5 = seq.frame(1);
  ASSERT_TRUE(f0.T_world_camera && f5.T_world_camera);
  const PointCloud c0 = back_project(f0.depth, seq.camera(), {.depth_scale = seq.depth_scale(), .max_depth = 10.0});
  ASSERT_GT(c0.size(), 30000u);
  // Frame-0 points, moved by the ground truth into frame 1 (45 degrees on along the loop), land on frame 1's depth where visible.
  const Isometry3d T_5_0 = f5.T_world_camera->inverse() * *f0.T_world_camera;
  const PointCloud in5 = transformed(c0, T_5_0);
  std::vector<double> diffs;
  for (const auto& p : project(in5, seq.camera())) {
    const int u = int(std::lround(p.u)), v = int(std::lround(p.v));
    if (!f5.depth.contains(u, v) || f5.depth.at(u, v) == 0) continue;
    const double z5 = f5.depth.at(u, v) / seq.depth_scale();
    if (std::abs(z5 - p.depth) < 0.2) diffs.push_back(std::abs(z5 - p.depth));  // skip occlusions and people
  }
  ASSERT_GT(diffs.size(), 5000u);
  std::nth_element(diffs.begin(), diffs.begin() + long(diffs.size() / 2), diffs.end());
  EXPECT_LT(diffs[diffs.size() / 2], 0.02);  // pixel rounding on oblique surfaces plus depth noise
  // Points stay inside the room, up to the depth noise model at their range.
  const PointCloud world = transformed(c0, *f0.T_world_camera);
  for (std::size_t i = 0; i < world.size(); ++i) {
    const auto& p = world.positions[i];
    const float tol = float(5 * depth_noise_sigma(settings_->rgbd.noise, c0.positions[i].z()) + 0.01);
    EXPECT_LT(std::abs(p.x()), 0.5f * float(settings_->room_size.x()) + tol);
    EXPECT_LT(std::abs(p.y()), 0.5f * float(settings_->room_size.y()) + tol);
    EXPECT_GT(p.z(), -tol);
    EXPECT_LT(p.z(), float(settings_->room_size.z()) + tol);
  }
}

TEST_F(RoomOutputTest, MasksMarkExactlyThePeopleAndTheyAreWarm) {
  RaycastScene scene = make_room_scene(*settings_);
  EXPECT_GT(info_->dynamic_pixels, 0u);
  std::size_t frames_with_people = 0;
  for (int i = 0; i < settings_->frame_count; i += 2) {
    const double t_rel = i / settings_->frame_rate;
    pose_room_people(scene, *settings_, t_rel);
    RgbdCameraSettings cam = settings_->rgbd;
    cam.noise.enabled = false;
    const RgbdFrame f = render_rgbd(scene, info_->groundtruth[std::size_t(i)].pose, cam);
    char name[64];
    std::snprintf(name, sizeof name, "%.6f.png", settings_->start_time + t_rel);
    const GrayImage8 mask = io::read_gray_png(*dir_ / "mask" / name);
    ASSERT_EQ(mask.pixels.size(), f.instance.pixels.size());
    std::size_t person = 0;
    for (std::size_t k = 0; k < mask.pixels.size(); ++k) {
      const bool is_person = f.instance.pixels[k] >= 1000;
      EXPECT_EQ(mask.pixels[k] == 255, is_person);
      person += is_person;
    }
    if (person > 200) ++frames_with_people;
    // Thermal: warm where the person is, room temperature elsewhere.
    const GrayImage16 raw = io::read_depth_png(*dir_ / "thermal" / name);
    ASSERT_EQ(raw.width, settings_->thermal.intrinsics.width);
    double max_k = 0, min_k = 1e9;
    for (auto v : raw.pixels) {
      max_k = std::max(max_k, v / 100.0);
      min_k = std::min(min_k, v / 100.0);
    }
    EXPECT_GT(min_k, 285.0);
    if (person > 2000) {
      EXPECT_GT(max_k, 302.0);
    }
  }
  EXPECT_GT(frames_with_people, 0u);
}

TEST(RoomScene, ThermalCameraIsRegisteredByItsExtrinsics) {
  // A warm sphere 2 m ahead of the RGB camera; the thermal camera sits 10 cm to the right.
  RaycastScene scene;
  SceneObject room;
  room.temperature = 290.0;
  Isometry3d far = Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(0, 0, 6);
  room.T_scene_model = far;
  scene.add(make_box({20, 20, 0.1}), room);
  SceneObject warm;
  warm.temperature = 310.0;
  warm.T_scene_model.translation() = Eigen::Vector3d(0.2, -0.1, 2.0);
  scene.add(make_sphere(0.15), warm);
  ThermalCameraSettings s;
  s.T_rgb_thermal = Isometry3d(Eigen::Translation3d(0.1, 0.0, 0.0));
  s.noise_sigma = 0.0;
  const Image<float> k = render_thermal(scene, Isometry3d::Identity(), s);
  double su = 0, sv = 0, w = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u)
      if (k.at(u, v) > 300.0f) {
        su += u;
        sv += v;
        w += 1;
      }
  ASSERT_GT(w, 20.0);
  const auto expected = s.intrinsics.project(s.T_rgb_thermal.inverse() * Eigen::Vector3d(0.2, -0.1, 2.0));
  ASSERT_TRUE(expected);
  // The sphere projects (nearly) symmetrically about its centre's pixel.
  EXPECT_NEAR(su / w, expected->x(), 1.5);
  EXPECT_NEAR(sv / w, expected->y(), 1.5);
}

TEST(RoomScene, SameSeedSameBytes) {
  const auto a = rpk::test::scratch_dir("sim_room_a"), b = rpk::test::scratch_dir("sim_room_b");
  simulate_room(tiny_room(2), a);
  simulate_room(tiny_room(2), b);
  for (const char* f : {"rgb.txt", "depth.txt", "groundtruth.txt", "calib.json", "depth/1000.033333.png", "rgb/1000.033333.png",
                        "thermal/1000.033333.png", "mask/1000.033333.png"}) {
    EXPECT_FALSE(file_bytes(a / f).empty()) << f;
    EXPECT_EQ(file_bytes(a / f), file_bytes(b / f)) << f;
  }
}
