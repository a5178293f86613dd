// PLY reader/writer: round trips in every encoding, every scalar type, skipped elements, faces,
// broken files, and the Stanford bunny.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "io/test_cloud_helpers.hpp"
#include "rpk/io/ply.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;
using rpk::test::error_message;
using rpk::test::write_bytes;

namespace {
template <class T>
void put(std::string& s, T v, bool big_endian) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}
bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }
}  // namespace

TEST(Ply, RoundTripEveryEncodingKeepsEveryAttribute) {
  const auto dir = test::scratch_dir("ply_round_trip");
  const PointCloud cloud = test::full_random_cloud(500);
  for (auto enc : {io::Encoding::ascii, io::Encoding::binary_little_endian, io::Encoding::binary_big_endian}) {
    const auto path = dir / ("cloud_" + std::to_string(int(enc)) + ".ply");
    io::write_point_cloud(path, cloud, test::with_encoding(enc));
    const PointCloud back = io::read_point_cloud(path);
    test::expect_clouds_equal(cloud, back);
    EXPECT_EQ(io::read_ply_header(path).encoding, enc);
  }
}

TEST(Ply, ReadsEveryScalarTypeAndNameAliases) {
  const auto dir = test::scratch_dir("ply_types");
  // ascii with classic names
  write_bytes(dir / "a.ply",
              "ply\nformat ascii 1.0\ncomment hand made\nobj_info scanner 1\nelement vertex 2\n"
              "property double x\nproperty float y\nproperty short z\nproperty char nx\nproperty uchar ny\n"
              "property int nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
              "property ushort scalar_intensity\nproperty uint label\nproperty float curvature\nproperty int8 quality\n"
              "end_header\n"
              "1.5 -2.25 7 -1 0 1 255 0 51 1000 4 0.125 -3\n"
              "0 0 -32768 0 1 0 0 255 0 7 0 0 127\n");
  const PointCloud a = io::read_point_cloud(dir / "a.ply");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a.positions[0], Vector3f(1.5f, -2.25f, 7));
  EXPECT_EQ(a.positions[1].z(), -32768.0f);
  EXPECT_EQ(a.normals[0], Vector3f(-1, 0, 1));
  EXPECT_NEAR(a.colors[0].z(), 0.2f, 1e-6f);
  EXPECT_EQ(a.intensities[0], 1000.0f);
  EXPECT_EQ(a.labels[0], 4);
  EXPECT_EQ(a.curvatures[0], 0.125f);
  EXPECT_EQ(a.scalar_field("quality")[1], 127.0f);
  const auto header = io::read_ply_header(dir / "a.ply");
  ASSERT_EQ(header.comments.size(), 1u);
  EXPECT_EQ(header.comments[0], "hand made");
  EXPECT_EQ(header.obj_info[0], "scanner 1");

  // big-endian binary with the int8..float64 spellings and float colours
  std::string b =
      "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty float64 x\nproperty float32 y\nproperty int32 z\n"
      "property float32 red\nproperty float32 green\nproperty float32 blue\nproperty uint16 intensity\nproperty int16 label\n"
      "property uint8 flags\nend_header\n";
  for (int i = 0; i < 2; ++i) {
    put(b, 0.1 * (i + 1), true);
    put(b, -3.5f * float(i), true);
    put(b, std::int32_t(-100000 * i), true);
    put(b, 0.25f, true);
    put(b, 0.5f, true);
    put(b, 1.0f, true);
    put(b, std::uint16_t(65535), true);
    put(b, std::int16_t(-2 + i), true);
    put(b, std::uint8_t(200 + i), true);
  }
  write_bytes(dir / "b.ply", b);
  const PointCloud c = io::read_point_cloud(dir / "b.ply");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.positions[1], Vector3f(float(0.2), -3.5f, -100000.0f));
  EXPECT_EQ(c.colors[0], Vector3f(0.25f, 0.5f, 1.0f));
  EXPECT_EQ(c.intensities[1], 65535.0f);
  EXPECT_EQ(c.labels[0], -2);
  EXPECT_EQ(c.scalar_field("flags")[1], 201.0f);
  EXPECT_FALSE(c.has_normals());
}

