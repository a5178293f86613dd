// Ground-truth tests of the PPF baseline (Drost et al. 2010): the feature and alpha on hand-computed
// cases, the pose of Eq. (2) recovering a known transform exactly, the model hash table, parts at known
// poses in a scanned scene (ADD < 10 % of the diameter, also with hypothesis verification), the Stanford
// bunny scan bun045 against bun.conf, determinism over thread counts, and bad input (too few points, flat
// model, no object, mismatched units).
#include <gtest/gtest.h>
#include "recognition/recognition_scenes.hpp"
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include "rpk/io/range_scan_conf.hpp"
#include "rpk/core/error.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/recognition/ppf_detector.hpp"
#include "rpk/sim/mesh_tools.hpp"
#include "rpk/sim/parts.hpp"
#include "rpk/sim/primitives.hpp"
#include "rpk/sim/raycast_scene.hpp"
#include "rpk/sim/structured_light_scanner.hpp"
#include "testing/shared_data.hpp"

namespace rpk::recognition {
namespace {

constexpr float kPi = float(std::numbers::pi);
using test_scenes::kSensor;
using test_scenes::scan_scene;

Isometry3d make_pose(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

PpfDetectSettings detect_settings(int threads = 0) {
  PpfDetectSettings d;
  d.sensor_position = kSensor.cast<float>();
  d.parallel.num_threads = threads;
  return d;
}

TEST(PpfFeature, HandComputedFeatureAndKey) {
  PpfFeature f;
  ASSERT_TRUE(ppf_feature({0, 0, 0}, {0, 0, 1}, {2, 0, 0}, {1, 0, 0}, f));
  EXPECT_FLOAT_EQ(f.distance, 2.0f);
  EXPECT_NEAR(f.angle_n1_d, kPi / 2, 1e-6);
  EXPECT_NEAR(f.angle_n2_d, 0.0f, 1e-6);
  EXPECT_NEAR(f.angle_n1_n2, kPi / 2, 1e-6);
  PpfFeature g;
  EXPECT_FALSE(ppf_feature({1, 1, 1}, {0, 0, 1}, {1, 1, 1}, {0, 1, 0}, g));  // coincident points

  // Diameter 10, tau_d 0.05: distance step 0.5, 21 distance bins; 30 angle bins: 12 deg, 15 per [0, pi].
  const PpfQuantization q = make_ppf_quantization(10.0, 0.05, 30);
  EXPECT_FLOAT_EQ(q.distance_step, 0.5f);
  EXPECT_EQ(q.distance_bins, 21);
  EXPECT_EQ(q.angle_bins_half, 15);
  EXPECT_EQ(q.key_count(), 21u * 15u * 15u * 15u);
  std::uint32_t key = 0;
  ASSERT_TRUE(q.key(f, key));
  // distance bin 4, angles: pi/2 -> bin 7 (7.5 rounds down), 0 -> 0, pi/2 -> 7.
  EXPECT_EQ(key, ((4u * 15u + 7u) * 15u + 0u) * 15u + 7u);
  PpfFeature far = f;
  far.distance = 10.6f;
  EXPECT_FALSE(q.key(far, key));
  EXPECT_THROW(make_ppf_quantization(0.0, 0.05, 30), InvalidArgument);
  EXPECT_THROW(make_ppf_quantization(1.0, 0.05, 2), InvalidArgument);
}

TEST(PpfFeature, LocalFrameAndAlpha) {
  const Vector3f p(1, 2, 3), n = Vector3f(0.2f, -0.5f, 0.8f).normalized();
  const Isometry3d Tg = ppf_local_frame(p, n);
  EXPECT_LT((Tg * p.cast<double>()).norm(), 1e-6);
  EXPECT_LT((Tg.linear() * n.cast<double>() - Eigen::Vector3d::UnitX()).norm(), 1e-6);
  // Antiparallel normal (-x) is the special case of the two-vector rotation.
  const Isometry3d Tm = ppf_local_frame(p, -Vector3f::UnitX());
  EXPECT_LT((Tm.linear() * Eigen::Vector3d(-1, 0, 0) - Eigen::Vector3d::UnitX()).norm(), 1e-6);
  // alpha brings the second point into the half-plane y > 0, z = 0.
  const Vector3f p2(0.3f, 1.7f, 2.2f);
  const float a = ppf_alpha(Tg.linear().cast<float>(), Tg.translation().cast<float>(), p2);
  const Eigen::Vector3d q = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()) * (Tg * p2.cast<double>());
  EXPECT_NEAR(q.z(), 0.0, 1e-5);
  EXPECT_GT(q.y(), 0.0);
}

TEST(PpfFeature, PoseFromAlphaRecoversKnownTransform) {
  // Eq. (2): a model pair and the same pair moved by T give T = T_s_g^-1 R_x(alpha_m - alpha_s) T_m_g.
  const Isometry3d T = make_pose(2.1, {0.3, -1, 0.4}, {0.5, -0.2, 1.5});
  const Vector3f m1(0.1f, 0.0f, 0.2f), n1 = Vector3f(0.3f, 0.9f, -0.1f).normalized(), m2(-0.2f, 0.4f, 0.1f);
  const Vector3f s1 = (T * m1.cast<double>()).cast<float>(), s2 = (T * m2.cast<double>()).cast<float>();
  const Vector3f ns1 = (T.linear() * n1.cast<double>()).cast<float>();
  const Isometry3d Tm = ppf_local_frame(m1, n1), Ts = ppf_local_frame(s1, ns1);
  const float am = ppf_alpha(Tm.linear().cast<float>(), Tm.translation().cast<float>(), m2);
  const float as = ppf_alpha(Ts.linear().cast<float>(), Ts.translation().cast<float>(), s2);
  const Isometry3d T_est = Ts.inverse() * Isometry3d(Eigen::AngleAxisd(double(am - as), Eigen::Vector3d::UnitX())) * Tm;
  EXPECT_LT((T_est.matrix() - T.matrix()).norm(), 1e-5);
}

TEST(PpfTraining, HashTableHoldsEveryOrderedPair) {
  const PpfModel m = train_ppf_model(sim::make_l_bracket(), "l_bracket");
  ASSERT_GT(m.cloud.size(), 50u);
  ASSERT_TRUE(m.cloud.has_normals());
  const std::size_t n = m.cloud.size();
  EXPECT_EQ(m.pairs(), n * (n - 1));  // every pair distance is within the diameter
  EXPECT_NEAR(m.diameter, std::sqrt(0.06 * 0.06 + 0.045 * 0.045 + 0.03 * 0.03), 0.004);
  // Look up one pair's feature: its first point is in the bucket with the stored alpha.
  PpfFeature f;
  ASSERT_TRUE(ppf_feature(m.cloud.positions[3], m.cloud.normals[3], m.cloud.positions[7], m.cloud.normals[7], f));
  std::uint32_t key;
  ASSERT_TRUE(m.quantization.key(f, key));
  const Isometry3d Tg = ppf_local_frame(m.cloud.positions[3], m.cloud.normals[3]);
  const float alpha = ppf_alpha(Tg.linear().cast<float>(), Tg.translation().cast<float>(), m.cloud.positions[7]);
  bool found = false;
  for (std::uint32_t k = m.offsets[key]; k < m.offsets[key + 1]; ++k)
    found |= m.entries[k].point == 3u && std::abs(m.entries[k].alpha - alpha) < 1e-6f;
  EXPECT_TRUE(found);
  // The cloud version gives the same kind of model (normals estimated, oriented outward).
  PointCloud pts = sim::sample_surface(sim::make_l_bracket(), 3000, 2);
  pts.normals.clear();
  pts.labels.clear();
  const PpfModel mc = train_ppf_model(pts, "l_bracket_cloud");
  EXPECT_GT(mc.cloud.size(), 50u);
  // Estimated normals agree in sign with the mesh's outward normals at the nearest mesh-model point.
  int agree = 0;
  for (std::size_t i = 0; i < mc.cloud.size(); ++i) {
    std::size_t best = 0;
    for (std::size_t j = 1; j < m.cloud.size(); ++j)
      if ((m.cloud.positions[j] - mc.cloud.positions[i]).squaredNorm() < (m.cloud.positions[best] - mc.cloud.positions[i]).squaredNorm())
        best = j;
    agree += mc.cloud.normals[i].dot(m.cloud.normals[best]) > 0.0f;
  }
  EXPECT_GT(agree, int(0.9 * double(mc.cloud.size())));
}

void expect_found(const std::string& name, const TriangleMesh& mesh, const Isometry3d& T) {
  const PpfModel model = train_ppf_model(mesh, name);
  const PointCloud scene = scan_scene(&mesh, T);
  ASSERT_GT(scene.size(), 1000u);
  const DetectResult r = detect_ppf(scene, {model}, detect_settings());
  ASSERT_FALSE(r.detections.empty()) << name << ": " << r.message;
  const Detection& best = r.detections.front();
  const double err = add_error(model.cloud, best.T_scene_model, T);
  EXPECT_LT(err, 0.1 * model.diameter) << name << ": ADD " << err << ", diameter " << model.diameter;
  EXPECT_GT(r.plane_points_removed, 0u);
  EXPECT_EQ(r.pick_order.size(), r.detections.size());
}

TEST(PpfDetection, LBracketAtKnownPose) {
  expect_found("l_bracket", sim::make_l_bracket(), make_pose(0.8, {0.2, 0.4, 1}, {0.03, -0.02, 0.025}));
}

TEST(PpfDetection, PipeElbowAtKnownPose) {
  expect_found("pipe_elbow", sim::make_pipe_elbow(), make_pose(-1.1, {1, 0.3, 0.2}, {-0.02, 0.01, 0.03}));
}

TEST(PpfDetection, HypothesisVerificationKeepsTheCorrectPose) {
  const TriangleMesh mesh = sim::make_l_bracket();
  const Isometry3d T = make_pose(0.8, {0.2, 0.4, 1}, {0.03, -0.02, 0.025});
  const PpfModel model = train_ppf_model(mesh, "l_bracket");
  PpfDetectSettings s = detect_settings();
  s.verify_hypotheses = true;
  const DetectResult r = detect_ppf(scan_scene(&mesh, T), {model}, s);
  ASSERT_FALSE(r.detections.empty()) << r.message;
  EXPECT_GT(r.candidates_verified, 0u);
  EXPECT_LT(add_error(model.cloud, r.detections.front().T_scene_model, T), 0.1 * model.diameter);
  EXPECT_GT(r.detections.front().explained_pixels, 0);
}

TEST(PpfDetection, SameResultForAnyThreadCount) {
  const TriangleMesh mesh = sim::make_l_bracket();
  const PpfModel model = train_ppf_model(mesh, "l_bracket");
  const PointCloud scene = scan_scene(&mesh, make_pose(0.8, {0.2, 0.4, 1}, {0.03, -0.02, 0.025}));
  const DetectResult a = detect_ppf(scene, {model}, detect_settings(1));
  const DetectResult b = detect_ppf(scene, {model}, detect_settings(2));
  ASSERT_EQ(a.detections.size(), b.detections.size());
  EXPECT_EQ(a.matches, b.matches);
  for (std::size_t i = 0; i < a.detections.size(); ++i) {
    EXPECT_EQ(a.detections[i].support, b.detections[i].support);
    EXPECT_LT((a.detections[i].T_scene_model.matrix() - b.detections[i].T_scene_model.matrix()).norm(), 1e-9);
  }
}

// `.rpkp` round trip: the read model is field-for-field the written one and gives the same detections; a
// truncated file, another version, a wrong magic and an inconsistent hash table give errors naming the file.
TEST(PpfModelFile, RoundTripGivesIdenticalDetections) {
  const TriangleMesh mesh = sim::make_l_bracket();
  const PpfModel model = train_ppf_model(mesh, "l_bracket");
  const auto dir = test::scratch_dir("ppf_model_file");
  write_ppf_model(dir / "bracket.rpkp", model);
  const PpfModel back = read_ppf_model(dir / "bracket.rpkp");
  EXPECT_EQ(back.name, "l_bracket");
  EXPECT_EQ(back.diameter, model.diameter);
  EXPECT_EQ(back.angle_bins, model.angle_bins);
  EXPECT_EQ(back.quantization.key_count(), model.quantization.key_count());
  ASSERT_EQ(back.cloud.size(), model.cloud.size());
  EXPECT_EQ(back.cloud.normals.back(), model.cloud.normals.back());
  ASSERT_EQ(back.entries.size(), model.entries.size());
  EXPECT_EQ(back.offsets, model.offsets);
  const Isometry3d T = make_pose(0.8, {0.2, 0.4, 1}, {0.03, -0.02, 0.025});
  const PointCloud scene = scan_scene(&mesh, T);
  const DetectResult a = detect_ppf(scene, {model}, detect_settings(2));
  const DetectResult b = detect_ppf(scene, {back}, detect_settings(2));
  ASSERT_FALSE(a.detections.empty()) << a.message;
  EXPECT_LT(add_error(model.cloud, a.detections.front().T_scene_model, T), 0.1 * model.diameter);
  ASSERT_EQ(a.detections.size(), b.detections.size());
  EXPECT_EQ(a.matches, b.matches);
  for (std::size_t i = 0; i < a.detections.size(); ++i) {
    EXPECT_EQ(a.detections[i].support, b.detections[i].support);
    EXPECT_TRUE(a.detections[i].T_scene_model.matrix() == b.detections[i].T_scene_model.matrix()) << i;
  }
}

TEST(PpfModelFile, TruncatedWrongVersionAndWrongMagicAreNamed) {
  const PpfModel model = train_ppf_model(sim::make_hex_nut(), "hex_nut");
  const auto dir = test::scratch_dir("ppf_model_file_bad");
  write_ppf_model(dir / "nut.rpkp", model);
  std::string bytes;
  {
    std::ifstream f(dir / "nut.rpkp", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  auto write = [&](const std::string& name, const std::string& data) {
    std::ofstream f(dir / name, std::ios::binary);
    f << data;
    return dir / name;
  };
  auto message_of = [](const std::filesystem::path& p) -> std::string {
    try {
      read_ppf_model(p);
    } catch (const ParseError& e) {
      return e.what();
    }
    return "no ParseError";
  };
  std::string v7 = bytes;
  v7[4] = 7;
  const std::string version = message_of(write("v7.rpkp", v7));
  EXPECT_NE(version.find("version 7"), std::string::npos) << version;
  EXPECT_NE(version.find("v7.rpkp"), std::string::npos) << version;
  const std::string truncated = message_of(write("trunc.rpkp", bytes.substr(0, bytes.size() - 13)));
  EXPECT_NE(truncated.find("truncated"), std::string::npos) << truncated;
  EXPECT_NE(truncated.find("trunc.rpkp"), std::string::npos) << truncated;
  const std::string magic = message_of(write("magic.rpkp", "RPKM" + bytes.substr(4)));
  EXPECT_NE(magic.find("RPKP"), std::string::npos) << magic;
  // A hash entry pointing past the model points (first entry's point index, just after the entry count).
  const std::size_t entries_at = bytes.size() - 4 - model.entries.size() * 8;
  std::string bad = bytes;
  const std::uint32_t huge = 0xffffff00u;
  std::memcpy(bad.data() + entries_at, &huge, 4);
  const std::string corrupt = message_of(write("corrupt.rpkp", bad));
  EXPECT_NE(corrupt.find("corrupt"), std::string::npos) << corrupt;
  EXPECT_THROW(read_ppf_model(dir / "missing.rpkp"), IoError);
  EXPECT_EQ(read_ppf_model(dir / "nut.rpkp").entries.size(), model.entries.size());
}

// Stanford bunny scan bun045: the scan frame is the sensor's (scanner on +z); bun.conf maps scan points to
// the model frame as p_model = R(q)^T p + t (SOURCE.md), so T_scan_model is its inverse.
TEST(PpfDetection, StanfordBunnyScanAgainstBunConf) {
  RPK_REQUIRE_SHARED_DATA(dir, "stanford_bunny_scans");
  const PpfModel model = train_ppf_model(io::read_mesh(dir / "reconstruction/bun_zipper_res2.ply"), "bunny");
  const Isometry3d T_model_scan = io::range_scan_pose(dir / "data/bun.conf", "bun045.ply");
  const PointCloud scan = io::read_point_cloud(dir / "data/bun045.ply");
  PpfDetectSettings s;
  s.sensor_position = Vector3f(0, 0, 1);
  const DetectResult r = detect_ppf(scan, {model}, s);
  ASSERT_FALSE(r.detections.empty()) << r.message;
  const double err = add_error(model.cloud, r.detections.front().T_scene_model, T_model_scan.inverse());
  EXPECT_LT(err, 0.1 * model.diameter) << "ADD " << err << ", diameter " << model.diameter;
}

TEST(PpfBadInput, TooFewPointsFlatModelNoObjectUnits) {
  PointCloud few;
  for (int i = 0; i < 10; ++i) few.positions.emplace_back(0.01f * float(i), 0.02f * float(i % 3), 0.005f * float(i % 4));
  try {
    train_ppf_model(few, "few");
    FAIL() << "too few points accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("too few points"), std::string::npos) << e.what();
  }
  try {
    train_ppf_model(sim::make_box({0.1, 0.08, 0.0002}), "plate");
    FAIL() << "flat plate accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("degenerate"), std::string::npos) << e.what();
  }
  EXPECT_THROW(train_ppf_model(TriangleMesh{}, "empty"), InvalidArgument);

  const PpfModel model = train_ppf_model(sim::make_l_bracket(), "l_bracket");
  // Floor only: nothing near the model survives floor removal; no detections, a message, no error.
  const PointCloud floor = scan_scene(nullptr, Isometry3d::Identity());
  const DetectResult r = detect_ppf(floor, {model}, detect_settings());
  EXPECT_TRUE(r.detections.empty());
  EXPECT_NE(r.message.find("no detections"), std::string::npos) << r.message;
  // Scene in mm, model in m.
  PointCloud mm = floor;
  for (auto& p : mm.positions) p *= 1000.0f;
  try {
    detect_ppf(mm, {model}, detect_settings());
    FAIL() << "unit mismatch not detected";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("units"), std::string::npos) << e.what();
  }
  EXPECT_THROW(detect_ppf(PointCloud{}, {model}, detect_settings()), InvalidArgument);
  EXPECT_THROW(detect_ppf(floor, {}, detect_settings()), InvalidArgument);
  EXPECT_THROW(detect_ppf(floor, {PpfModel{}}, detect_settings()), InvalidArgument);
}

}  // namespace
}  // namespace rpk::recognition
