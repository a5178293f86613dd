// The bin scene: parts settle without interpenetrating, every labelled scanner point lies on its
// part's posed mesh, visibility agrees with what the scanner saw, and the same seed repeats exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "rpk/sim/bin_scene.hpp"
#include "rpk/sim/convex_hull.hpp"
#include "rpk/sim/mesh_tools.hpp"

using namespace rpk;
using namespace rpk::sim;

namespace {

// Closest point on triangle (a, b, c) to p (Ericson, "Real-Time Collision Detection", 5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double den = 1.0 / (va + vb + vc);
  return a + ab * (vb * den) + ac * (vc * den);
}

double distance_to_mesh(const TriangleMesh& m, const Eigen::Vector3d& p) {
  double best = 1e30;
  for (const auto& t : m.triangles)
    best = std::min(best, (p - closest_on_triangle(p, m.vertices[t[0]].cast<double>(), m.vertices[t[1]].cast<double>(),
                                                   m.vertices[t[2]].cast<double>()))
                              .squaredNorm());
  return std::sqrt(best);
}

BinSettings small_bin(std::uint64_t seed) {
  BinSettings s;
  s.part_count = 8;
  s.bin_size = {0.16, 0.13, 0.10};  // crowded, so parts land on each other
  s.seed = seed;
  s.scanner.camera = PinholeCamera{.width = 320, .height = 240, .fx = 300.0, .fy = 300.0, .cx = 159.5, .cy = 119.5};
  s.rgbd.intrinsics = PinholeCamera{.width = 320, .height = 240, .fx = 285.0, .fy = 285.0, .cx = 159.5, .cy = 119.5};
  s.visibility_samples = 300;
  return s;
}

const PartModel& model_of(const BinScene& bin, const std::string& type) {
  return *std::find_if(bin.models.begin(), bin.models.end(), [&](const PartModel& m) { return m.name == type; });
}

}  // namespace

class BinSceneTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { bin_ = new BinScene(simulate_bin(small_bin(11))); }
  static void TearDownTestSuite() { delete bin_; }
  static BinScene* bin_;
};
BinScene* BinSceneTest::bin_ = nullptr;

TEST_F(BinSceneTest, PartsComeToRestInsideTheBin) {
  const BinScene& bin = *bin_;
  EXPECT_TRUE(bin.at_rest) << "steps " << bin.physics_steps;
  ASSERT_EQ(bin.parts.size(), 8u);
  const auto& size = bin.settings.bin_size;
  for (const auto& p : bin.parts) {
    const auto box = bounding_box(transformed(model_of(bin, p.type).mesh, p.T_scene_model));
    EXPECT_GT(box.min.z(), -0.002f) << p.type;
    EXPECT_LT(box.max.z(), 0.5f * float(size.z()) + 0.1f) << p.type;  // settled low, not floating
    EXPECT_GT(box.min.x(), -0.5f * float(size.x()) - 0.002f);
    EXPECT_LT(box.max.x(), 0.5f * float(size.x()) + 0.002f);
    EXPECT_GT(box.min.y(), -0.5f * float(size.y()) - 0.002f);
    EXPECT_LT(box.max.y(), 0.5f * float(size.y()) + 0.002f);
  }
}

namespace {
// Deepest point of any part's surface samples inside another part's convex hull (the collision
// shape) [m, negative = penetration], and the number of part pairs closer than 3 mm.
struct Contacts {
  double deepest = 0;
  int touching_pairs = 0;
};
Contacts contacts(const BinScene& bin, const std::vector<BinPart>& parts) {
  Contacts c;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const auto samples = sample_surface(model_of(bin, parts[i].type).mesh, 400, 5 + i);
    for (std::size_t j = 0; j < parts.size(); ++j) {
      if (i == j) continue;
      const ConvexHull hull = convex_hull(model_of(bin, parts[j].type).mesh.vertices);
      const Isometry3d T_j_i = parts[j].T_scene_model.inverse() * parts[i].T_scene_model;
      double closest = 1e9;
      for (const auto& q : samples.positions) closest = std::min(closest, hull_signed_distance(hull, T_j_i * q.cast<double>()));
      c.deepest = std::min(c.deepest, closest);
      if (i < j && closest < 0.003) ++c.touching_pairs;
    }
  }
  return c;
}
}  // namespace

