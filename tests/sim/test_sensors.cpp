// Sensors on analytic shapes: rendered depth of a plane, a sphere and a box matches the geometry
// within the documented noise model; the scanner leaves occlusion shadows where the projector is
// blocked.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <set>
#include <thread>

#include "rpk/core/parallel.hpp"

#include "rpk/sim/primitives.hpp"
#include "rpk/sim/raycast_scene.hpp"
#include "rpk/sim/rgbd_camera.hpp"
#include "rpk/sim/structured_light_scanner.hpp"

using namespace rpk;
using namespace rpk::sim;

namespace {

Isometry3d translation(double x, double y, double z) {
  Isometry3d T = Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

SceneObject posed(const Isometry3d& T, int instance_id = -1, int class_id = -1) {
  SceneObject o;
  o.T_scene_model = T;
  o.instance_id = instance_id;
  o.class_id = class_id;
  return o;
}

RgbdCameraSettings small_camera() {
  RgbdCameraSettings s;
  s.intrinsics = PinholeCamera{.width = 160, .height = 120, .fx = 150.0, .fy = 150.0, .cx = 79.5, .cy = 59.5};
  return s;
}

}  // namespace

TEST(RaycastScene, RayHitsBoxFaceWithOutwardNormalAndObjectIds) {
  RaycastScene scene;
  SceneObject o;
  o.instance_id = 7;
  o.class_id = 3;
  o.T_scene_model = translation(0, 0, 2);
  const int id = scene.add(make_box({1, 1, 1}), o);
  Ray r;
  r.origin = {0.1f, -0.2f, 0};
  r.direction = {0, 0, 1};
  const RayHit h = scene.cast(r);
  ASSERT_TRUE(h.hit());
  EXPECT_EQ(h.object, id);
  EXPECT_EQ(scene.object(h.object).instance_id, 7);
  EXPECT_NEAR(h.distance, 1.5f, 1e-5f);
  EXPECT_NEAR(h.normal.z(), -1.0f, 1e-6f);
  r.direction = {0, 1, 0};
  EXPECT_FALSE(scene.cast(r).hit());
  // Moving the object moves the hit.
  scene.set_pose(id, translation(0, 0, 3));
  r.direction = {0, 0, 1};
  EXPECT_NEAR(scene.cast(r).distance, 2.5f, 1e-5f);
}

// Embree must not cap the process at one TBB thread (it does when its device is made with "threads=N"):
// after a ray cast, two chunks that each wait for the other to start finish only on two threads.
TEST(RaycastScene, LeavesParallelForItsThreads) {
  if (std::thread::hardware_concurrency() < 2) GTEST_SKIP() << "needs two hardware threads";
  RaycastScene scene;
  scene.add(make_box({1, 1, 1}), posed(translation(0, 0, 2)));
  Ray r;
  r.direction = {0, 0, 1};
  ASSERT_TRUE(scene.cast(r).hit());  // the BVH is built by now
  std::atomic<int> started{0};
  std::mutex m;
  std::set<std::thread::id> threads;
  parallel_for(
      2,
      [&](std::size_t, std::size_t) {
        {
          std::lock_guard<std::mutex> lock(m);
          threads.insert(std::this_thread::get_id());
        }
        ++started;
        const auto t0 = std::chrono::steady_clock::now();
        while (started.load() < 2 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10)) std::this_thread::yield();
      },
      ParallelSettings{2, 1});
  EXPECT_EQ(threads.size(), 2u) << "parallel_for ran on one thread after a ray cast";
}

