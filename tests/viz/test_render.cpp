// Tests of the CPU renderer: known points land on hand-computed pixels, the z-buffer keeps the nearest
// surface, presets frame the scene, labels keep their colours, and bad input is handled.
#include <gtest/gtest.h>

#include <cmath>

#include "rpk/core/error.hpp"
#include "rpk/viz/render.hpp"
#include "testing/scenes.hpp"

using namespace rpk;
using namespace rpk::viz;

namespace {
const Rgb8 kWhite{255, 255, 255};

RenderCamera top_ortho(double height_m) {
  RenderCamera cam = look_at({0, 0, 10}, {0, 0, 0}, {0, 1, 0}, Projection::orthographic);
  cam.ortho_height = height_m;
  return cam;
}

RenderSettings small(int w, int h, float point_size = 1.0f) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.point_size = point_size;
  s.shading = false;
  s.color_bar = false;
  return s;
}

CloudLayerRef uniform(const PointCloud& c, Color col, std::string name = {}) {
  CloudLayerRef l;
  l.cloud = &c;
  l.color.mode = ColorBy::uniform;
  l.color.uniform_color = col;
  l.name = std::move(name);
  return l;
}

std::size_t count_non_background(const ColorImage& img) {
  std::size_t n = 0;
  for (const auto& p : img.pixels) n += p != kWhite ? 1 : 0;
  return n;
}
}  // namespace

TEST(Render, OrthographicTopViewPutsPointsOnExpectedPixels) {
  // 101 px over 2 m: 50.5 px per metre, centre pixel (50, 50); image up is world +y.
  PointCloud cloud({Vector3f(0, 0, 0), Vector3f(0.5f, 0.5f, 0), Vector3f(-0.8f, 0.2f, 1.0f)});
  const auto r = render_scene({uniform(cloud, {1, 0, 0})}, {}, top_ortho(2.0), small(101, 101));
  EXPECT_EQ(r.points_visible, 3u);
  EXPECT_EQ(count_non_background(r.image), 3u);
  const Rgb8 red{255, 0, 0};
  EXPECT_EQ(r.image.at(50, 50), red);
  EXPECT_EQ(r.image.at(75, 25), red);  // u = 50 + 25.25, v = 50 - 25.25
  EXPECT_EQ(r.image.at(10, 40), red);  // u = 50 - 40.4, v = 50 - 10.1
}

TEST(Render, PerspectiveCameraPutsPointsOnExpectedPixels) {
  RenderCamera cam;  // identity pose: looking along +z, x right, y down
  cam.vertical_fov_deg = 90.0;  // f = 201 / 2 / tan(45 deg) = 100.5 px
  PointCloud cloud({Vector3f(0.1f, -0.2f, 2.0f), Vector3f(-1.0f, 0.5f, 4.0f)});
  const auto r = render_scene({uniform(cloud, {0, 0, 1})}, {}, cam, small(201, 201));
  EXPECT_EQ(r.image.at(105, 90), (Rgb8{0, 0, 255}));  // 100 + 100.5 * 0.05, 100 - 100.5 * 0.1
  EXPECT_EQ(r.image.at(75, 113), (Rgb8{0, 0, 255}));  // 100 - 25.125, 100 + 12.5625
  EXPECT_EQ(count_non_background(r.image), 2u);
}

TEST(Render, SplatDiameterCoversDisk) {
  PointCloud cloud({Vector3f(0, 0, 0)});
  const auto r = render_scene({uniform(cloud, {0, 0, 0})}, {}, top_ortho(2.0), small(101, 101, 5.0f));
  // Disk of radius 2.5 px around (50, 50): 21 pixel centres.
  EXPECT_EQ(count_non_background(r.image), 21u);
  EXPECT_NE(r.image.at(52, 50), kWhite);
  EXPECT_NE(r.image.at(51, 52), kWhite);
  EXPECT_EQ(r.image.at(52, 52), kWhite);
}

TEST(Render, ZBufferKeepsNearestPointWhateverTheOrder) {
  PointCloud near_cloud({Vector3f(0, 0, 1.0f)}), far_cloud({Vector3f(0, 0, -1.0f)});
  const auto a = render_scene({uniform(near_cloud, {1, 0, 0}), uniform(far_cloud, {0, 1, 0})}, {}, top_ortho(2), small(51, 51));
  const auto b = render_scene({uniform(far_cloud, {0, 1, 0}), uniform(near_cloud, {1, 0, 0})}, {}, top_ortho(2), small(51, 51));
  EXPECT_EQ(a.image.at(25, 25), (Rgb8{255, 0, 0}));
  EXPECT_EQ(b.image.at(25, 25), (Rgb8{255, 0, 0}));
}