TEST_F(BinSceneTest, PartsTouchButDoNotInterpenetrate) {
  const BinScene& bin = *bin_;
  const Contacts c = contacts(bin, bin.parts);
  EXPECT_GE(c.touching_pairs, 2);  // the check below is not vacuous: parts rest on each other
  EXPECT_GT(c.deepest, -0.002) << "a surface point lies " << -c.deepest << " m inside another part's hull";
  // Negative control: drop part 1 onto part 0's pose and the check sees it.
  auto moved = bin.parts;
  moved[1].T_scene_model = moved[0].T_scene_model;
  EXPECT_LT(contacts(bin, moved).deepest, -0.002);
}

TEST_F(BinSceneTest, LabelledPointsLieOnTheirPartsPosedMesh) {
  const BinScene& bin = *bin_;
  const auto& cloud = bin.scan.cloud;
  ASSERT_TRUE(cloud.has_labels());
  ASSERT_TRUE(cloud.has_scalar_field("class"));
  std::vector<TriangleMesh> posed;
  for (const auto& p : bin.parts) posed.push_back(transformed(model_of(bin, p.type).mesh, p.T_scene_model));
  std::size_t checked = 0, part_points = 0;
  double worst = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int label = cloud.labels[i];
    if (label <= 0) continue;
    ++part_points;
    ASSERT_LE(label, int(bin.parts.size()));
    EXPECT_EQ(int(cloud.scalar_field("class")[i]), bin.parts[std::size_t(label - 1)].class_id);
    if (i % 7 != 0) continue;
    worst = std::max(worst, distance_to_mesh(posed[std::size_t(label - 1)], cloud.positions[i].cast<double>()));
    ++checked;
  }
  EXPECT_GT(part_points, 800u);
  EXPECT_GT(checked, 200u);
  EXPECT_LT(worst, 6 * bin.settings.scanner.range_sigma + 1e-4);
}

TEST_F(BinSceneTest, VisibilityAgreesWithTheScan) {
  const BinScene& bin = *bin_;
  std::vector<std::size_t> points(bin.parts.size() + 1, 0);
  for (auto l : bin.scan.cloud.labels)
    if (l > 0) ++points[std::size_t(l)];
  double best = 0;
  for (const auto& p : bin.parts) {
    EXPECT_GE(p.visibility, 0.0);
    EXPECT_LE(p.visibility, 1.0);
    best = std::max(best, p.visibility);
    if (p.visibility == 0.0) {
      EXPECT_LT(points[std::size_t(p.instance_id)], 20u) << p.type;
    }
    if (points[std::size_t(p.instance_id)] > 200) {
      EXPECT_GT(p.visibility, 0.02) << p.type;
    }
  }
  EXPECT_GT(best, 0.25);  // a part on top shows a good part of its surface
  // Depth image agrees with the scan geometry: the floor of the bin is at camera_height.
  const auto& d = bin.rgbd.depth;
  std::size_t floor_pixels = 0;
  for (int v = 0; v < d.height; ++v)
    for (int u = 0; u < d.width; ++u)
      if (bin.rgbd.object.at(u, v) == 0 && d.at(u, v) > 0 && std::abs(d.at(u, v) - bin.settings.camera_height) < 0.01) ++floor_pixels;
  EXPECT_GT(floor_pixels, 1000u);
}

TEST(BinScene, SameSeedSamePosesOtherSeedOtherPoses) {
  BinSettings s = small_bin(3);
  s.part_count = 3;
  const BinScene a = simulate_bin(s), b = simulate_bin(s);
  ASSERT_EQ(a.parts.size(), b.parts.size());
  for (std::size_t i = 0; i < a.parts.size(); ++i) EXPECT_EQ(a.parts[i].T_scene_model.matrix(), b.parts[i].T_scene_model.matrix());
  EXPECT_EQ(a.scan.cloud.positions, b.scan.cloud.positions);
  EXPECT_EQ(a.rgbd.depth.pixels, b.rgbd.depth.pixels);
  s.seed = 4;
  const BinScene c = simulate_bin(s);
  EXPECT_NE(a.parts[0].T_scene_model.matrix(), c.parts[0].T_scene_model.matrix());
}
