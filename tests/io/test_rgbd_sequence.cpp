// TUM-layout RGB-D sequences: index association (as TUM's associate.py), camera choice, the index
// writer, and real frames: ICL-NUIM living room (5 frames with ground-truth poses, negative fy) and a
// TUM fr2 Kinect frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "rpk/core/camera.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/rgbd_sequence.hpp"
#include "rpk/io/trajectory_io.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;
namespace fs = std::filesystem;

namespace {
void write_text(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

/// rgb.txt / depth.txt naming files that need not exist (index-only tests never load images).
void write_lists(const fs::path& dir, const std::vector<double>& rgb, const std::vector<double>& depth) {
  std::ostringstream r, d;
  r << "# color images\n# timestamp filename\n";
  d << "# depth maps\n";
  for (double t : rgb) r << std::to_string(t) << " rgb/" << t << ".png\n";
  for (double t : depth) d << std::to_string(t) << " depth/" << t << ".png\n";
  write_text(dir / "rgb.txt", r.str());
  write_text(dir / "depth.txt", d.str());
}

/// A TUM-layout copy of the slambook2 ICL-NUIM frames: symlinked PNGs, index and ground truth written
/// with write_tum_index (pose.txt has no timestamps; frame i gets timestamp i).
fs::path make_icl_sequence(const fs::path& src, const std::string& folder_name) {
  const auto dir = test::scratch_dir(folder_name);
  fs::create_directories(dir / "rgb");
  fs::create_directories(dir / "depth");
  std::ifstream poses(src / "pose.txt");
  std::vector<io::TumIndexFrame> frames;
  for (int i = 1; i <= 5; ++i) {
    double tx, ty, tz, qx, qy, qz, qw;
    poses >> tx >> ty >> tz >> qx >> qy >> qz >> qw;
    const std::string name = std::to_string(i) + ".png";
    fs::create_symlink(src / "color" / name, dir / "rgb" / name);
    fs::create_symlink(src / "depth" / name, dir / "depth" / name);
    frames.push_back({double(i), std::nullopt, "rgb/" + name, "depth/" + name,
                      isometry_from_tq(Eigen::Vector3d(tx, ty, tz), Eigen::Quaterniond(qw, qx, qy, qz))});
  }
  io::write_tum_index(dir, frames);
  return dir;
}

/// Median |z_B(projected) - depth_B| over points of frame a that land on valid depth in frame b.
double median_depth_disagreement(const io::RgbdSequence& seq, std::size_t a, std::size_t b, const PinholeCamera& cam,
                                 std::size_t* compared = nullptr) {
  const auto fa = seq.frame(a), fb = seq.frame(b);
  const PointCloud cloud_a = back_project(fa.depth, cam, {.depth_scale = seq.depth_scale(), .stride = 4});
  const Isometry3d T_b_a = fb.T_world_camera->inverse() * *fa.T_world_camera;
  std::vector<double> diffs;
  for (std::size_t k = 0; k < cloud_a.size(); ++k) {
    const Eigen::Vector3d p_b = T_b_a * cloud_a.positions[k].cast<double>();
    const auto uv = cam.project(p_b);
    if (!uv) continue;
    const int u = int(std::lround((*uv)(0))), v = int(std::lround((*uv)(1)));
    if (!fb.depth.contains(u, v) || fb.depth.at(u, v) == 0) continue;
    diffs.push_back(std::abs(p_b.z() - fb.depth.at(u, v) / seq.depth_scale()));
  }
  if (compared) *compared = diffs.size();
  if (diffs.empty()) return INFINITY;
  std::nth_element(diffs.begin(), diffs.begin() + std::ptrdiff_t(diffs.size() / 2), diffs.end());
  return diffs[diffs.size() / 2];
}
}  // namespace

TEST(RgbdSequence, AssociatesLikeTumAssociatePy) {
  const auto dir = test::scratch_dir("rgbd_assoc");
  // Candidates within 0.02 s: (0.000, 0.010) 0.010, (0.012, 0.010) 0.002, (0.012, 0.025) 0.013,
  // (0.200, 0.205) 0.005. Greedy by smallest difference takes (0.012, 0.010) first, so rgb 0.000 loses
  // its only depth (a maximum matching would pair all three; associate.py does not), and rgb 0.100
  // has no depth within 0.02 s.
  write_lists(dir, {0.000, 0.012, 0.100, 0.200}, {0.010, 0.025, 0.205, 0.500});
  const auto seq = io::RgbdSequence::open(dir);
  ASSERT_EQ(seq.size(), 2u);
  EXPECT_EQ(seq.unmatched_rgb(), 2u);
  EXPECT_DOUBLE_EQ(seq.entry(0).rgb_timestamp, 0.012);
  EXPECT_DOUBLE_EQ(seq.entry(0).depth_timestamp, 0.010);
  EXPECT_DOUBLE_EQ(seq.entry(1).rgb_timestamp, 0.200);
  EXPECT_DOUBLE_EQ(seq.entry(1).depth_timestamp, 0.205);
  EXPECT_EQ(seq.entry(1).depth_path, dir / "depth/0.205.png");
  EXPECT_FALSE(seq.has_groundtruth());
  EXPECT_FALSE(seq.entry(0).T_world_camera.has_value());
  EXPECT_THROW(seq.entry(2), InvalidArgument);
  EXPECT_EQ(seq.depth_scale(), 5000.0);
  EXPECT_EQ(io::RgbdSequence::open(dir, {.max_dt = 0.05}).size(), 3u);
  EXPECT_THROW(io::RgbdSequence::open(dir, {.max_dt = 0.001}), InvalidArgument);
}

TEST(RgbdSequence, CameraChoiceOrder) {
  const auto fr1 = test::scratch_dir("rgbd_dataset_freiburg1_xyz");
  write_lists(fr1, {1.0}, {1.001});
  auto seq = io::RgbdSequence::open(fr1);
  EXPECT_EQ(seq.camera_source(), "folder name (fr1)");
  EXPECT_EQ(seq.camera().fx, PinholeCamera::tum_fr1().fx);
  seq = io::RgbdSequence::open(fr1.string() + "/");  // trailing slash still names the folder
  EXPECT_EQ(seq.camera_source(), "folder name (fr1)");
  seq = io::RgbdSequence::open(fr1, {.camera_preset = "fr3"});
  EXPECT_EQ(seq.camera().fx, PinholeCamera::tum_fr3().fx);
  PinholeCamera mine;
  mine.fx = 600;
  seq = io::RgbdSequence::open(fr1, {.camera = mine, .camera_preset = "fr3"});
  EXPECT_EQ(seq.camera_source(), "settings");
  EXPECT_EQ(seq.camera().fx, 600.0);
  EXPECT_THROW(io::RgbdSequence::open(fr1, {.camera_preset = "fr9"}), InvalidArgument);

  // calib.json beats the folder name; depth_scale from calib.json unless the settings give one.
  write_text(fr1 / "calib.json", R"({"width": 320, "height": 240, "fx": 250.5, "fy": -251, "cx": 160, "cy": 120,
                                     "k1": 0.1, "depth_scale": 1000})");
  seq = io::RgbdSequence::open(fr1);
  EXPECT_EQ(seq.camera_source(), "calib.json");
  EXPECT_EQ(seq.camera().width, 320);
  EXPECT_EQ(seq.camera().fy, -251.0);
  EXPECT_EQ(seq.camera().k1, 0.1);
  EXPECT_EQ(seq.depth_scale(), 1000.0);
  EXPECT_EQ(io::RgbdSequence::open(fr1, {.depth_scale = 5000}).depth_scale(), 5000.0);

