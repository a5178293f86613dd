// PNG: colour / grey / 16-bit depth round trips, conversions between channel layouts, broken files.
#include <gtest/gtest.h>

#include <fstream>

#include "io/test_cloud_helpers.hpp"
#include "rpk/io/image_io.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;
using rpk::test::error_message;

namespace {
bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }
}  // namespace

TEST(Png, RoundTripsColourGreyAndDepth) {
  const auto dir = test::scratch_dir("png_round_trip");
  ColorImage c(7, 5);
  GrayImage8 g(7, 5);
  DepthImage16 d(7, 5);
  for (int v = 0; v < 5; ++v)
    for (int u = 0; u < 7; ++u) {
      c.at(u, v) = {std::uint8_t(u * 30), std::uint8_t(v * 50), std::uint8_t(u * v)};
      g.at(u, v) = std::uint8_t(u * 36 + v);
      d.at(u, v) = std::uint16_t(u * 9000 + v * 7 + 1);  // > 255: needs all 16 bits in the right order
    }
  io::write_color_png(dir / "c.png", c);
  io::write_gray_png(dir / "g.png", g);
  io::write_depth_png(dir / "d.png", d);
  EXPECT_EQ(io::read_color_png(dir / "c.png").pixels, c.pixels);
  EXPECT_EQ(io::read_gray_png(dir / "g.png").pixels, g.pixels);
  const DepthImage16 back = io::read_depth_png(dir / "d.png");
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.pixels, d.pixels);
  // conversions: grey read as colour, 8-bit grey widened to depth, colour to grey (BT.601 luma)
  const ColorImage gc = io::read_color_png(dir / "g.png");
  EXPECT_EQ(gc.at(3, 2), (Rgb8{g.at(3, 2), g.at(3, 2), g.at(3, 2)}));
  EXPECT_EQ(io::read_depth_png(dir / "g.png").at(6, 4), std::uint16_t(g.at(6, 4)));
  const GrayImage8 cg = io::read_gray_png(dir / "c.png");
  EXPECT_EQ(cg.at(6, 4), std::uint8_t(std::lround(0.299 * 180 + 0.587 * 200 + 0.114 * 24)));
  EXPECT_THROW(io::read_depth_png(dir / "c.png"), ParseError);  // colour is not depth
}

TEST(Png, BadFiles) {
  const auto dir = test::scratch_dir("png_bad");
  EXPECT_TRUE(contains(error_message([&] { io::read_color_png(dir / "none.png"); }), "none.png: file does not exist"));
  test::write_bytes(dir / "text.png", "hello, not a png");
  EXPECT_TRUE(contains(error_message([&] { io::read_color_png(dir / "text.png"); }), "not a PNG file"));
  ColorImage c(64, 64, Rgb8{1, 2, 3});
  for (std::size_t i = 0; i < c.size(); ++i) c.pixels[i][0] = std::uint8_t(i * 7);
  io::write_color_png(dir / "ok.png", c);
  std::string bytes;
  {
    std::ifstream in(dir / "ok.png", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  test::write_bytes(dir / "cut.png", bytes.substr(0, bytes.size() / 2));
  const std::string msg = error_message([&] { io::read_color_png(dir / "cut.png"); });
  EXPECT_TRUE(contains(msg, "cut.png: cannot decode PNG")) << msg;
  EXPECT_THROW(io::write_color_png(dir / "empty.png", ColorImage{}), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir / "empty.png"));
}

TEST(Png, ReadsTumDepthAndColour) {
  RPK_REQUIRE_SHARED_DATA(dir, "tum_rgbd_samples/slambook2_ch7");
  // Ground truth read once with OpenCV (cv2.IMREAD_UNCHANGED).
  const DepthImage16 d = io::read_depth_png(dir / "1_depth.png");
  ASSERT_EQ(d.width, 640);
  ASSERT_EQ(d.height, 480);
  EXPECT_EQ(d.at(320, 240), 8026);
  std::size_t valid = 0;
  std::uint16_t max_depth = 0;
  for (auto v : d.pixels) valid += v > 0, max_depth = std::max(max_depth, v);
  EXPECT_EQ(valid, 204859u);
  EXPECT_EQ(max_depth, 42819);
  const ColorImage c = io::read_color_png(dir / "1.png");
  ASSERT_EQ(c.width, 640);
  EXPECT_EQ(c.at(200, 100), (Rgb8{151, 131, 135}));
}
