// PCD reader/writer: round trips in ascii / binary / binary_compressed, organized clouds with NaN,
// header variants, LZF, broken files, and PCL's test clouds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "io/internal/lzf.hpp"
#include "io/test_cloud_helpers.hpp"
#include "rpk/core/random.hpp"
#include "rpk/io/pcd.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;
using rpk::test::error_message;
using rpk::test::write_bytes;

namespace {
bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }
const io::Encoding kPcdEncodings[] = {io::Encoding::ascii, io::Encoding::binary_little_endian, io::Encoding::binary_compressed};
}  // namespace

TEST(Lzf, RoundTripsAndRejectsCorruptStreams) {
  Rng rng(3);
  std::vector<std::uint8_t> data(100000);
  for (std::size_t i = 0; i < data.size(); ++i)  // runs, repeats at many distances, and noise
    data[i] = i % 1000 < 300 ? std::uint8_t(7) : i % 1000 < 700 ? std::uint8_t(i % 37) : std::uint8_t(rng.uniform_int(0, 255));
  const auto packed = io::internal::lzf_compress(data.data(), data.size());
  EXPECT_LT(packed.size(), data.size() * 2 / 3);
  std::vector<std::uint8_t> back(data.size());
  ASSERT_TRUE(io::internal::lzf_decompress(packed.data(), packed.size(), back.data(), back.size()));
  EXPECT_EQ(back, data);
  for (std::size_t n : {0u, 1u, 2u, 3u, 33u}) {  // tiny inputs
    std::vector<std::uint8_t> small(data.begin(), data.begin() + long(n));
    const auto p = io::internal::lzf_compress(small.data(), small.size());
    std::vector<std::uint8_t> b(n);
    EXPECT_TRUE(io::internal::lzf_decompress(p.data(), p.size(), b.data(), n)) << n;
    EXPECT_EQ(b, small);
  }
  // A back reference before the start of the output, a wrong expected size, a cut stream.
  const std::uint8_t bad_ref[] = {0x20, 0x05};
  std::uint8_t out[16];
  EXPECT_FALSE(io::internal::lzf_decompress(bad_ref, 2, out, 3));
  EXPECT_FALSE(io::internal::lzf_decompress(packed.data(), packed.size(), back.data(), back.size() - 1));
  EXPECT_FALSE(io::internal::lzf_decompress(packed.data(), packed.size() / 2, back.data(), back.size()));
}

TEST(Pcd, RoundTripEveryEncodingKeepsEveryAttribute) {
  const auto dir = test::scratch_dir("pcd_round_trip");
  const PointCloud cloud = test::full_random_cloud(700);
  for (auto enc : kPcdEncodings) {
    const auto path = dir / ("c" + std::to_string(int(enc)) + ".pcd");
    io::write_point_cloud(path, cloud, test::with_encoding(enc));
    test::expect_clouds_equal(cloud, io::read_point_cloud(path));
    EXPECT_EQ(io::read_pcd_header(path).encoding, enc);
  }
  EXPECT_THROW(io::write_point_cloud(dir / "be.pcd", cloud, test::with_encoding(io::Encoding::binary_big_endian)), InvalidArgument);
  // A payload above 4 MB expands into a mapped (huge-page) scratch buffer instead of a heap one.
  Rng rng(9);
  std::vector<Vector3f> big(400000);
  for (auto& p : big) p = Vector3f(float(rng.uniform(-5, 5)), float(rng.uniform(-5, 5)), float(int(rng.uniform(0, 4))));
  const PointCloud large(big);
  io::write_point_cloud(dir / "large.pcd", large, test::with_encoding(io::Encoding::binary_compressed));
  EXPECT_EQ(io::read_point_cloud(dir / "large.pcd").positions, large.positions);
}

TEST(Pcd, OrganizedCloudKeepsGridAndNaN) {
  const auto dir = test::scratch_dir("pcd_organized");
  PointCloud cloud = test::full_random_cloud(12);
  cloud.width = 4;
  cloud.height = 3;
  cloud.positions[5] = Vector3f::Constant(std::nanf(""));
  for (auto enc : kPcdEncodings) {
    const auto path = dir / ("o" + std::to_string(int(enc)) + ".pcd");
    io::write_point_cloud(path, cloud, test::with_encoding(enc));
    const PointCloud back = io::read_point_cloud(path);
    EXPECT_EQ(back.width, 4);
    EXPECT_EQ(back.height, 3);
    ASSERT_EQ(back.size(), 12u);
    EXPECT_TRUE(std::isnan(back.positions[5].x()));
    EXPECT_EQ(back.positions[6], cloud.positions[6]);
    EXPECT_EQ(back.labels, cloud.labels);
  }
}