  // Open3D's intrinsic JSON (column-major 3x3) is read too.
  const auto other = test::scratch_dir("rgbd_unknown_camera");
  write_lists(other, {1.0}, {1.001});
  EXPECT_EQ(io::RgbdSequence::open(other).camera_source(), "default");
  write_text(other / "calib.json", R"({"width": 640, "height": 480, "intrinsic_matrix": [525, 0, 0, 0, 520, 0, 319.5, 239.5, 1]})");
  seq = io::RgbdSequence::open(other);
  EXPECT_EQ(seq.camera().fy, 520.0);
  EXPECT_EQ(seq.camera().cy, 239.5);

  write_text(other / "calib.json", R"({"width": 640, "height": 480, "fx": "big", "fy": 1, "cx": 1, "cy": 1})");
  try {
    io::RgbdSequence::open(other);
    ADD_FAILURE() << "expected a ParseError";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("calib.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'fx'"), std::string::npos) << e.what();
  }
  write_text(other / "calib.json", "{ not json");
  EXPECT_THROW(io::RgbdSequence::open(other), ParseError);
}

TEST(RgbdSequence, BrokenFolders) {
  const auto dir = test::scratch_dir("rgbd_broken");
  EXPECT_THROW(io::RgbdSequence::open(dir / "nope"), IoError);
  write_text(dir / "rgb.txt", "1.0 rgb/a.png\n");
  try {
    io::RgbdSequence::open(dir);
    ADD_FAILURE() << "expected an IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("depth.txt"), std::string::npos) << e.what();
  }
  EXPECT_THROW(io::RgbdSequence::open(dir / "rgb.txt"), IoError);  // a file, not a folder
  write_text(dir / "depth.txt", "# depth\n1.0 depth/a.png extra\n");
  try {
    io::RgbdSequence::open(dir);
    ADD_FAILURE() << "expected a ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_NE(std::string(e.what()).find("timestamp filename"), std::string::npos) << e.what();
  }
  write_text(dir / "depth.txt", "5.0 depth/a.png\n");
  EXPECT_THROW(io::RgbdSequence::open(dir), InvalidArgument);  // nothing within max_dt
}

