// End-to-end tests of GRF matching and strategy switching in `rpk recognize` (thesis seed 003, chapter
// 3): `detect --method grf` on an `rpk sim bin` scene of L-brackets against its scene.json ground truth,
// `detect --method auto` choosing GRF for the plate-like bracket and vector pairs for the pipe elbow,
// `eval --method grf|auto`, `strategy` printing the catalogue's dominant-normal rates, and bad inputs.
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include "cli/cli_runner.hpp"
#include "cli/scene_ground_truth.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/sim/mesh_tools.hpp"
#include "rpk/sim/parts.hpp"
#include "testing/shared_data.hpp"

namespace rpk {
namespace {

TEST(CliRecognizeGrf, GrfAndAutoDetectSimulatedLBrackets) {
  const auto dir = test::scratch_dir("cli_recognize_grf");
  auto b = test::run_rpk({"sim", "bin", "-o", (dir / "bin").string(), "--types", "l_bracket", "--parts", "3", "--seed", "2",
                          "--quiet", "--force"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  std::ifstream sf(dir / "bin" / "scene.json");
  const auto scene = nlohmann::json::parse(sf);
  const auto bracket = dir / "bin" / "models" / "l_bracket.ply";
  const PointCloud model_points = sim::sample_surface(io::read_mesh(bracket), 1000, 7);
  io::write_mesh(dir / "pipe_elbow.ply", sim::make_pipe_elbow());
  for (const char* method : {"grf", "auto"}) {
    const auto out = dir / (std::string("det_") + method + ".json");
    std::vector<std::string> args{"recognize", "detect", "--method", method, "--model", bracket.string()};
    if (std::string(method) == "auto") args.insert(args.end(), {"--model", (dir / "pipe_elbow.ply").string()});
    args.insert(args.end(), {(dir / "bin" / "scene.ply").string(), "-o", out.string(), "--json"});
    auto d = test::run_rpk(args);
    ASSERT_EQ(d.exit_code, 0) << d.err;
    std::ifstream f(out);
    const auto j = nlohmann::json::parse(f);
    EXPECT_EQ(j["method"], method);
    ASSERT_GE(j["detections"].size(), 1u) << j.dump();
    EXPECT_EQ(j["detections"][0]["model"], "l_bracket");
    EXPECT_LT(test::best_add(j["detections"][0], scene, model_points), 0.1) << method << ": best detection is not a simulated bracket";
    EXPECT_EQ(j["strategies"][0]["strategy"], "grf");
    if (std::string(method) == "auto") {
      ASSERT_EQ(j["strategies"].size(), 2u);
      EXPECT_EQ(j["strategies"][1]["model"], "pipe_elbow");
      EXPECT_EQ(j["strategies"][1]["strategy"], "vp");  // curved tube: low dominant-normal rate
      EXPECT_LT(j["strategies"][1]["dominant_normal_rate"].get<double>(), j["strategies"][0]["dominant_normal_rate"].get<double>());
    }
  }
}

TEST(CliRecognizeGrf, EvalWithGrfAndAuto) {
  for (const char* method : {"grf", "auto"}) {
    auto e = test::run_rpk({"recognize", "eval", "--scenes", "1", "--first-seed", "2", "--types", "l_bracket", "--parts", "3", "--method", method, "--json"});
    ASSERT_EQ(e.exit_code, 0) << e.err;
    const auto j = nlohmann::json::parse(e.out);
    EXPECT_EQ(j["method"], method);
    EXPECT_GE(j["instances"].get<int>(), 1) << j.dump();
    EXPECT_GE(j["found"].get<int>(), 1) << method << ": " << j.dump();
  }
}

TEST(CliRecognizeGrf, StrategyPrintsCatalogueRates) {
  auto s = test::run_rpk({"recognize", "strategy", "--json"});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto j = nlohmann::json::parse(s.out);
  ASSERT_EQ(j["models"].size(), sim::builtin_part_names().size());
  std::map<std::string, std::string> choice;
  std::map<std::string, bool> also_vp;
  for (const auto& m : j["models"]) {
    EXPECT_GE(m["dominant_normal_rate"].get<double>(), 0.0);
    EXPECT_LE(m["dominant_normal_rate"].get<double>(), 1.0);
    choice[m["model"]] = m["strategy"];
    also_vp[m["model"]] = m["also_vector_pairs"];
  }
  EXPECT_EQ(choice["l_bracket"], "grf");
  EXPECT_EQ(choice["pipe_elbow"], "vp");
  EXPECT_EQ(choice["washer"], "grf");
  EXPECT_TRUE(also_vp["washer"]);  // a solid of revolution: standing on its rim it is matched by vector pairs
  EXPECT_FALSE(also_vp["flange"]);
  auto all = test::run_rpk({"recognize", "strategy", "--threshold", "0", "--json"});
  ASSERT_EQ(all.exit_code, 0) << all.err;
  for (const auto& m : nlohmann::json::parse(all.out)["models"]) EXPECT_EQ(m["strategy"], "grf");
}

TEST(CliRecognizeGrf, BadInputsGiveClearErrors) {
  const auto dir = test::scratch_dir("cli_recognize_grf_bad");
  // A flat plate (zero thickness) as a GRF model.
  TriangleMesh plate;
  plate.vertices = {{0, 0, 0}, {0.05f, 0, 0}, {0.05f, 0.03f, 0}, {0, 0.03f, 0}};
  plate.triangles = {{0, 1, 2}, {0, 2, 3}};
  io::write_mesh(dir / "plate.ply", plate);
  io::write_mesh(dir / "bracket.ply", sim::make_l_bracket());
  auto b = test::run_rpk({"sim", "bin", "-o", (dir / "bin").string(), "--types", "l_bracket", "--parts", "1", "--seed", "1",
                          "--quiet", "--force"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const std::string scene = (dir / "bin" / "scene.ply").string();
  auto flat = test::run_rpk({"recognize", "detect", "--method", "grf", "--model", (dir / "plate.ply").string(), scene, "-o",
                             (dir / "d.json").string()});
  EXPECT_EQ(flat.exit_code, 1);
  EXPECT_NE(flat.err.find("flat"), std::string::npos) << flat.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "d.json"));
  // A .rpkm file is a vector-pair model, not a mesh.
  { std::ofstream(dir / "x.rpkm") << "not a model"; }
  auto rpkm = test::run_rpk({"recognize", "detect", "--method", "grf", "--model", (dir / "x.rpkm").string(), scene, "-o",
                             (dir / "d.json").string()});
  EXPECT_EQ(rpkm.exit_code, 1);
  EXPECT_NE(rpkm.err.find("--method grf trains from a mesh"), std::string::npos) << rpkm.err;
  auto method = test::run_rpk({"recognize", "detect", "--method", "grff", "--model", (dir / "bracket.ply").string(), scene, "-o",
                               (dir / "d.json").string()});
  EXPECT_EQ(method.exit_code, 2);
}

}  // namespace
}  // namespace rpk