TEST(RgbdCamera, PlaneDepthFollowsTheNoiseModel) {
  RaycastScene scene;
  scene.add(make_box({20, 20, 0.1}), posed(translation(0, 0, 2.05)));  // front face at z = 2
  auto s = small_camera();
  const RgbdFrame f = render_rgbd(scene, Isometry3d::Identity(), s);
  const double sigma = depth_noise_sigma(s.noise, 2.0);
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < f.depth.size(); ++i) {
    ASSERT_NEAR(f.true_depth.pixels[i], 2.0f, 1e-5f);
    const double z = f.depth.pixels[i];
    ASSERT_GT(z, 0.0);
    const double units = z / s.noise.depth_unit;
    EXPECT_NEAR(units, std::round(units), 1e-3);  // quantized
    sum += z - 2.0;
    sum2 += (z - 2.0) * (z - 2.0);
    ++n;
  }
  const double mean = sum / double(n), sd = std::sqrt(sum2 / double(n) - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * sigma / std::sqrt(double(n)) + s.noise.depth_unit);
  EXPECT_NEAR(sd, std::sqrt(sigma * sigma + s.noise.depth_unit * s.noise.depth_unit / 12.0), 0.1 * sigma);
  // Colour: headlight Lambert on albedo 0.7, brightest at the centre.
  EXPECT_GT(f.color.at(80, 60)[0], f.color.at(0, 0)[0]);
  EXPECT_NEAR(f.color.at(80, 60)[0], 255 * 0.7, 2.0);
}

TEST(RgbdCamera, SphereDepthMatchesRaySphereIntersection) {
  RaycastScene scene;
  const double r = 0.4, D = 1.5;
  scene.add(make_sphere(r, 64, 128), posed(translation(0.05, -0.03, D)));
  auto s = small_camera();
  s.noise.enabled = false;
  s.noise.max_incidence_angle = M_PI / 2;
  s.noise.edge_jump = 10.0;
  const RgbdFrame f = render_rgbd(scene, Isometry3d::Identity(), s);
  const Eigen::Vector3d c(0.05, -0.03, D);
  std::size_t hits = 0, expected_hits = 0;
  for (int v = 0; v < f.depth.height; ++v)
    for (int u = 0; u < f.depth.width; ++u) {
      const Eigen::Vector3d d = pixel_ray(s.intrinsics, u, v);
      const double b = d.dot(c), disc = b * b - (c.squaredNorm() - r * r);
      if (disc > 1e-4) {  // clearly inside the silhouette
        ++expected_hits;
        const double t = b - std::sqrt(disc);
        ASSERT_GT(f.true_depth.at(u, v), 0.0f);
        // The mesh is inscribed: facets lie at most r (1 - cos 2 deg) < 0.25 mm inside the sphere along
        // the normal, which the ray sees stretched by 1 / cos(incidence).
        const Eigen::Vector3d normal = (t * d - c).normalized();
        const double tol = 2.5e-4 / std::max(0.05, -normal.dot(d)) + 1e-5;
        if (-normal.dot(d) > 0.2) {
          EXPECT_NEAR(f.true_depth.at(u, v), t * d.z(), tol) << u << "," << v;
        }
        EXPECT_GE(f.true_depth.at(u, v), t * d.z() - 1e-5);  // never in front of the true surface
        EXPECT_NEAR(f.depth.at(u, v), f.true_depth.at(u, v), 0.51 * s.noise.depth_unit);  // noise off: quantization only
      }
      if (f.true_depth.at(u, v) > 0) ++hits;
    }
  EXPECT_GT(expected_hits, 1000u);
  EXPECT_NEAR(double(hits), double(expected_hits), 0.05 * double(expected_hits));
}