TEST(Render, MeshIsRasterizedAndOccludesFartherPoints) {
  TriangleMesh quad;  // square [-0.5, 0.5]^2 at z = 0, facing +z
  quad.vertices = {{-0.5f, -0.5f, 0}, {0.5f, -0.5f, 0}, {0.5f, 0.5f, 0}, {-0.5f, 0.5f, 0}};
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  PointCloud below({Vector3f(0, 0, -1)}), outside({Vector3f(0.9f, 0.9f, -1)});
  MeshLayerRef m{&quad, {0.5f, 0.5f, 0.5f}, "quad"};
  const auto r = render_scene({uniform(below, {1, 0, 0}), uniform(outside, {1, 0, 0})}, {m}, top_ortho(2), small(101, 101));
  EXPECT_EQ(r.triangles_drawn, 2u);
  EXPECT_EQ(r.image.at(50, 50), (Rgb8{128, 128, 128}));  // mesh in front of the point below it
  EXPECT_EQ(r.image.at(95, 5), (Rgb8{255, 0, 0}));       // 50 + 0.9 * 50.5 = 95.45, 50 - 45.45
  // The square covers 50.5 px per side: about 51 x 51 pixels plus the visible point.
  const std::size_t n = count_non_background(r.image);
  EXPECT_GE(n, 50u * 50u);
  EXPECT_LE(n, 52u * 52u + 1u);
}

TEST(Render, ShadingDarkensGrazingNormals) {
  PointCloud cloud({Vector3f(-0.5f, 0, 0), Vector3f(0.5f, 0, 0)});
  cloud.normals = {Vector3f(0, 0, 1), Vector3f(1, 0, 0.05f).normalized()};
  RenderSettings s = small(101, 101);
  s.shading = true;
  const auto r = render_scene({uniform(cloud, {1, 1, 1})}, {}, top_ortho(2), s);
  const Rgb8 facing = r.image.at(25, 50), grazing = r.image.at(75, 50);
  EXPECT_EQ(facing, kWhite);
  EXPECT_LT(grazing[0], 100);
  EXPECT_GT(grazing[0], 60);  // ambient 0.3 + 0.7 * 0.05
}

TEST(Render, LabelColoursAreStableAndDistinct) {
  EXPECT_EQ(to_rgb8(label_color(0)), (Rgb8{0, 114, 178}));  // Okabe-Ito blue
  EXPECT_EQ(to_rgb8(label_color(3)), (Rgb8{213, 94, 0}));   // Okabe-Ito vermillion
  EXPECT_EQ(to_rgb8(label_color(-1)), (Rgb8{153, 153, 153}));
  EXPECT_EQ(to_rgb8(label_color(123456)), to_rgb8(label_color(123456)));
  for (int a = 0; a < int(palette_size()); ++a)
    for (int b = a + 1; b < int(palette_size()); ++b) EXPECT_NE(to_rgb8(label_color(a)), to_rgb8(label_color(b)));
  // A rendered labelled point takes its label's colour.
  PointCloud cloud({Vector3f(0, 0, 0)});
  cloud.labels = {5};
  CloudLayerRef l{&cloud, color_spec_from_name("label"), ""};
  const auto r = render_scene({l}, {}, top_ortho(2), small(21, 21));
  EXPECT_EQ(r.image.at(10, 10), to_rgb8(label_color(5)));
}

TEST(Render, ViridisEndsAndScalarColourBar) {
  EXPECT_EQ(to_rgb8(viridis(0.0f)), (Rgb8{68, 1, 84}));
  EXPECT_EQ(to_rgb8(viridis(1.0f)), (Rgb8{253, 231, 37}));
  PointCloud cloud = test::plane_cloud(2000, 1.0f, 3);
  for (std::size_t i = 0; i < cloud.size(); ++i) cloud.positions[i].z() = cloud.positions[i].x();  // z in [-1, 1]
  CloudLayerRef l{&cloud, color_spec_from_name("height"), ""};
  RenderSettings s = small(200, 150, 2.0f);
  s.color_bar = true;
  const auto r = render_scene({l}, {}, fit_view(bounding_box(cloud), ViewPreset::top, 200, 150), s);
  ASSERT_TRUE(r.color_bar_range.has_value());
  EXPECT_NEAR(r.color_bar_range->min, -0.96f, 0.05f);  // 2 % quantile of a uniform [-1, 1]
  EXPECT_NEAR(r.color_bar_range->max, 0.96f, 0.05f);
  EXPECT_EQ(r.color_bar_label, "height z [m]");
}