TEST(Ply, SkipsOtherElementsAndListPropertiesInBothEncodings) {
  const auto dir = test::scratch_dir("ply_skip");
  write_bytes(dir / "a.ply",
              "ply\nformat ascii 1.0\nelement camera 1\nproperty float fov\nproperty list uchar float extra\n"
              "element vertex 3\nproperty float x\nproperty list uchar int junk\nproperty float y\nproperty float z\n"
              "element face 1\nproperty list uchar int vertex_indices\nproperty uchar flag\nend_header\n"
              "60 2 1.0 2.0\n0 0 0 0\n1 3 9 9 9 0 0\n0 1 5 1 0\n3 0 1 2 7\n");
  const PointCloud a = io::read_point_cloud(dir / "a.ply");
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a.positions[1], Vector3f(1, 0, 0));
  EXPECT_EQ(a.positions[2], Vector3f(0, 1, 0));
  EXPECT_TRUE(a.scalar_fields.empty());

  std::string b = "ply\nformat binary_little_endian 1.0\nelement meta 2\nproperty list ushort uchar blob\n"
                  "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty list uchar float tex\n"
                  "end_header\n";
  put(b, std::uint16_t(3), false);
  b += "abc";
  put(b, std::uint16_t(0), false);
  for (int i = 0; i < 2; ++i) {
    put(b, float(i), false);
    put(b, 2.0f, false);
    put(b, 3.0f, false);
    put(b, std::uint8_t(i + 1), false);
    for (int k = 0; k <= i; ++k) put(b, 9.0f, false);
  }
  write_bytes(dir / "b.ply", b);
  const PointCloud c = io::read_point_cloud(dir / "b.ply");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.positions[1], Vector3f(1, 2, 3));
}

