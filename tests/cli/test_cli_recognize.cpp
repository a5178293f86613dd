// End-to-end tests of `rpk recognize train`, `detect` and `eval`: a flange mesh at a known pose in a
// scanned scene, PPF (--method ppf) on an `rpk sim bin` scene against its ground truth, bad model files,
// wrong model kinds for the method, and bad inputs.
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include "cli/cli_runner.hpp"
#include "cli/scene_ground_truth.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/sim/parts.hpp"
#include "rpk/sim/primitives.hpp"
#include "rpk/sim/mesh_tools.hpp"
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
  EXPECT_DOUBLE_EQ(j["verification_weight"].get<double>(), recognition::DetectSettings{}.verification_weight);

  // Detection JSON of the same scene with one more option (name value), written to det_<tag>.json.
  auto detect_with = [&](const std::string& option, const std::string& value, const std::string& tag) {
    auto run = test::run_rpk({"recognize", "detect", "--model", (dir / "flange.rpkm").string(), (dir / "scene.ply").string(), "-o",
                              (dir / ("det_" + tag + ".json")).string(), "--sensor", "0,0,0.45", option, value});
    EXPECT_EQ(run.exit_code, 0) << run.err;
    std::ifstream in(dir / ("det_" + tag + ".json"));
    return nlohmann::json::parse(in);
  };

  // --verification-weight reaches the verifier: at w = 1 scene consistency is worth nothing, so no
  // hypothesis lowers the cost and none is accepted; outside [0, 1] it is refused.
  const auto j1 = detect_with("--verification-weight", "1", "w1");
  EXPECT_EQ(j1["detections"].size(), 0u) << j1.dump();
  EXPECT_DOUBLE_EQ(j1["verification_weight"].get<double>(), 1.0);
  auto bad = test::run_rpk({"recognize", "detect", "--model", (dir / "flange.rpkm").string(), (dir / "scene.ply").string(), "-o",
                            (dir / "det_bad.json").string(), "--verification-weight", "1.5"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--verification-weight"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "det_bad.json"));

  // --min-reported-visibility reaches selection: the flange shows about 0.3 of itself from above, so a
  // floor of 0.9 leaves nothing; the detections carry the estimate and the JSON the floor used.
  EXPECT_DOUBLE_EQ(j["min_reported_visibility"].get<double>(), recognition::DetectSettings{}.min_reported_visibility);
  const double shown = j["detections"][0]["visibility"].get<double>();
  EXPECT_GT(shown, 0.15);
  EXPECT_LT(shown, 0.6);
  const auto j9 = detect_with("--min-reported-visibility", "0.9", "v9");
  EXPECT_EQ(j9["detections"].size(), 0u) << j9.dump();
  EXPECT_DOUBLE_EQ(j9["min_reported_visibility"].get<double>(), 0.9);
}

// `rpk recognize eval -o` writes the summary plus per-instance records (visibility, found, error) that
// bench/recognition/plot_occlusion.py turns into recognition rate against occlusion.
TEST(CliRecognize, EvalWritesPerInstanceRecords) {
  const auto dir = test::scratch_dir("cli_recognize_eval");
  auto e = test::run_rpk({"recognize", "eval", "--scenes", "1", "--types", "flange", "--parts", "2", "-o",
                          (dir / "eval.json").string(), "--json"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  std::ifstream f(dir / "eval.json");
  const auto j = nlohmann::json::parse(f);
  ASSERT_EQ(j["instance_records"].size(), 2u) << j.dump();
  int found = 0;
  for (const auto& r : j["instance_records"]) {
    EXPECT_EQ(r["type"], "flange");
    EXPECT_GT(r["visibility"].get<double>(), 0.0);
    found += r["found"].get<bool>();
  }
  EXPECT_EQ(found, j["found"].get<int>());  // both flanges are well visible in this bin
  EXPECT_EQ(j["instances"].get<int>(), j["found"].get<int>()) << j.dump();
  EXPECT_EQ(j["detections"].get<int>(), j["correct_detections"].get<int>()) << j.dump();
  EXPECT_EQ(nlohmann::json::parse(e.out)["recall"], j["recall"]);
}

// --method ppf trains the PPF model from the bin's model mesh at detect time; the best detection is one of
// the simulated L-brackets within ADD < 10 % D, with or without hypothesis verification.
TEST(CliRecognize, PpfDetectFindsSimulatedBinPart) {
  const auto dir = test::scratch_dir("cli_recognize_ppf");
  auto b = test::run_rpk({"sim", "bin", "-o", (dir / "bin").string(), "--types", "l_bracket", "--parts", "3", "--seed", "1",
                          "--quiet", "--force"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  std::ifstream sf(dir / "bin" / "scene.json");
  const auto scene = nlohmann::json::parse(sf);
  const PointCloud model_points = sim::sample_surface(io::read_mesh(dir / "bin" / "models" / "l_bracket.ply"), 1000, 7);
  for (const char* verification : {"--no-verification", "--verify"}) {
    const auto out = dir / (std::string("det") + verification + ".json");
    auto d = test::run_rpk({"recognize", "detect", "--method", "ppf", "--model", (dir / "bin" / "models" / "l_bracket.ply").string(),
                            (dir / "bin" / "scene.ply").string(), "-o", out.string(), verification, "--json"});
    ASSERT_EQ(d.exit_code, 0) << d.err;
    std::ifstream f(out);
    const auto j = nlohmann::json::parse(f);
    EXPECT_EQ(j["method"], "ppf");
    EXPECT_EQ(j["verification"].get<bool>(), std::string(verification) == "--verify");
    ASSERT_GE(j["detections"].size(), 1u) << j.dump();
    EXPECT_EQ(j["detections"][0]["model"], "l_bracket");
    EXPECT_LT(test::best_add(j["detections"][0], scene, model_points), 0.1) << verification << " " << j["detections"][0].dump();
    EXPECT_LT(j["train_seconds"].get<double>(), 5.0);
  }
}

// `rpk recognize train --method ppf` writes a .rpkp; detect reads it and finds the same part as when it
// trains from the mesh at detect time (same poses, no training time); a .rpkp with --method vp, and a
// truncated .rpkp, give one-line errors naming the file.
TEST(CliRecognize, PpfModelFileTrainThenDetect) {
  const auto dir = test::scratch_dir("cli_recognize_rpkp");
  auto b = test::run_rpk({"sim", "bin", "-o", (dir / "bin").string(), "--types", "l_bracket", "--parts", "3", "--seed", "1",
                          "--quiet", "--force"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto mesh = dir / "bin" / "models" / "l_bracket.ply";
  const auto model = dir / "l_bracket.rpkp";
  auto t = test::run_rpk({"recognize", "train", "--method", "ppf", mesh.string(), "-o", model.string(), "--json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const auto tj = nlohmann::json::parse(t.out);
  EXPECT_EQ(tj["method"], "ppf");
  EXPECT_GT(tj["pairs"].get<int>(), 1000);
  std::ifstream sf(dir / "bin" / "scene.json");
  const auto scene = nlohmann::json::parse(sf);
  const PointCloud model_points = sim::sample_surface(io::read_mesh(mesh), 1000, 7);
  auto from_file = test::run_rpk({"recognize", "detect", "--method", "ppf", "--model", model.string(),
                                  (dir / "bin" / "scene.ply").string(), "-o", (dir / "det_file.json").string(), "--json"});
  ASSERT_EQ(from_file.exit_code, 0) << from_file.err;
  auto from_mesh = test::run_rpk({"recognize", "detect", "--method", "ppf", "--model", mesh.string(),
                                  (dir / "bin" / "scene.ply").string(), "-o", (dir / "det_mesh.json").string(), "--json"});
  ASSERT_EQ(from_mesh.exit_code, 0) << from_mesh.err;
  const auto jf = nlohmann::json::parse(from_file.out), jm = nlohmann::json::parse(from_mesh.out);
  ASSERT_GE(jf["detections"].size(), 1u) << jf.dump();
  EXPECT_EQ(jf["detections"][0]["model"], "l_bracket");
  EXPECT_LT(test::best_add(jf["detections"][0], scene, model_points), 0.1) << jf["detections"][0].dump();
  EXPECT_EQ(jf["detections"], jm["detections"]);
  EXPECT_EQ(jf["train_seconds"].get<double>(), 0.0);

  auto vp = test::run_rpk({"recognize", "detect", "--model", model.string(), (dir / "bin" / "scene.ply").string(), "-o",
                           (dir / "x.json").string()});
  EXPECT_EQ(vp.exit_code, 1);
  EXPECT_NE(vp.err.find("--method ppf"), std::string::npos) << vp.err;
  std::string bytes;
  {
    std::ifstream f(model, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  {
    std::ofstream f(dir / "cut.rpkp", std::ios::binary);
    f << bytes.substr(0, bytes.size() / 3);
  }
  auto cut = test::run_rpk({"recognize", "detect", "--method", "ppf", "--model", (dir / "cut.rpkp").string(),
                            (dir / "bin" / "scene.ply").string(), "-o", (dir / "y.json").string()});
  EXPECT_EQ(cut.exit_code, 1);
  EXPECT_NE(cut.err.find("cut.rpkp"), std::string::npos) << cut.err;
  EXPECT_NE(cut.err.find("truncated"), std::string::npos) << cut.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "y.json"));
}

// A .rpkm with --method ppf and a mesh with --method vp are refused with a message saying what to do;
// --verify and --no-verification exclude each other; an unknown method is a usage error.
TEST(CliRecognize, ModelKindMustMatchTheMethod) {
  const auto dir = test::scratch_dir("cli_recognize_method");
  io::write_mesh(dir / "flange.ply", sim::make_flange());
  io::write_point_cloud(dir / "scene.ply", PointCloud({Vector3f(0, 0, 0), Vector3f(0.1f, 0, 0), Vector3f(0, 0.1f, 0)}));
  {
    std::ofstream f(dir / "part.rpkm");
    f << "RPKM";
  }
  auto p = test::run_rpk({"recognize", "detect", "--method", "ppf", "--model", (dir / "part.rpkm").string(),
                          (dir / "scene.ply").string(), "-o", (dir / "det.json").string()});
  EXPECT_EQ(p.exit_code, 1);
  EXPECT_NE(p.err.find("part.rpkm"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("--method ppf reads a .rpkp"), std::string::npos) << p.err;
  auto v = test::run_rpk({"recognize", "detect", "--model", (dir / "flange.ply").string(), (dir / "scene.ply").string(), "-o",
                          (dir / "det.json").string()});
  EXPECT_EQ(v.exit_code, 1);
  EXPECT_NE(v.err.find("rpk recognize train"), std::string::npos) << v.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "det.json"));
  auto both = test::run_rpk({"recognize", "detect", "--method", "ppf", "--verify", "--no-verification", "--model",
                             (dir / "flange.ply").string(), (dir / "scene.ply").string(), "-o", (dir / "det.json").string()});
  EXPECT_EQ(both.exit_code, 2);
  auto unknown = test::run_rpk({"recognize", "eval", "--method", "icp", "--scenes", "1"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("icp"), std::string::npos) << unknown.err;
}

// eval --method ppf plugs detect_ppf in through the BinDetector callback (models trained once per type).
TEST(CliRecognize, EvalWithPpf) {
  auto e = test::run_rpk({"recognize", "eval", "--method", "ppf", "--scenes", "1", "--types", "flange", "--parts", "2", "--json"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["method"], "ppf");
  EXPECT_FALSE(j["verification"].get<bool>());
  EXPECT_EQ(j["instances"].get<int>(), 2) << j.dump();
  // One of the two flat-lying flanges is found and nothing wrong is reported (the other one's top face
  // is taken for bin structure together with its neighbour: see docs/recognition.md, PPF baseline).
  EXPECT_GE(j["found"].get<int>(), 1) << j.dump();
  EXPECT_GE(j["detections"].get<int>(), 1) << j.dump();
  EXPECT_EQ(j["correct_detections"].get<int>(), j["detections"].get<int>()) << j.dump();
  EXPECT_GT(j["train_seconds"].get<double>(), 0.0);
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