TEST(Pcd, HeaderVariantsPackedColoursAndSkippedFields) {
  const auto dir = test::scratch_dir("pcd_variants");
  // v0.6 header (no VIEWPOINT), COUNT 3 field (read as hist_0..hist_2), padding field, unknown field, packed float rgb.
  float packed;
  const std::uint32_t rgb = 0x00FF8000u;
  std::memcpy(&packed, &rgb, 4);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", double(packed));
  write_bytes(dir / "a.pcd", std::string("# old\nVERSION .6\nFIELDS x y z rgb hist _ quality\nSIZE 4 4 4 4 4 1 2\nTYPE F F F F F U U\n"
                                         "COUNT 1 1 1 1 3 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n") +
                                 "1 2 3 " + buf + " 9 9 9 0 65535\n4 5 6 16744448 1 1 1 0 7\n");
  const PointCloud a = io::read_point_cloud(dir / "a.pcd");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a.positions[1], Vector3f(4, 5, 6));
  // 0xFF8000 = 16744448: orange either way it was written
  for (int i = 0; i < 2; ++i) EXPECT_EQ(a.colors[std::size_t(i)], Vector3f(1.0f, 128.0f / 255.0f, 0.0f));
  EXPECT_EQ(a.scalar_field("quality")[0], 65535.0f);
  EXPECT_FALSE(a.has_scalar_field("hist"));
  ASSERT_TRUE(a.has_scalar_field("hist_0") && a.has_scalar_field("hist_1") && a.has_scalar_field("hist_2"));
  EXPECT_EQ(a.scalar_field("hist_1")[0], 9.0f);
  EXPECT_EQ(a.scalar_field("hist_2")[1], 1.0f);
  EXPECT_EQ(a.scalar_fields.size(), 4u);
  EXPECT_EQ(a.width, 0);  // HEIGHT 1: unorganized
  const auto h = io::read_pcd_header(dir / "a.pcd");
  EXPECT_EQ(h.fields[4].count, 3);

  // binary with rgba U4, int8 / double fields and a VIEWPOINT
  std::string b = "VERSION 0.7\nFIELDS x y z rgba label w\nSIZE 8 4 4 4 1 8\nTYPE F F F U I F\nCOUNT 1 1 1 1 1 1\nWIDTH 1\nHEIGHT 1\n"
                  "VIEWPOINT 1 2 3 1 0 0 0\nPOINTS 1\nDATA binary\n";
  const double x = 0.5, w = -2.5;
  const float y = 1.5f, z = -1.0f;
  const std::uint32_t rgba = 0xFF0000FFu;
  const std::int8_t label = -5;
  b.append(reinterpret_cast<const char*>(&x), 8).append(reinterpret_cast<const char*>(&y), 4).append(reinterpret_cast<const char*>(&z), 4);
  b.append(reinterpret_cast<const char*>(&rgba), 4).append(reinterpret_cast<const char*>(&label), 1).append(reinterpret_cast<const char*>(&w), 8);
  write_bytes(dir / "b.pcd", b);
  const PointCloud c = io::read_point_cloud(dir / "b.pcd");
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c.positions[0], Vector3f(0.5f, 1.5f, -1.0f));
  EXPECT_EQ(c.colors[0], Vector3f(0, 0, 1));
  EXPECT_EQ(c.labels[0], -5);
  EXPECT_EQ(c.scalar_field("w")[0], -2.5f);
  EXPECT_EQ(io::read_pcd_header(dir / "b.pcd").viewpoint[1], 2.0);
}

