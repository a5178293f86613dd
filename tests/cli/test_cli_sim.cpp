// End-to-end tests of `rpk sim bin|room|floor`: output layout, labels and poses that read back
// through rpk::io, refusal to overwrite, no partial output on failure, and same seed -> same bytes.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "rpk/io/carmen.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/io/rgbd_sequence.hpp"
#include "rpk/sim/primitives.hpp"
#include "testing/shared_data.hpp"

using rpk::test::run_rpk;
namespace fs = std::filesystem;

namespace {
std::string bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST(CliSim, BinWritesLabelledCloudDepthJsonAndModels) {
  const auto dir = rpk::test::scratch_dir("cli_sim_bin") / "out";
  const auto r = run_rpk({"sim", "bin", "--preset", "small", "--seed", "4", "-o", dir.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["scene"], "bin");
  EXPECT_EQ(summary["parts"].size(), 5u);
  for (const char* f : {"scene.ply", "depth.png", "color.png", "scene.json"}) EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
  EXPECT_FALSE(fs::exists(fs::path(dir.string() + ".tmp")));
  std::ifstream jf(dir / "scene.json");
  const auto scene = nlohmann::json::parse(jf);
  ASSERT_EQ(scene["parts"].size(), 5u);
  const auto cloud = rpk::io::read_point_cloud(dir / "scene.ply");
  ASSERT_TRUE(cloud.has_labels());
  ASSERT_TRUE(cloud.has_scalar_field("class"));
  for (const auto& p : scene["parts"]) {
    const std::string type = p["type"];
    EXPECT_TRUE(fs::is_regular_file(dir / "models" / (type + ".ply"))) << type;
    EXPECT_EQ(p["T_scene_model"].size(), 4u);
    EXPECT_GE(p["visibility"].get<double>(), 0.0);
    EXPECT_LE(p["visibility"].get<double>(), 1.0);
  }
  // Same seed, same bytes.
  const auto again = dir.parent_path() / "again";
  ASSERT_EQ(run_rpk({"sim", "bin", "--preset", "small", "--seed", "4", "-o", again.string(), "--quiet", "--threads", "1"}).exit_code, 0);
  for (const char* f : {"scene.ply", "depth.png", "color.png", "scene.json"}) EXPECT_EQ(bytes(dir / f), bytes(again / f)) << f;
  // Labels in the cloud refer to the parts in the JSON, with their classes.
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int label = cloud.labels[i];
    if (label <= 0) continue;
    ASSERT_LE(label, 5);
    EXPECT_EQ(int(cloud.scalar_field("class")[i]), scene["parts"][std::size_t(label - 1)]["class"].get<int>());
  }
}

TEST(CliSim, RefusesNonEmptyFolderUnlessForcedAndLeavesNothingOnFailure) {
  const auto base = rpk::test::scratch_dir("cli_sim_force");
  const auto dir = base / "floor";
  fs::create_directories(dir);
  std::ofstream(dir / "keep.txt") << "x";
  auto r = run_rpk({"sim", "floor", "-o", dir.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "keep.txt"));
  r = run_rpk({"sim", "floor", "-o", dir.string(), "--force", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "keep.txt"));
  EXPECT_TRUE(fs::is_regular_file(dir / "floor.clf"));
  // A failing run (unknown part type) leaves neither the folder nor its staging folder.
  const auto bad = base / "bad";
  r = run_rpk({"sim", "bin", "--types", "sprocket", "-o", bad.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("sprocket"), std::string::npos);
  EXPECT_FALSE(fs::exists(bad));
  EXPECT_FALSE(fs::exists(base / "bad.tmp"));
  // Usage errors.
  EXPECT_EQ(run_rpk({"sim", "bin", "--preset", "huge", "-o", (base / "x").string()}).exit_code, 2);
  EXPECT_EQ(run_rpk({"sim", "bin"}).exit_code, 2);
  EXPECT_EQ(run_rpk({"sim"}).exit_code, 2);
}

TEST(CliSim, FloorLogReadsBackAndSameSeedGivesSameBytes) {
  const auto base = rpk::test::scratch_dir("cli_sim_floor");
  ASSERT_EQ(run_rpk({"sim", "floor", "--seed", "2", "--scans", "80", "-o", (base / "a").string()}).exit_code, 0);
  ASSERT_EQ(run_rpk({"sim", "floor", "--seed", "2", "--scans", "80", "-o", (base / "b").string()}).exit_code, 0);
  ASSERT_EQ(run_rpk({"sim", "floor", "--seed", "3", "--scans", "80", "-o", (base / "c").string()}).exit_code, 0);
  for (const char* f : {"floor.clf", "groundtruth.txt", "floor.relations"}) EXPECT_EQ(bytes(base / "a" / f), bytes(base / "b" / f)) << f;
  EXPECT_NE(bytes(base / "a" / "floor.clf"), bytes(base / "c" / "floor.clf"));
  const auto log = rpk::io::read_carmen_log(base / "a" / "floor.clf");
  EXPECT_EQ(log.scans.size(), 80u);
  EXPECT_EQ(log.odometry.size(), 80u);
}

TEST(CliSim, RoomWritesTumLayoutThatOpensAsASequence) {
  const auto dir = rpk::test::scratch_dir("cli_sim_room") / "room";
  const auto r = run_rpk({"sim", "room", "--frames", "3", "-o", dir.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["frames"], 3);
  for (const char* f : {"rgb.txt", "depth.txt", "groundtruth.txt", "thermal.txt", "mask.txt", "calib.json"})
    EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
  const auto seq = rpk::io::RgbdSequence::open(dir);
  EXPECT_EQ(seq.size(), 3u);
  EXPECT_TRUE(seq.has_groundtruth());
  EXPECT_EQ(seq.frame(2).color.width, 320);
}

TEST(CliSim, BinAcceptsAnExtraModelFile) {
  const auto base = rpk::test::scratch_dir("cli_sim_model");
  rpk::io::write_mesh(base / "crate.stl", rpk::sim::make_box({0.05, 0.04, 0.03}));
  const auto r = run_rpk({"sim", "bin", "--parts", "2", "--model", (base / "crate.stl").string(), "-o", (base / "out").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  for (const auto& p : summary["parts"]) EXPECT_EQ(p["type"], "crate");
  EXPECT_TRUE(fs::is_regular_file(base / "out" / "models" / "crate.ply"));
}
