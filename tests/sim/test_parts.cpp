// Parametric parts: closed, outward meshes with the volumes their dimensions imply.
#include <gtest/gtest.h>

#include <cmath>

#include "rpk/core/error.hpp"
#include "rpk/sim/convex_hull.hpp"
#include "rpk/sim/mesh_tools.hpp"
#include "rpk/sim/parts.hpp"
#include "rpk/sim/primitives.hpp"

using namespace rpk;
using namespace rpk::sim;

namespace {
double ngon_area(int n, double r) { return 0.5 * n * r * r * std::sin(2 * M_PI / n); }
double hexagon_area(double across_flats) { return 2.0 * std::sqrt(3.0) * 0.25 * across_flats * across_flats; }
}  // namespace

TEST(Parts, EveryBuiltinPartIsWatertightAndOutward) {
  const auto parts = builtin_parts();
  ASSERT_EQ(parts.size(), builtin_part_names().size());
  for (std::size_t i = 0; i < parts.size(); ++i) {
    SCOPED_TRACE(parts[i].name);
    EXPECT_EQ(parts[i].class_id, int(i));
    const auto c = check_closedness(parts[i].mesh);
    EXPECT_TRUE(c.watertight()) << "boundary " << c.boundary_edges << " non-manifold " << c.non_manifold_edges
                                << " degenerate " << c.degenerate_triangles;
    EXPECT_GT(signed_volume(parts[i].mesh), 0.0);
    // Every part fits in a 15 cm cube (metres, not millimetres).
    EXPECT_LT(bounding_box(parts[i].mesh).diagonal(), 0.15f);
  }
}

TEST(Parts, VolumesMatchTheirDimensions) {
  WasherSettings w;
  EXPECT_NEAR(signed_volume(make_washer(w)),
              (ngon_area(w.segments, w.outer_radius) - ngon_area(w.segments, w.inner_radius)) * w.thickness, 1e-12);
  HexNutSettings n;
  EXPECT_NEAR(signed_volume(make_hex_nut(n)), (hexagon_area(n.across_flats) - ngon_area(n.segments, n.hole_radius)) * n.thickness,
              1e-11);
  ShaftSettings s;
  double v = 0;
  for (const auto& st : s.steps) v += ngon_area(s.segments, st.radius) * st.length;
  EXPECT_NEAR(signed_volume(make_shaft(s)), v, 1e-11);
  LBracketSettings l;
  EXPECT_NEAR(signed_volume(make_l_bracket(l)),
              (l.base_length * l.thickness + (l.upright_height - l.thickness) * l.thickness) * l.width, 1e-11);
  FlangeSettings f;
  const double flange_area = M_PI * (f.outer_radius * f.outer_radius - f.bore_radius * f.bore_radius) -
                             f.bolt_count * M_PI * f.bolt_hole_radius * f.bolt_hole_radius;
  EXPECT_NEAR(signed_volume(make_flange(f)), flange_area * f.thickness, 0.03 * flange_area * f.thickness);
  PipeElbowSettings e;  // Pappus: section area x centre-line length
  const double elbow = M_PI * (e.outer_radius * e.outer_radius - e.inner_radius * e.inner_radius) * e.bend_radius * e.bend_angle;
  EXPECT_NEAR(signed_volume(make_pipe_elbow(e)), elbow, 0.05 * elbow);
  HexBoltSettings b;
  EXPECT_NEAR(signed_volume(make_hex_bolt(b)),
              hexagon_area(b.across_flats) * b.head_height + ngon_area(b.segments, b.shank_radius) * b.shank_length, 1e-11);
}

TEST(Parts, SimilarPairsDifferOnlyInOneDimension) {
  const auto nut = builtin_part("hex_nut"), thin = builtin_part("thin_nut");
  const auto bn = bounding_box(nut.mesh), bt = bounding_box(thin.mesh);
  EXPECT_NEAR(bn.extent().x(), bt.extent().x(), 1e-6);
  EXPECT_NEAR(bn.extent().y(), bt.extent().y(), 1e-6);
  EXPECT_GT(bn.extent().z(), 1.5f * bt.extent().z());
  const auto a = builtin_part("shaft"), b = builtin_part("stepped_shaft");
  EXPECT_GT(bounding_box(b.mesh).extent().z(), bounding_box(a.mesh).extent().z());
  EXPECT_NEAR(bounding_box(a.mesh).extent().x(), bounding_box(b.mesh).extent().x(), 1e-6);
}

TEST(Parts, BadSettingsThrowNamingTheField) {
  FlangeSettings f;
  f.bolt_count = 2;
  EXPECT_THROW(make_flange(f), InvalidArgument);
  WasherSettings w;
  w.inner_radius = 0.02;
  try {
    make_washer(w);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("inner_radius"), std::string::npos);
  }
  EXPECT_THROW(builtin_part("sprocket"), InvalidArgument);
}

TEST(Primitives, SphereBoxCapsuleAreClosed) {
  for (const auto& m : {make_box({0.1, 0.2, 0.3}), make_sphere(0.5), make_cylinder(0.1, 0.4), make_capsule(0.2, 1.0)})
    EXPECT_TRUE(check_closedness(m).watertight());
  EXPECT_NEAR(signed_volume(make_box({0.1, 0.2, 0.3})), 0.006, 1e-9);
  EXPECT_NEAR(signed_volume(make_sphere(0.5, 48, 96)), 4.0 / 3.0 * M_PI * 0.125, 0.01 * 4.0 / 3.0 * M_PI * 0.125);
}

TEST(MeshTools, SurfaceSamplesLieOnTheSurface) {
  const auto sphere = make_sphere(0.3, 32, 64);
  const auto pts = sample_surface(sphere, 2000, 7);
  ASSERT_EQ(pts.size(), 2000u);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_NEAR(pts.positions[i].norm(), 0.3f, 0.003f);
    EXPECT_GT(pts.normals[i].dot(pts.positions[i].normalized()), 0.99f);
  }
}

TEST(ConvexHull, CubeHullSignedDistances) {
  const auto cube = make_box({2, 2, 2});
  const auto hull = convex_hull(cube.vertices);
  EXPECT_EQ(hull.planes.size(), 6u);
  EXPECT_NEAR(hull_signed_distance(hull, {0, 0, 0}), -1.0, 1e-6);
  EXPECT_NEAR(hull_signed_distance(hull, {0.5, 0, 0}), -0.5, 1e-6);
  EXPECT_NEAR(hull_signed_distance(hull, {3, 0, 0}), 2.0, 1e-6);
}