TEST(Render, FieldAndMissingAttributeErrors) {
  PointCloud cloud({Vector3f(0, 0, 0), Vector3f(1, 0, 0)});
  cloud.scalar_fields["confidence"] = {0.0f, 1.0f};
  CloudLayerRef l{&cloud, color_spec_from_name("field:confidence"), ""};
  l.color.range = ScalarRange{0.0f, 1.0f};
  const auto colors = point_colors(cloud, l.color, *l.color.range);
  EXPECT_EQ(to_rgb8(colors[0]), to_rgb8(viridis(0)));
  EXPECT_EQ(to_rgb8(colors[1]), to_rgb8(viridis(1)));
  EXPECT_THROW(render_scene({{&cloud, color_spec_from_name("label"), ""}}, {}, top_ortho(4), small(20, 20)), InvalidArgument);
  EXPECT_THROW(render_scene({{&cloud, color_spec_from_name("field:nope"), ""}}, {}, top_ortho(4), small(20, 20)), InvalidArgument);
  EXPECT_THROW(color_spec_from_name("rainbow"), InvalidArgument);
}

TEST(Render, FittedPresetsFrameTheWholeBox) {
  const PointCloud cloud = test::box_surface_cloud(3000, Eigen::Vector3f(4.0f, 2.0f, 1.0f), 4);
  for (auto preset : {ViewPreset::front, ViewPreset::top, ViewPreset::iso})
    for (auto projection : {Projection::perspective, Projection::orthographic}) {
      const auto cam = fit_view(bounding_box(cloud), preset, 320, 240, projection);
      const auto r = render_scene({uniform(cloud, {0, 0, 0})}, {}, cam, small(320, 240));
      EXPECT_EQ(r.points_visible, cloud.size()) << int(preset) << " " << int(projection);
      // The picture is not a speck: the box spans a good part of the width or height.
      int umin = 320, umax = -1, vmin = 240, vmax = -1;
      for (int v = 0; v < 240; ++v)
        for (int u = 0; u < 320; ++u)
          if (r.image.at(u, v) != kWhite) { umin = std::min(umin, u); umax = std::max(umax, u); vmin = std::min(vmin, v); vmax = std::max(vmax, v); }
      EXPECT_TRUE(umax - umin > 160 || vmax - vmin > 120) << int(preset) << " " << int(projection);
    }
}

TEST(Render, PresetsFollowTheUpAxis) {
  // With y up, the front view looks along -z... rotated from z-up's +y: image up must be world +y.
  const auto cam = fit_view(AxisAlignedBox{Vector3f(-1, -1, -1), Vector3f(1, 1, 1)}, ViewPreset::front, 100, 100,
                            Projection::orthographic, Vector3d::UnitY());
  const Vector3d image_down = cam.T_world_camera.linear().col(1);
  EXPECT_NEAR((image_down - Vector3d(0, -1, 0)).norm(), 0.0, 1e-9);
  PointCloud top({Vector3f(0, 0.8f, 0)});
  const auto r = render_scene({uniform(top, {0, 0, 0})}, {}, cam, small(100, 100));
  int v_hit = -1;
  for (int v = 0; v < 100; ++v)
    for (int u = 0; u < 100; ++u)
      if (r.image.at(u, v) != kWhite) v_hit = v;
  EXPECT_GE(v_hit, 0);
  EXPECT_LT(v_hit, 30);  // high y is high in the picture
  EXPECT_THROW(fit_view({}, ViewPreset::top, 10, 10, Projection::perspective, Vector3d::Zero()), InvalidArgument);
}

TEST(RenderBadInput, EmptyCloudGivesNotedEmptyPicture) {
  PointCloud empty;
  const auto r = render_scene({uniform(empty, {0, 0, 0})}, {}, fit_view(bounding_box(empty), ViewPreset::iso, 200, 100), small(200, 100));
  EXPECT_TRUE(r.empty());
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes[0].find("empty scene"), std::string::npos);
  EXPECT_GT(count_non_background(r.image), 0u);  // the note is written into the picture
}