// A COUNT > 1 field in the two binary layouts: point-major (binary) and field-major (binary_compressed).
TEST(Pcd, MultiCountFieldsBecomeNumberedScalarFields) {
  const auto dir = test::scratch_dir("pcd_multi_count");
  const std::size_t n = 3;
  const std::string header = "VERSION 0.7\nFIELDS x y z hist w\nSIZE 4 4 4 2 4\nTYPE F F F U F\nCOUNT 1 1 1 3 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\n";
  auto hist_value = [](std::size_t i, std::size_t j) { return std::uint16_t(100 * i + j); };
  std::string point_major, field_major;
  for (std::size_t i = 0; i < n; ++i) {
    const float xyz[3] = {float(i), float(i) + 0.5f, -float(i)}, w = float(i) * 2.0f;
    point_major.append(reinterpret_cast<const char*>(xyz), 12);
    for (std::size_t j = 0; j < 3; ++j) {
      const std::uint16_t hv = hist_value(i, j);
      point_major.append(reinterpret_cast<const char*>(&hv), 2);
    }
    point_major.append(reinterpret_cast<const char*>(&w), 4);
  }
  for (int axis = 0; axis < 3; ++axis)
    for (std::size_t i = 0; i < n; ++i) {
      const float c = axis == 0 ? float(i) : axis == 1 ? float(i) + 0.5f : -float(i);
      field_major.append(reinterpret_cast<const char*>(&c), 4);
    }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < 3; ++j) {
      const std::uint16_t hv = hist_value(i, j);
      field_major.append(reinterpret_cast<const char*>(&hv), 2);
    }
  for (std::size_t i = 0; i < n; ++i) {
    const float w = float(i) * 2.0f;
    field_major.append(reinterpret_cast<const char*>(&w), 4);
  }
  write_bytes(dir / "binary.pcd", header + "DATA binary\n" + point_major);
  const auto packed = io::internal::lzf_compress(reinterpret_cast<const std::uint8_t*>(field_major.data()), field_major.size());
  std::string compressed = header + "DATA binary_compressed\n";
  const std::uint32_t sizes[2] = {std::uint32_t(packed.size()), std::uint32_t(field_major.size())};
  compressed.append(reinterpret_cast<const char*>(sizes), 8).append(reinterpret_cast<const char*>(packed.data()), packed.size());
  write_bytes(dir / "compressed.pcd", compressed);
  for (const char* name : {"binary.pcd", "compressed.pcd"}) {
    const PointCloud c = io::read_point_cloud(dir / name);
    ASSERT_EQ(c.size(), n) << name;
    EXPECT_EQ(c.scalar_fields.size(), 4u) << name;
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(c.positions[i], Vector3f(float(i), float(i) + 0.5f, -float(i))) << name;
      for (std::size_t j = 0; j < 3; ++j) EXPECT_EQ(c.scalar_field("hist_" + std::to_string(j))[i], float(hist_value(i, j))) << name;
      EXPECT_EQ(c.scalar_field("w")[i], float(i) * 2.0f) << name;
    }
  }
}

