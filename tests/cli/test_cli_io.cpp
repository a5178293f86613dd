// rpk info / rpk convert end to end: exit codes, JSON, conversions between formats, refusal to
// overwrite the input, errors that name the file.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "rpk/core/random.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;
using rpk::test::run_rpk;

namespace {
bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

PointCloud small_cloud() {
  Rng rng(11);
  PointCloud c;
  for (int i = 0; i < 100; ++i) {
    c.positions.emplace_back(float(rng.uniform(-1, 1)), float(rng.uniform(0, 2)), float(rng.uniform(3, 4)));
    c.normals.emplace_back(0.0f, 0.0f, 1.0f);
  }
  c.positions[0] = Vector3f(-1, 0, 3);
  c.positions[1] = Vector3f(1, 2, 4);
  return c;
}
}  // namespace

TEST(CliIo, InfoReportsFormatCountsAndBounds) {
  const auto dir = test::scratch_dir("cli_info");
  io::write_point_cloud(dir / "c.ply", small_cloud());
  auto r = run_rpk({"info", (dir / "c.ply").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "PLY");
  EXPECT_EQ(j["encoding"], "binary_little_endian");
  EXPECT_EQ(j["points"], 100);
  EXPECT_EQ(j["non_finite"], 0);
  EXPECT_EQ(j["mesh"], false);
  EXPECT_EQ(j["bounds"]["min"][2], 3.0);
  EXPECT_EQ(j["bounds"]["max"][1], 2.0);
  EXPECT_NE(std::find(j["attributes"].begin(), j["attributes"].end(), "normals"), j["attributes"].end());
  auto human = run_rpk({"info", (dir / "c.ply").string()});
  EXPECT_EQ(human.exit_code, 0);
  EXPECT_TRUE(contains(human.out, "points:      100"));

  // organized PCD with a NaN, and a mesh
  PointCloud grid = small_cloud();
  grid.width = 10;
  grid.height = 10;
  grid.positions[7] = Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  io::WriteCloudSettings s;
  s.encoding = io::Encoding::binary_compressed;
  io::write_point_cloud(dir / "g.pcd", grid, s);
  const auto g = nlohmann::json::parse(run_rpk({"info", (dir / "g.pcd").string(), "--json"}).out);
  EXPECT_EQ(g["encoding"], "binary_compressed");
  EXPECT_EQ(g["width"], 10);
  EXPECT_EQ(g["non_finite"], 1);
  TriangleMesh tri;
  tri.vertices = {Vector3f(0, 0, 0), Vector3f(1, 0, 0), Vector3f(0, 1, 0)};
  tri.triangles = {{0, 1, 2}};
  io::write_mesh(dir / "t.stl", tri);
  const auto m = nlohmann::json::parse(run_rpk({"info", (dir / "t.stl").string(), "--json"}).out);
  EXPECT_EQ(m["triangles"], 1);
  EXPECT_EQ(m["points"], 3);
}

TEST(CliIo, ConvertBetweenFormatsAndEncodings) {
  const auto dir = test::scratch_dir("cli_convert");
  const PointCloud cloud = small_cloud();
  io::write_point_cloud(dir / "c.ply", cloud);
  for (const char* out : {"a.pcd", "b.xyzn", "c.csv"}) {
    auto r = run_rpk({"convert", (dir / "c.ply").string(), (dir / out).string(), "--encoding", "ascii", "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << out << ": " << r.err;
    const PointCloud back = io::read_point_cloud(dir / out);
    EXPECT_EQ(back.positions, cloud.positions) << out;
    EXPECT_EQ(back.normals, cloud.normals) << out;
  }
  EXPECT_EQ(io::describe_file(dir / "a.pcd").encoding, "ascii");
  auto r = run_rpk({"convert", (dir / "a.pcd").string(), (dir / "z.pcd").string(), "--encoding", "compressed", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["points"], 100);
  EXPECT_EQ(io::describe_file(dir / "z.pcd").encoding, "binary_compressed");
  EXPECT_EQ(run_rpk({"convert", (dir / "z.pcd").string(), (dir / "be.ply").string(), "--encoding", "binary_big_endian"}).exit_code, 0);
  EXPECT_EQ(io::read_point_cloud(dir / "be.ply").positions, cloud.positions);
  // meshes stay meshes
  TriangleMesh tri;
  tri.vertices = {Vector3f(0, 0, 0), Vector3f(1, 0, 0), Vector3f(0, 1, 0), Vector3f(1, 1, 0)};
  tri.triangles = {{0, 1, 2}, {1, 3, 2}};
  io::write_mesh(dir / "m.obj", tri);
  ASSERT_EQ(run_rpk({"convert", (dir / "m.obj").string(), (dir / "m.stl").string()}).exit_code, 0);
  const TriangleMesh back = io::read_mesh(dir / "m.stl");
  EXPECT_EQ(back.triangles.size(), 2u);
  EXPECT_EQ(back.vertices.size(), 4u);
}

TEST(CliIo, ErrorsAndUsage) {
  const auto dir = test::scratch_dir("cli_io_errors");
  io::write_point_cloud(dir / "c.ply", small_cloud());
  const auto before = std::filesystem::file_size(dir / "c.ply");
  // same file, also through another spelling of the path
  auto same = run_rpk({"convert", (dir / "c.ply").string(), (dir / "." / "c.ply").string()});
  EXPECT_EQ(same.exit_code, 1);
  EXPECT_TRUE(contains(same.err, "is the input file")) << same.err;
  EXPECT_EQ(std::filesystem::file_size(dir / "c.ply"), before);
  // missing, empty, truncated input: exit 1 and the file is named
  auto missing = run_rpk({"info", (dir / "nope.pcd").string()});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_TRUE(contains(missing.err, "nope.pcd")) << missing.err;
  { std::ofstream(dir / "empty.ply"); }
  auto empty = run_rpk({"info", (dir / "empty.ply").string()});
  EXPECT_EQ(empty.exit_code, 1);
  EXPECT_TRUE(contains(empty.err, "empty.ply")) << empty.err;
  std::filesystem::resize_file(dir / "c.ply", before - 7);
  auto cut = run_rpk({"convert", (dir / "c.ply").string(), (dir / "out.pcd").string()});
  EXPECT_EQ(cut.exit_code, 1);
  EXPECT_TRUE(contains(cut.err, "c.ply")) << cut.err;
  EXPECT_TRUE(contains(cut.err, "truncated")) << cut.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.pcd"));
  // a cloud cannot become a mesh; unknown extension
  io::write_point_cloud(dir / "d.ply", small_cloud());
  EXPECT_EQ(run_rpk({"convert", (dir / "d.ply").string(), (dir / "d.stl").string()}).exit_code, 1);
  EXPECT_EQ(run_rpk({"convert", (dir / "d.ply").string(), (dir / "d.las").string()}).exit_code, 1);
  // usage errors: bad encoding name, missing argument
  EXPECT_EQ(run_rpk({"convert", (dir / "d.ply").string(), (dir / "e.ply").string(), "--encoding", "zip"}).exit_code, 2);
  EXPECT_EQ(run_rpk({"info"}).exit_code, 2);
  EXPECT_EQ(run_rpk({"info", "--help"}).exit_code, 0);
}
