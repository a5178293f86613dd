// End-to-end tests of `rpk recognize train` and `rpk recognize detect`: a flange mesh at a known pose
// in a scanned scene, bad model files and bad inputs.
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include "cli/cli_runner.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/sim/parts.hpp"
#include "rpk/sim/primitives.hpp"
#include "rpk/sim/raycast_scene.hpp"
#include "rpk/sim/structured_light_scanner.hpp"
#include "testing/shared_data.hpp"

namespace rpk {
namespace {

TEST(CliRecognize, TrainDetectFlangeAtKnownPose) {
  const auto dir = test::scratch_dir("cli_recognize");
  const TriangleMesh mesh = sim::make_flange();
  io::write_mesh(dir / "flange.ply", mesh);
  auto t = test::run_rpk({"recognize", "train", (dir / "flange.ply").string(), "-o", (dir / "flange.rpkm").string(), "--viewpoints",
                          "40", "--json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_GT(nlohmann::json::parse(t.out)["pairs"].get<int>(), 100);

  sim::RaycastScene rc;
  sim::SceneObject floor;
  floor.T_scene_model.translation() = Eigen::Vector3d(0, 0, -0.005);
  rc.add(sim::make_box({0.3, 0.3, 0.01}), floor);
  Isometry3d T = Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.03, -0.02, 0.03);
  sim::SceneObject part;
  part.instance_id = 1;
  part.T_scene_model = T;
  rc.add(mesh, part);
  Isometry3d Tc = Isometry3d::Identity();
  Tc.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  Tc.translation() = Eigen::Vector3d(0, 0, 0.45);
  sim::StructuredLightSettings ss;
  ss.camera = PinholeCamera{.width = 320, .height = 240, .fx = 300.0, .fy = 300.0, .cx = 159.5, .cy = 119.5};
  io::write_point_cloud(dir / "scene.ply", sim::scan_structured_light(rc, Tc, ss).cloud);

  auto d = test::run_rpk({"recognize", "detect", "--model", (dir / "flange.rpkm").string(), (dir / "scene.ply").string(), "-o",
                          (dir / "det.json").string(), "--apply-ply", (dir / "colored.ply").string(), "--sensor", "0,0,0.45"});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  std::ifstream f(dir / "det.json");
  const auto j = nlohmann::json::parse(f);
  ASSERT_GE(j["detections"].size(), 1u) << j.dump();
  ASSERT_EQ(j["pick_order"].size(), j["detections"].size());
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = j["detections"][0]["T_scene_model"][r][c].get<double>();
  const auto model = recognition::read_vector_pair_model(dir / "flange.rpkm");
  EXPECT_LT(recognition::adds_error(model.cloud, Isometry3d(M), T), 0.1 * model.diameter);
  EXPECT_TRUE(std::filesystem::exists(dir / "colored.ply"));
}

TEST(CliRecognize, BadInputsGiveClearErrors) {
  const auto dir = test::scratch_dir("cli_recognize_bad");
  io::write_mesh(dir / "plate.stl", sim::make_box({0.1, 0.1, 0.0004}));
  auto p = test::run_rpk({"recognize", "train", (dir / "plate.stl").string(), "-o", (dir / "plate.rpkm").string()});
  EXPECT_EQ(p.exit_code, 1);
  EXPECT_NE(p.err.find("degenerate"), std::string::npos) << p.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "plate.rpkm"));
  {
    std::ofstream f(dir / "junk.rpkm");
    f << "RPKM garbage";
  }
  io::write_point_cloud(dir / "scene.ply", PointCloud({Vector3f(0, 0, 0), Vector3f(1, 0, 0), Vector3f(0, 1, 0)}));
  auto c = test::run_rpk({"recognize", "detect", "--model", (dir / "junk.rpkm").string(), (dir / "scene.ply").string(), "-o",
                          (dir / "det.json").string()});
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.err.find("junk.rpkm"), std::string::npos) << c.err;
  auto u = test::run_rpk({"recognize", "train"});
  EXPECT_EQ(u.exit_code, 2);
}

}  // namespace
}  // namespace rpk