TEST(RgbdSequence, WriteTumIndexRoundTrip) {
  const auto dir = test::scratch_dir("rgbd_write_index");
  std::vector<io::TumIndexFrame> frames;
  for (int i = 0; i < 4; ++i) {
    Isometry3d T = Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.1 * i, 0, 0);
    frames.push_back({1305031102.175304 + i / 30.0, 1305031102.175304 + i / 30.0 + 0.004, "rgb/" + std::to_string(i) + ".png",
                      "depth/" + std::to_string(i) + ".png", T});
  }
  io::write_tum_index(dir, frames);
  const auto seq = io::RgbdSequence::open(dir);
  ASSERT_EQ(seq.size(), 4u);
  ASSERT_TRUE(seq.has_groundtruth());
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(seq.entry(i).rgb_timestamp, frames[i].timestamp);
    EXPECT_EQ(seq.entry(i).depth_timestamp, *frames[i].depth_timestamp);
    ASSERT_TRUE(seq.entry(i).T_world_camera);
    EXPECT_NEAR(seq.entry(i).T_world_camera->translation().x(), 0.1 * double(i), 1e-15);
  }
  frames[2].T_world_camera.reset();
  EXPECT_THROW(io::write_tum_index(dir, frames), InvalidArgument);
  frames[2].T_world_camera = Isometry3d::Identity();
  frames[1].rgb_file = "rgb/with space.png";
  EXPECT_THROW(io::write_tum_index(dir, frames), InvalidArgument);
  EXPECT_THROW(io::write_tum_index(dir / "missing", {}), IoError);
}

// ICL-NUIM: with fy = -480 (the dataset's convention) and the ground-truth poses, points of frame A
// re-projected into frame B land on B's measured surface (median depth disagreement < 1.5 cm);
// with the sign of fy flipped they do not. This checks loader, depth scale, camera and pose convention
// together.
TEST(RgbdSequence, IclNuimFramesAgreeUnderGroundTruthPoses) {
  RPK_REQUIRE_SHARED_DATA(src, "icl_nuim_livingroom_5frames");
  const auto dir = make_icl_sequence(src, "icl_nuim_livingroom");
  const auto seq = io::RgbdSequence::open(dir);
  ASSERT_EQ(seq.size(), 5u);
  EXPECT_EQ(seq.camera_source(), "folder name (icl)");
  EXPECT_EQ(seq.camera().fy, -480.0);
  const auto f0 = seq.frame(0);
  EXPECT_EQ(f0.color.width, 640);
  EXPECT_EQ(f0.depth.height, 480);
  ASSERT_TRUE(f0.T_world_camera);
  EXPECT_NEAR(f0.T_world_camera->translation().z(), -2.24935, 1e-12);

  // Frame pairs with large overlap (5 -> 1 and 1 -> 3 of the source numbering). Measured with fy = -480:
  // median 9 mm and 4 mm; with fy = +480: 99 mm and 524 mm.
  for (const auto& [a, b] : {std::pair<std::size_t, std::size_t>{4, 0}, {0, 2}}) {
    std::size_t compared = 0;
    const double good = median_depth_disagreement(seq, a, b, seq.camera(), &compared);
    EXPECT_GT(compared, 4000u);
    EXPECT_LT(good, 0.015) << "median |depth difference| [m] with fy = -480, frames " << a << " -> " << b;
    PinholeCamera flipped = seq.camera();
    flipped.fy = -flipped.fy;
    const double bad = median_depth_disagreement(seq, a, b, flipped);
    EXPECT_GT(bad, 0.05) << "a positive fy should not agree with ICL's poses, frames " << a << " -> " << b;
  }
}

// A real TUM Kinect frame (fr2 camera, depth / 5000): loads, and its depth is in the range of a desk scene.
TEST(RgbdSequence, TumFr2SampleFrameLoads) {
  RPK_REQUIRE_SHARED_DATA(src, "tum_rgbd_samples/slambook2_ch7");
  const auto dir = test::scratch_dir("rgbd_dataset_freiburg2_desk_sample");
  fs::create_directories(dir / "rgb");
  fs::create_directories(dir / "depth");
  fs::create_symlink(src / "1.png", dir / "rgb" / "1.png");
  fs::create_symlink(src / "1_depth.png", dir / "depth" / "1.png");
  io::write_tum_index(dir, {{10.0, 10.01, "rgb/1.png", "depth/1.png", std::nullopt}});
  const auto seq = io::RgbdSequence::open(dir);
  EXPECT_EQ(seq.camera_source(), "folder name (fr2)");
  const auto f = seq.frame(0);
  const PointCloud cloud = back_project(f.depth, seq.camera(), {.depth_scale = seq.depth_scale()});
  ASSERT_GT(cloud.size(), 100000u);  // most of 640x480 has depth
  std::vector<float> z;
  for (std::size_t k = 0; k < cloud.size(); ++k) z.push_back(cloud.positions[k].z());
  std::nth_element(z.begin(), z.begin() + std::ptrdiff_t(z.size() / 2), z.end());
  EXPECT_GT(z[z.size() / 2], 0.5f);
  EXPECT_LT(z[z.size() / 2], 5.0f);
}