TEST(RgbdCamera, GrazingAnglesAndDepthEdgesLoseReturns) {
  auto s = small_camera();
  // A wall turned 70 degrees about y: incidence varies across the image; returns beyond 78 deg are lost.
  {
    RaycastScene scene;
    Isometry3d T = translation(0, 0, 3);
    T.linear() = Eigen::AngleAxisd(70.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    scene.add(make_box({20, 20, 0.01}), posed(T));
    auto grazing = s;
    grazing.noise.edge_jump = 100.0;  // steep slopes also trip the discontinuity rule; isolate the angle rule
    const Eigen::Vector3d n = T.linear() * Eigen::Vector3d::UnitZ();
    const RgbdFrame f = render_rgbd(scene, Isometry3d::Identity(), grazing);
    std::size_t lost = 0, kept = 0;
    const double cos_max = std::cos(s.noise.max_incidence_angle);
    for (int v = 0; v < f.depth.height; ++v)
      for (int u = 0; u < f.depth.width; ++u) {
        if (f.true_depth.at(u, v) <= 0 || f.true_depth.at(u, v) > 8) continue;
        const double c = std::abs(n.dot(pixel_ray(s.intrinsics, u, v)));
        if (c < cos_max - 0.01) {
          EXPECT_EQ(f.depth.at(u, v), 0.0f) << u << "," << v;
          ++lost;
        } else if (c > cos_max + 0.01) {
          EXPECT_GT(f.depth.at(u, v), 0.0f) << u << "," << v;
          ++kept;
        }
      }
    EXPECT_GT(lost, 500u);
    EXPECT_GT(kept, 500u);
  }
  // A box in front of a wall: the wall pixels next to the box silhouette are dropped, the box's stay.
  {
    RaycastScene scene;
    scene.add(make_box({10, 10, 0.1}), posed(translation(0, 0, 3.05)));
    scene.add(make_box({0.5, 0.5, 0.5}), posed(translation(0, 0, 1.75), 1));
    const RgbdFrame f = render_rgbd(scene, Isometry3d::Identity(), s);
    int first_wall = -1;
    for (int u = 80; u < 160; ++u)
      if (f.instance.at(u, 60) == -1) {
        first_wall = u;
        break;
      }
    ASSERT_GT(first_wall, 80);
    EXPECT_EQ(f.depth.at(first_wall, 60), 0.0f);       // far side of the edge
    EXPECT_GT(f.depth.at(first_wall - 1, 60), 0.0f);   // near side kept
    EXPECT_GT(f.depth.at(first_wall + 2, 60), 0.0f);   // wall away from the edge kept
  }
}

TEST(RgbdCamera, SameSeedSameImageAnyThreadCount) {
  RaycastScene scene;
  scene.add(make_sphere(0.3), posed(translation(0, 0, 1)));
  auto s = small_camera();
  s.parallel.num_threads = 1;
  const auto a = render_rgbd(scene, Isometry3d::Identity(), s, 3);
  s.parallel.num_threads = 2;
  const auto b = render_rgbd(scene, Isometry3d::Identity(), s, 3);
  EXPECT_EQ(a.depth.pixels, b.depth.pixels);
  const auto c = render_rgbd(scene, Isometry3d::Identity(), s, 4);
  EXPECT_NE(a.depth.pixels, c.depth.pixels);
}

TEST(StructuredLight, PointsLieOnTheSurfaceAndShadowsFollowTheProjector) {
  // Floor at z = 0 seen from 1 m above (camera looking down), a 10 cm cube standing on it.
  RaycastScene scene;
  scene.add(make_box({3, 3, 0.1}), posed(translation(0, 0, -0.05), 0));
  scene.add(make_box({0.1, 0.1, 0.1}), posed(translation(0, 0, 0.05), 1, 4));
  StructuredLightSettings s;
  s.camera = PinholeCamera{.width = 200, .height = 150, .fx = 200.0, .fy = 200.0, .cx = 99.5, .cy = 74.5};
  s.projector_in_camera = {0.2, 0, 0};
  Isometry3d T = translation(0, 0, 1);
  T.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const auto scan = scan_structured_light(scene, T, s);
  ASSERT_GT(scan.cloud.size(), 10000u);
  EXPECT_GT(scan.shadowed, 50u);
  const auto& cls = scan.cloud.scalar_field("class");
  const Eigen::Vector3f projector = (T * s.projector_in_camera).cast<float>();
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    const Eigen::Vector3f& p = scan.cloud.positions[i];
    if (scan.cloud.labels[i] == 1) {
      EXPECT_EQ(cls[i], 4.0f);
      EXPECT_NEAR(p.z(), 0.1f, 0.002f);  // the cube's top (sides are invisible from straight above)
      EXPECT_LT(std::abs(p.x()), 0.051f);
    } else {
      EXPECT_NEAR(p.z(), 0.0f, 5 * s.range_sigma);
      // Not in the cube's shadow: the segment from the projector to the point misses the cube.
      const Eigen::Vector3f d = (p - projector);
      const float t = (0.1f - projector.z()) / d.z();  // where the segment crosses the cube's top plane
      const Eigen::Vector3f q = projector + t * d;
      const bool through_top = std::abs(q.x()) < 0.049f && std::abs(q.y()) < 0.049f;
      EXPECT_FALSE(through_top) << p.transpose();
    }
  }
}
