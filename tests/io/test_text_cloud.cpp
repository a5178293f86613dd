// Text clouds (.xyz .xyzn .xyzrgb .csv .pts): round trips, hand-written files, broken files.
#include <gtest/gtest.h>

#include "io/test_cloud_helpers.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/io/text_cloud.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;
using rpk::test::error_message;
using rpk::test::write_bytes;

namespace {
bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }
}  // namespace

TEST(TextCloud, RoundTripEveryLayout) {
  const auto dir = test::scratch_dir("text_round_trip");
  const PointCloud full = test::full_random_cloud(300);
  // csv keeps everything
  io::write_point_cloud(dir / "c.csv", full);
  test::expect_clouds_equal(full, io::read_point_cloud(dir / "c.csv"));
  // xyz / xyzn / xyzrgb keep their columns
  io::write_point_cloud(dir / "c.xyz", full);
  const PointCloud xyz = io::read_point_cloud(dir / "c.xyz");
  EXPECT_EQ(xyz.positions, full.positions);
  EXPECT_FALSE(xyz.has_normals());
  io::write_point_cloud(dir / "c.xyzn", full);
  const PointCloud xyzn = io::read_point_cloud(dir / "c.xyzn");
  EXPECT_EQ(xyzn.positions, full.positions);
  EXPECT_EQ(xyzn.normals, full.normals);
  io::write_point_cloud(dir / "c.xyzrgb", full);
  const PointCloud xyzrgb = io::read_point_cloud(dir / "c.xyzrgb");
  EXPECT_EQ(xyzrgb.positions, full.positions);
  test::expect_vec3_eq(xyzrgb.colors, full.colors, 0.0f, "colors");
  // pts keeps intensity and 0..255 colours
  io::write_point_cloud(dir / "c.pts", full);
  const PointCloud pts = io::read_point_cloud(dir / "c.pts");
  EXPECT_EQ(pts.positions, full.positions);
  EXPECT_EQ(pts.intensities, full.intensities);
  test::expect_vec3_eq(pts.colors, full.colors, 1e-6f, "colors");
  // a cloud without normals cannot become .xyzn
  EXPECT_THROW(io::write_point_cloud(dir / "p.xyzn", PointCloud({Vector3f(1, 2, 3)})), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir / "p.xyzn"));
}

TEST(TextCloud, HandWrittenFiles) {
  const auto dir = test::scratch_dir("text_hand");
  write_bytes(dir / "a.xyz", "# comment\n1 2 3 99 98\n\n+4.5 -5e-1 6\r\n");
  const PointCloud a = io::read_point_cloud(dir / "a.xyz");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a.positions[1], Vector3f(4.5f, -0.5f, 6));
  write_bytes(dir / "b.xyzrgb", "0 0 0 255 0 128\n1 1 1 0 10 0\n");  // 0..255 detected
  const PointCloud b = io::read_point_cloud(dir / "b.xyzrgb");
  EXPECT_NEAR(b.colors[0].z(), 128.0f / 255.0f, 1e-6f);
  write_bytes(dir / "c.csv", "X,Y,Z,Intensity,class\n1,2,3,0.5,7\n4, 5 ,6,1.5,8\n");
  const PointCloud c = io::read_point_cloud(dir / "c.csv");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.positions[1], Vector3f(4, 5, 6));
  EXPECT_EQ(c.intensities[1], 1.5f);
  EXPECT_EQ(c.scalar_field("class")[0], 7.0f);
  write_bytes(dir / "d.pts", "2\n1 2 3 -100 255 0 0\n4 5 6 200 0 255 0\n");
  const PointCloud d = io::read_point_cloud(dir / "d.pts");
  EXPECT_EQ(d.intensities[0], -100.0f);
  EXPECT_EQ(d.colors[1], Vector3f(0, 1, 0));
}

TEST(TextCloud, BadFilesNameTheLine) {
  const auto dir = test::scratch_dir("text_bad");
  auto msg_of = [&](const std::string& name, const std::string& bytes) {
    write_bytes(dir / name, bytes);
    return error_message([&] { io::read_point_cloud(dir / name); });
  };
  EXPECT_TRUE(contains(msg_of("e.xyz", ""), "e.xyz: file is empty"));
  EXPECT_TRUE(contains(msg_of("w.xyz", "1 2 3\n1 2 x\n"), "w.xyz: line 2: expected a number for z, got 'x'"));
  EXPECT_TRUE(contains(msg_of("n.xyz", "1 2 3\n1 nan 3\n"), "line 2: non-finite coordinate"));
  EXPECT_TRUE(contains(msg_of("i.xyz", "1 2 inf\n"), "line 1: non-finite"));
  EXPECT_TRUE(contains(msg_of("s.xyzn", "1 2 3 0 0\n"), "line 1: expected at least 6 columns"));
  EXPECT_TRUE(contains(msg_of("h.csv", "a,b,c\n1,2,3\n"), "must name columns x, y and z"));
  EXPECT_TRUE(contains(msg_of("r.csv", "x,y,z\n1,2,3\n1,2\n"), "line 3: expected 3 comma-separated values"));
  EXPECT_TRUE(contains(msg_of("v.csv", "x,y,z\n1,,3\n"), "line 2: column 'y'"));
  EXPECT_TRUE(contains(msg_of("c.pts", "3\n1 2 3\n4 5 6\n"), "line 1: the first line declares 3 points but the file holds 2"));
  EXPECT_TRUE(contains(msg_of("k.pts", "one\n1 2 3\n"), "line 1: expected the point count"));
  EXPECT_TRUE(contains(msg_of("m.pts", "2\n1 2 3\n1 2 3 4\n"), "line 3: expected 3 columns"));
}
