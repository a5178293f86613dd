// Ground-truth tests of vector-pair detection: a part at a known pose in a scanned scene, a small
// simulated bin, and bad inputs (no object, mismatched units).
#include <gtest/gtest.h>
#include "rpk/core/error.hpp"
#include "rpk/recognition/bin_evaluation.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/search/kd_tree.hpp"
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

TEST(VectorPairDetection, SinglePartAtKnownPoseWithinAdd) {
  const TriangleMesh mesh = sim::make_l_bracket();
  const auto model = train_vector_pair_model(mesh, "l_bracket", fast_train());
  Isometry3d T = Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.03, -0.02, 0.02);
  const PointCloud scene = scan_scene(&mesh, T);
  ASSERT_GT(scene.size(), 1000u);
  {
    PointCloud c = scene; NormalSettings ns; ns.k = 15; ns.viewpoint = kSensor.cast<float>(); estimate_normals(c, ns);
    std::vector<float> cv = c.curvatures; std::sort(cv.begin(), cv.end());
    std::printf("n %zu curv q50 %g q90 %g q99 %g max %g\n", cv.size(), cv[cv.size()/2], cv[cv.size()*9/10], cv[cv.size()*99/100], cv.back());
    int onpart = 0; for (auto l : scene.labels) onpart += l == 1; std::printf("on part %d\n", onpart);
    std::vector<float> pc; for (std::size_t i = 0; i < c.size(); ++i) if (c.labels[i] == 1) pc.push_back(c.curvatures[i]);
    std::sort(pc.begin(), pc.end()); std::printf("part curv q50 %g q90 %g max %g\n", pc[pc.size()/2], pc[pc.size()*9/10], pc.back());
    Eigen::Vector3f mn = Eigen::Vector3f::Constant(1e9), mx = -mn; for (std::size_t i = 0; i < c.size(); ++i) if (c.labels[i] == 1) { mn = mn.cwiseMin(c.positions[i]); mx = mx.cwiseMax(c.positions[i]); }
    std::printf("part bbox %g %g %g - %g %g %g\n", mn.x(), mn.y(), mn.z(), mx.x(), mx.y(), mx.z());
  }
  {
    std::vector<std::size_t> idx; for (std::size_t i = 0; i < scene.size(); ++i) if (scene.labels[i] == 1) idx.push_back(i);
    PointCloud part = select(scene, idx);
    { PointCloud c = part; c.normals.clear(); NormalSettings ns; ns.k = 15; ns.viewpoint = kSensor.cast<float>(); estimate_normals(c, ns);
      const KdTree tr = build_kd_tree(c); int near = 0, same = 0, near_gt = 0, same_gt = 0;
      for (const auto& vp : model.pairs) {
        std::array<Vector3f, 3> pp, nn, ng; bool ok = true;
        for (int k = 0; k < 3; ++k) { const Vector3f q = (T * vp.points[k].cast<double>()).cast<float>(); Neighbor nb; tr.nearest(q, nb);
          if (nb.squared_distance > 4e-6f) { ok = false; }
 pp[k] = c.positions[nb.index]; nn[k] = c.normals[nb.index]; ng[k] = part.normals[nb.index]; }
        if (!ok) { continue; }
 ++near; std::uint32_t k1, k2; vector_pair_key(pp, nn, model.angle_step, k1); same += k1 == vp.key;
        vector_pair_key(pp, ng, model.angle_step, k2); same_gt += k2 == vp.key; ++near_gt;
        if (near < 4) { std::array<float,3> a, b; vector_pair_key(pp, nn, model.angle_step, k1, &a); std::array<Vector3f,3> mn; for (int k=0;k<3;++k) mn[k]=(T.linear().cast<float>()*vp.normals[k]); vector_pair_key(pp, mn, model.angle_step, k2, &b);
          std::printf("angles scene %g %g %g model %g %g %g\n", a[0], a[1], a[2], b[0], b[1], b[2]); }
      }
      { PointCloud mc = transformed(model.cloud, T); const KdTree mt = build_kd_tree(mc); int close = 0; double nd = 0;
        for (std::size_t i = 0; i < part.size(); ++i) { Neighbor nb; mt.nearest(part.positions[i], nb); if (nb.squared_distance < 2.25e-6f) { ++close; nd += part.normals[i].dot(mc.normals[nb.index]); } }
        std::printf("DEBUG scan points near posed model %d of %zu, mean normal dot %g\n", close, part.size(), nd / std::max(1, close)); }
      std::printf("DEBUG enumerated %zu pairs", model.enumerated_pairs); std::printf(" %zu near %d samekey %d samekey_truenormals %d\n", model.pairs.size(), near, same, same_gt);
    }
    const auto r2 = detect_vector_pairs(part, {model}, detect_settings());
    for (const auto& d : r2.detections)
      std::printf("PARTONLY det score %.3f support %d votes %d add %.4f\n", d.score, d.support, d.votes, add_error(model.cloud, d.T_scene_model, T));
    std::printf("PARTONLY refs %zu triplets %zu matches %zu scene %zu\n", r2.reference_points, r2.triplets, r2.matches, r2.scene_points);
  }
  const auto r = detect_vector_pairs(scene, {model}, detect_settings());
  ASSERT_FALSE(r.detections.empty()) << r.message;
  for (const auto& d : r.detections)
    std::printf("det score %.3f support %d votes %d add %.4f\n", d.score, d.support, d.votes, add_error(model.cloud, d.T_scene_model, T));
  std::printf("refs %zu matches %zu scene %zu\n", r.reference_points, r.matches, r.scene_points);
  const double add = add_error(model.cloud, r.detections.front().T_scene_model, T);
  EXPECT_LT(add, 0.1 * model.diameter) << "ADD " << add << " m, diameter " << model.diameter;
  EXPECT_GT(r.detections.front().score, 0.5);
  ASSERT_EQ(r.pick_order.size(), r.detections.size());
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

TEST(VectorPairDetection, SmallBinFindsMostVisibleInstances) {
  BinEvaluationSettings s;
  s.scenes = 1;
  s.part_types = {"l_bracket", "hex_nut", "flange"};
  s.part_count = 4;
  s.first_seed = 3;
  s.train = fast_train();
  const auto r = evaluate_on_bins(s);
  ASSERT_GT(r.instances, 0);
  EXPECT_GT(r.recall(), 0.5) << r.per_scene.front();
  EXPECT_GT(r.precision(), 0.5) << r.per_scene.front();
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
namespace rpk::recognition {
TEST(VectorPairDebug, PerfectScene) {
  const TriangleMesh mesh = sim::make_l_bracket();
  VectorPairTrainSettings ts; ts.surface_samples = 3000; ts.viewpoints = 40;
  const auto model = train_vector_pair_model(mesh, "l_bracket", ts);
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.03, -0.02, 0.02);
  PointCloud scene = transformed(model.cloud, T);
  scene.normals.clear();
  DetectSettings d; d.sensor_position = Vector3f(0, 0, 0.45); d.scene_voxel = 0.02;
  const auto r = detect_vector_pairs(scene, {model}, d);
  for (const auto& x : r.detections)
    std::printf("det score %.3f support %d votes %d add %.4f\n", x.score, x.support, x.votes, add_error(model.cloud, x.T_scene_model, T));
  std::printf("refs %zu matches %zu scene %zu pairs %zu\n", r.reference_points, r.matches, r.scene_points, model.pairs.size());
}
}