TEST(Pcd, BadFilesGiveErrorsNamingFileAndPlace) {
  const auto dir = test::scratch_dir("pcd_bad");
  auto msg_of = [&](const std::string& name, const std::string& bytes) {
    write_bytes(dir / name, bytes);
    return error_message([&] { io::read_point_cloud(dir / name); });
  };
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\n";
  EXPECT_TRUE(contains(error_message([&] { io::read_point_cloud(dir / "missing.pcd"); }), "missing.pcd: file does not exist"));
  EXPECT_TRUE(contains(msg_of("empty.pcd", ""), "empty.pcd: file is empty"));
  EXPECT_TRUE(contains(msg_of("data.pcd", head + "DATA binary_zip\n"), "line 9: unknown PCD data encoding"));
  EXPECT_TRUE(contains(msg_of("size.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\n"), "line 3"));
  EXPECT_TRUE(contains(msg_of("points.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 2\nPOINTS 3\nDATA ascii\n"),
                       "does not match POINTS"));
  EXPECT_TRUE(contains(msg_of("short.pcd", head + "DATA ascii\n1 2 3\n4 5 6\n"), "header declares 3 points, found 2"));
  EXPECT_TRUE(contains(msg_of("word.pcd", head + "DATA ascii\n1 2 3\n4 x 6\n7 8 9\n"), "line 11: field 'y'"));
  EXPECT_TRUE(contains(msg_of("cols.pcd", head + "DATA ascii\n1 2 3\n4 6\n7 8 9\n"), "line 11: expected 3 values"));
  EXPECT_TRUE(contains(msg_of("inf.pcd", head + "DATA ascii\n1 2 3\n4 inf 6\n7 8 9\n"), "line 11"));
  EXPECT_TRUE(contains(msg_of("more.pcd", head + "DATA ascii\n1 2 3\n4 5 6\n7 8 9\n1 1 1\n"), "line 13: more points"));
  // binary: truncated and too long
  std::string bin = head + "DATA binary\n";
  bin.append(32, '\x01');
  EXPECT_TRUE(contains(msg_of("trunc.pcd", bin), "truncated binary payload"));
  std::string longer = head + "DATA binary\n";
  longer.append(48, '\x01');
  EXPECT_TRUE(contains(msg_of("long.pcd", longer), "after the last point"));
  // binary_compressed: sizes that do not fit, corrupt stream
  const PointCloud cloud = test::full_random_cloud(50);
  io::write_point_cloud(dir / "good.pcd", cloud, test::with_encoding(io::Encoding::binary_compressed));
  std::string good;
  {
    std::ifstream in(dir / "good.pcd", std::ios::binary);
    good.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::size_t at = good.find("DATA binary_compressed\n") + 23;
  std::string big = good;
  const std::uint32_t huge = 1u << 30;
  std::memcpy(&big[at], &huge, 4);
  const std::string m1 = msg_of("csize.pcd", big);
  EXPECT_TRUE(contains(m1, "compressed size 1073741824 (byte offset " + std::to_string(at) + ") exceeds")) << m1;
  std::string wrong = good;
  const std::uint32_t raw = 123;
  std::memcpy(&wrong[at + 4], &raw, 4);
  EXPECT_TRUE(contains(msg_of("usize.pcd", wrong), "uncompressed size 123"));
  std::string corrupt = good;
  corrupt[at + 8] = char(0xE0);  // a back reference as the very first token
  EXPECT_TRUE(contains(msg_of("lzf.pcd", corrupt), "corrupt LZF data"));
  std::string many = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4000000000\nHEIGHT 1\nPOINTS 4000000000\n"
                     "DATA binary_compressed\n";
  many.append(16, '\0');
  EXPECT_TRUE(contains(msg_of("many.pcd", many), "exceed the format's 4 GiB payload limit"));
  std::string cut = good.substr(0, good.size() - 20);
  EXPECT_TRUE(contains(msg_of("cut.pcd", cut), "exceeds"));
}

TEST(Pcd, ReadsPclTestClouds) {
  RPK_REQUIRE_SHARED_DATA(dir, "pcl_test_data");
  // Ground truth checked once with Open3D 0.16 (o3d.io.read_point_cloud): counts and bounds.
  const PointCloud bun0 = io::read_point_cloud(dir / "bun0.pcd");  // ascii with normals and curvature
  EXPECT_EQ(bun0.size(), 397u);
  EXPECT_TRUE(bun0.has_normals());
  EXPECT_TRUE(bun0.has_curvatures());
  const PointCloud turtle = io::read_point_cloud(dir / "cturtle.pcd");  // binary_compressed
  EXPECT_EQ(turtle.size(), 167198u);
  EXPECT_TRUE(turtle.has_intensities());
  const AxisAlignedBox tb = bounding_box(turtle);
  EXPECT_NEAR(tb.min.x(), -1.41971803f, 1e-4f);
  EXPECT_NEAR(tb.max.z(), 1.99999702f, 1e-4f);
  const PointCloud colored = io::read_point_cloud(dir / "colored_cloud.pcd");  // binary, rgb as U4
  EXPECT_EQ(colored.size(), 1000u);
  EXPECT_TRUE(colored.has_colors());
  EXPECT_EQ(colored.width, 1);
  EXPECT_EQ(colored.height, 1000);
  EXPECT_NEAR(colored.colors[0].x(), 0.42352941f, 1e-6f);
  const PointCloud kinect = io::read_point_cloud(dir / "milk_cartoon_all_small_clorox.pcd");  // organized, NaN kept
  EXPECT_EQ(kinect.width, 640);
  EXPECT_EQ(kinect.height, 480);
  std::size_t nan = 0;
  for (const auto& p : kinect.positions) nan += !p.allFinite();
  EXPECT_EQ(nan, 65793u);
}