TEST(Ply, MeshFacesAreFanTriangulatedAndRoundTrip) {
  const auto dir = test::scratch_dir("ply_mesh");
  write_bytes(dir / "quad.ply",
              "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
              "element face 2\nproperty list uchar uint vertex_index\nend_header\n"
              "0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 2 2\n4 0 1 2 3\n3 1 4 2\n");
  const TriangleMesh m = io::read_ply_mesh(dir / "quad.ply");
  ASSERT_EQ(m.triangles.size(), 3u);
  EXPECT_EQ(m.triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(m.triangles[2], (std::array<std::uint32_t, 3>{1, 4, 2}));
  for (auto enc : {io::Encoding::ascii, io::Encoding::binary_little_endian, io::Encoding::binary_big_endian}) {
    const auto p = dir / ("m" + std::to_string(int(enc)) + ".ply");
    io::write_ply_mesh(p, m, enc);
    const TriangleMesh back = io::read_ply_mesh(p);
    EXPECT_EQ(back.vertices, m.vertices);
    EXPECT_EQ(back.triangles, m.triangles);
  }
}

TEST(Ply, BadFilesGiveErrorsNamingFileAndPlace) {
  const auto dir = test::scratch_dir("ply_bad");
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  auto msg_of = [&](const std::string& name, const std::string& bytes) {
    write_bytes(dir / name, bytes);
    return error_message([&] { io::read_point_cloud(dir / name); });
  };
  EXPECT_TRUE(contains(error_message([&] { io::read_point_cloud(dir / "missing.ply"); }), "does not exist"));
  std::filesystem::create_directories(dir / "folder.ply");
  EXPECT_TRUE(contains(error_message([&] { io::read_point_cloud(dir / "folder.ply"); }), "is a directory"));
  EXPECT_TRUE(contains(msg_of("empty.ply", ""), "empty"));
  EXPECT_TRUE(contains(msg_of("magic.ply", "plx\n"), "magic"));
  EXPECT_TRUE(contains(msg_of("enc.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n"), "line 2: unknown PLY encoding"));
  EXPECT_TRUE(contains(msg_of("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n"), "line 4"));
  EXPECT_TRUE(contains(msg_of("noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"), "end_header"));
  // ascii: fewer lines than declared, a non-numeric token, too many values, extra lines, NaN
  const std::string short_ascii = msg_of("short.ply", head + "1 2 3\n");
  EXPECT_TRUE(contains(short_ascii, "short.ply")) << short_ascii;
  EXPECT_TRUE(contains(short_ascii, "unexpected end of file")) << short_ascii;
  EXPECT_TRUE(contains(msg_of("word.ply", head + "1 2 3\n1 two 3\n"), "line 9: property 'y': expected a float value, got 'two'"));
  EXPECT_TRUE(contains(msg_of("wide.ply", head + "1 2 3 4\n1 2 3\n"), "line 8"));
  EXPECT_TRUE(contains(msg_of("long.ply", head + "1 2 3\n1 2 3\n1 2 3\n"), "line 10: data after the last element"));
  const std::string nan_ascii = msg_of("nan.ply", head + "1 2 3\nnan 2 3\n");
  EXPECT_TRUE(contains(nan_ascii, "line 9")) << nan_ascii;
  EXPECT_TRUE(contains(nan_ascii, "non-finite")) << nan_ascii;
  EXPECT_TRUE(contains(msg_of("inf.ply", head + "1 inf 3\n1 2 3\n"), "line 8"));
  EXPECT_TRUE(contains(msg_of("int.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                         "property float z\nproperty uchar label\nend_header\n1 2 3 1.5\n"),
                       "expected a uchar value"));
  EXPECT_TRUE(contains(msg_of("huge.ply", "ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty float x\nproperty float y\n"
                                          "property float z\nend_header\n1 2 3\n"),
                       "99999999999"));
  // binary: truncated payload, header claiming float while the data is double, NaN
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  const std::size_t header_size = bin.size();
  for (int i = 0; i < 8; ++i) put(bin, float(i), false);
  const std::string trunc = msg_of("trunc.ply", bin);
  EXPECT_TRUE(contains(trunc, "truncated binary payload")) << trunc;
  EXPECT_TRUE(contains(trunc, "item 2 at byte offset " + std::to_string(header_size + 24))) << trunc;
  std::string lie = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  for (int i = 0; i < 6; ++i) put(lie, double(i), false);
  EXPECT_TRUE(contains(msg_of("lie.ply", lie), "after the last element"));
  std::string nanbin = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  for (int i = 0; i < 5; ++i) put(nanbin, 1.0f, false);
  put(nanbin, std::nanf(""), false);
  EXPECT_TRUE(contains(msg_of("nanbin.ply", nanbin), "vertex 1 has a non-finite coordinate"));
  std::string biglist = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                        "property list uint float junk\nend_header\n";
  for (int i = 0; i < 3; ++i) put(biglist, 1.0f, false);
  put(biglist, std::uint32_t(4000000000u), false);
  EXPECT_TRUE(contains(msg_of("biglist.ply", biglist), "truncated binary payload: element 'vertex' item 0"));
  // faces pointing past the vertices
  write_bytes(dir / "face.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  EXPECT_TRUE(contains(error_message([&] { io::read_ply_mesh(dir / "face.ply"); }), "refers to vertex 3"));
  // unknown extension and writing to a missing folder
  EXPECT_THROW(io::read_point_cloud(dir / "cloud.obj2"), InvalidArgument);
  EXPECT_THROW(io::write_point_cloud(dir / "no" / "x.ply", test::full_random_cloud(3)), IoError);
}

TEST(Ply, FailedWriteLeavesNoFile) {
  const auto dir = test::scratch_dir("ply_fail_write");
  PointCloud c = test::full_random_cloud(4);
  c.scalar_fields["bad name"] = {1, 2, 3, 4};
  EXPECT_THROW(io::write_point_cloud(dir / "x.ply", c), InvalidArgument);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(Ply, ReadsStanfordBunnyZipperMesh) {
  RPK_REQUIRE_SHARED_DATA(path, "stanford_bunny_scans/reconstruction/bun_zipper.ply");
  // Counts from the file's header; bounds checked once with Open3D's reader.
  const PointCloud cloud = io::read_point_cloud(path);
  EXPECT_EQ(cloud.size(), 35947u);
  EXPECT_TRUE(cloud.has_scalar_field("confidence"));
  EXPECT_TRUE(cloud.has_intensities());
  const AxisAlignedBox box = bounding_box(cloud);
  EXPECT_NEAR(box.min.x(), -0.0946899f, 1e-6f);
  EXPECT_NEAR(box.min.y(), 0.0329874f, 1e-6f);
  EXPECT_NEAR(box.min.z(), -0.0618736f, 1e-6f);
  EXPECT_NEAR(box.max.x(), 0.0610091f, 1e-6f);
  EXPECT_NEAR(box.max.y(), 0.187321f, 1e-6f);
  EXPECT_NEAR(box.max.z(), 0.0587997f, 1e-6f);
  const TriangleMesh mesh = io::read_ply_mesh(path);
  EXPECT_EQ(mesh.vertices.size(), 35947u);
  EXPECT_EQ(mesh.triangles.size(), 69451u);
}
