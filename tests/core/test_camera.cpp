#include <gtest/gtest.h>

#include "rpk/core/camera.hpp"
#include "rpk/core/error.hpp"

using namespace rpk;

TEST(Camera, ProjectBackProjectRoundTripWithDistortion) {
  const PinholeCamera cam = PinholeCamera::tum_fr1();
  for (double u : {10.0, 320.0, 600.0})
    for (double v : {15.0, 240.0, 470.0}) {
      const Eigen::Vector3d p = cam.back_project(u, v, 2.0);
      const auto uv = cam.project(p);
      ASSERT_TRUE(uv);
      EXPECT_NEAR(uv->x(), u, 1e-3);
      EXPECT_NEAR(uv->y(), v, 1e-3);
    }
  EXPECT_FALSE(cam.project({0, 0, -1}));
}

TEST(Camera, IclNegativeFocalLengthFlipsY) {
  const PinholeCamera cam = PinholeCamera::icl_nuim();
  const Eigen::Vector3d p = cam.back_project(319.5, 0.0, 1.0);  // top row
  EXPECT_GT(p.y(), 0.0);  // ICL's y axis points up in the image
}

TEST(Camera, DepthImageBackProjectionIsExact) {
  PinholeCamera cam{4, 3, 100, 100, 1.5, 1.0};
  DepthImage16 depth(4, 3, 5000);  // 1 m everywhere at TUM scale
  depth.at(0, 0) = 0;               // missing
  ColorImage color(4, 3, Rgb8{255, 0, 0});
  PointCloud c = back_project(depth, cam, {}, &color);
  EXPECT_EQ(c.size(), 11u);
  EXPECT_TRUE(c.has_colors());
  for (const auto& p : c.positions) EXPECT_FLOAT_EQ(p.z(), 1.0f);
  BackProjectSettings organized;
  organized.organized = true;
  PointCloud o = back_project(depth, cam, organized);
  EXPECT_TRUE(o.is_organized());
  EXPECT_TRUE(std::isnan(o.positions[0].x()));
  EXPECT_FLOAT_EQ(o.positions[4 * 1 + 1].x(), float((1 - 1.5) / 100.0));
  DepthImage16 wrong(5, 3);
  EXPECT_THROW(back_project(wrong, cam), InvalidArgument);
}

TEST(Camera, ProjectCloudLandsOnPixels) {
  PinholeCamera cam = PinholeCamera::kinect_default();
  PointCloud c;
  c.positions = {{0, 0, 2}, {0.2f, 0, 1}, {0, 0, -1}, {100, 0, 1}};
  auto px = project(c, cam);
  ASSERT_EQ(px.size(), 2u);
  EXPECT_NEAR(px[0].u, 319.5, 1e-9);
  EXPECT_NEAR(px[1].u, 319.5 + 105.0, 1e-4);
  EXPECT_EQ(px[1].index, 1u);
}