TEST(RenderBadInput, NaNPointsAreSkippedAndCounted) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  PointCloud cloud({Vector3f(nan, 0, 0), Vector3f(0, 0, 0), Vector3f(0, nan, 1)});
  const auto r = render_scene({uniform(cloud, {1, 0, 0})}, {}, top_ortho(2), small(51, 51));
  EXPECT_EQ(r.points_non_finite, 2u);
  EXPECT_EQ(r.points_visible, 1u);
  EXPECT_EQ(r.image.at(25, 25), (Rgb8{255, 0, 0}));
  PointCloud all_nan({Vector3f(nan, nan, nan)});
  const auto e = render_scene({uniform(all_nan, {1, 0, 0})}, {}, top_ortho(2), small(120, 60));
  EXPECT_TRUE(e.empty());
  EXPECT_NE(e.notes[0].find("non-finite"), std::string::npos) << e.notes[0];
}

TEST(RenderBadInput, CameraInsideTheCloudDrawsOnlyWhatIsInFront) {
  const PointCloud sphere = test::sphere_cloud(5000, 1.0f, 2);
  RenderCamera cam;  // at the centre, looking along +z
  cam.vertical_fov_deg = 90.0;
  const auto r = render_scene({uniform(sphere, {0, 0, 0})}, {}, cam, small(100, 100));
  std::size_t in_front_in_view = 0;
  for (const auto& p : sphere.positions)
    if (p.z() > 0 && std::abs(p.x()) < p.z() * 1.01f && std::abs(p.y()) < p.z() * 1.01f) ++in_front_in_view;
  EXPECT_GT(r.points_visible, 0u);
  EXPECT_LE(r.points_visible, in_front_in_view);
  EXPECT_GE(r.points_visible, in_front_in_view * 95 / 100);
}

TEST(RenderBadInput, HugeCloudIsDecimatedDeterministicallyAndSaysSo) {
  const PointCloud cloud = test::random_cloud(20000, 1.0f, 9);
  RenderSettings s = small(64, 64);
  s.max_points = 2000;
  const auto cam = fit_view(bounding_box(cloud), ViewPreset::iso, 64, 64);
  const auto a = render_scene({uniform(cloud, {0, 0, 0})}, {}, cam, s);
  const auto b = render_scene({uniform(cloud, {0, 0, 0})}, {}, cam, s);
  EXPECT_NEAR(double(a.points_decimated), 18000.0, 400.0);
  EXPECT_EQ(a.points_decimated, b.points_decimated);
  EXPECT_EQ(a.image.pixels, b.image.pixels);
  bool said = false;
  for (const auto& n : a.notes) said |= n.find("decimated") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(RenderBadInput, BadSettingsThrow) {
  PointCloud cloud({Vector3f(0, 0, 0)});
  EXPECT_THROW(render_scene({uniform(cloud, {0, 0, 0})}, {}, top_ortho(1), small(0, 10)), InvalidArgument);
  EXPECT_THROW(render_scene({uniform(cloud, {0, 0, 0})}, {}, top_ortho(1), small(10, 10, 0.0f)), InvalidArgument);
  CloudLayerRef null_layer;
  EXPECT_THROW(render_scene({null_layer}, {}, top_ortho(1), small(10, 10)), InvalidArgument);
  EXPECT_THROW(look_at({0, 0, 1}, {0, 0, 0}, {0, 0, 1}), InvalidArgument);
}

TEST(RenderCameraJson, EyeTargetAndMatrixForms) {
  const auto cam = parse_render_camera_json(R"({"eye": [0, 0, 10], "target": [0, 0, 0], "up": [0, 1, 0],
                                               "projection": "orthographic", "ortho_height": 2})");
  EXPECT_EQ(cam.projection, Projection::orthographic);
  EXPECT_NEAR(cam.T_world_camera.translation().z(), 10.0, 1e-12);
  EXPECT_NEAR((cam.T_world_camera.linear().col(2) - Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
  const auto m = parse_render_camera_json(R"({"T_world_camera": [[1,0,0,1],[0,1,0,2],[0,0,1,3],[0,0,0,1]], "fov_deg": 60})");
  EXPECT_NEAR(m.T_world_camera.translation().y(), 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.vertical_fov_deg, 60.0);
  EXPECT_THROW(parse_render_camera_json("{", "cam.json"), ParseError);
  EXPECT_THROW(parse_render_camera_json(R"({"eye": [0, 0]})", "cam.json"), ParseError);
  EXPECT_THROW(parse_render_camera_json(R"({"eye": [0,0,1], "target": [0,0,0], "fov_deg": 200})", "cam.json"), ParseError);
}
