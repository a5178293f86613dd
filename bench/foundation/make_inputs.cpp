// Benchmark inputs for bench/run_all.sh, written by rpk's own writers as binary PLY and binary PCD
// (positions only, so every tool reads the same bytes):
//   rpk_bench_make_inputs generate N OUT_STEM [SEED]   synthetic room: N points on a floor, two walls and
//                                                     random spheres, cylinders and tilted rectangles,
//                                                     Gaussian noise, shuffled; deterministic for a seed
//   rpk_bench_make_inputs convert IN OUT_STEM          a real scan: read with rpk, drop non-finite points
// Writes OUT_STEM.ply and OUT_STEM.pcd and prints one JSON line {"points": n, "diagonal": d} to stdout.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "rpk/core/point_cloud.hpp"
#include "rpk/core/random.hpp"
#include "rpk/io/point_cloud_io.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

// One sampled surface: its area (for allocating points) and a sampler of a uniform point on it.
struct Surface {
  enum class Kind { rectangle, sphere, cylinder } kind;
  rpk::Vector3d origin = rpk::Vector3d::Zero();  // rectangle corner / sphere centre / cylinder base centre
  rpk::Vector3d u = rpk::Vector3d::Zero();       // rectangle edge vectors
  rpk::Vector3d v = rpk::Vector3d::Zero();
  double radius = 0, height = 0;
  static Surface rectangle(const rpk::Vector3d& corner, const rpk::Vector3d& edge_u, const rpk::Vector3d& edge_v) {
    Surface s{Kind::rectangle};
    s.origin = corner, s.u = edge_u, s.v = edge_v;
    return s;
  }
  static Surface sphere(const rpk::Vector3d& centre, double r) {
    Surface s{Kind::sphere};
    s.origin = centre, s.radius = r;
    return s;
  }
  static Surface cylinder(const rpk::Vector3d& base_centre, double r, double h) {
    Surface s{Kind::cylinder};
    s.origin = base_centre, s.radius = r, s.height = h;
    return s;
  }
  double area() const {
    switch (kind) {
      case Kind::rectangle: return u.cross(v).norm();
      case Kind::sphere: return 4.0 * kPi * radius * radius;
      case Kind::cylinder: return 2.0 * kPi * radius * height;
    }
    return 0.0;
  }
  rpk::Vector3d sample(rpk::Rng& rng) const {
    switch (kind) {
      case Kind::rectangle: {
        const double a = rng.uniform();  // one draw per statement: argument evaluation order is unspecified
        const double b = rng.uniform();
        return origin + a * u + b * v;
      }
      case Kind::sphere: {
        const double z = rng.uniform(-1.0, 1.0);
        const double phi = rng.uniform(0.0, 2.0 * kPi);
        const double r = std::sqrt(1.0 - z * z);
        return origin + radius * rpk::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
      }
      case Kind::cylinder: {
        const double phi = rng.uniform(0.0, 2.0 * kPi);
        const double z = rng.uniform(0.0, height);
        return origin + rpk::Vector3d(radius * std::cos(phi), radius * std::sin(phi), z);
      }
    }
    return origin;
  }
};

// Random vectors drawn x, then y, then z (sequenced statements, so identical with every compiler).
rpk::Vector3d uniform_vector(rpk::Rng& rng, const rpk::Vector3d& lo, const rpk::Vector3d& hi) {
  rpk::Vector3d out;
  for (int i = 0; i < 3; ++i) out[i] = rng.uniform(lo[i], hi[i]);
  return out;
}
rpk::Vector3d normal_vector(rpk::Rng& rng, double sigma) {
  rpk::Vector3d out;
  for (int i = 0; i < 3; ++i) out[i] = rng.normal(0.0, sigma);
  return out;
}

rpk::PointCloud generate_room(std::size_t n, std::uint64_t seed) {
  rpk::Rng rng(seed);
  const double room = 10.0, wall_height = 3.0, noise_sigma = 0.005;  // [m]
  std::vector<Surface> surfaces;
  surfaces.push_back(Surface::rectangle({0, 0, 0}, {room, 0, 0}, {0, room, 0}));
  surfaces.push_back(Surface::rectangle({0, 0, 0}, {room, 0, 0}, {0, 0, wall_height}));
  surfaces.push_back(Surface::rectangle({0, 0, 0}, {0, room, 0}, {0, 0, wall_height}));
  for (int i = 0; i < 6; ++i) {
    const rpk::Vector3d centre = uniform_vector(rng, {1, 1, 0.5}, {9, 9, 2.0});
    const double radius = rng.uniform(0.2, 0.8);
    surfaces.push_back(Surface::sphere(centre, radius));
  }
  for (int i = 0; i < 6; ++i) {
    const rpk::Vector3d base = uniform_vector(rng, {1, 1, 0}, {9, 9, 0});
    const double radius = rng.uniform(0.1, 0.5);
    const double height = rng.uniform(0.5, 2.5);
    surfaces.push_back(Surface::cylinder(base, radius, height));
  }
  for (int i = 0; i < 4; ++i) {
    const rpk::Vector3d a = normal_vector(rng, 1.0).normalized();
    const rpk::Vector3d b = a.unitOrthogonal();
    const rpk::Vector3d corner = uniform_vector(rng, {1, 1, 0.2}, {8, 8, 2.0});
    const double length_a = rng.uniform(1.0, 3.0);
    const double length_b = rng.uniform(1.0, 3.0);
    surfaces.push_back(Surface::rectangle(corner, length_a * a, length_b * b));
  }
  double total_area = 0.0;
  for (const auto& s : surfaces) total_area += s.area();

  rpk::PointCloud cloud;
  cloud.positions.reserve(n);
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    const std::size_t count = i + 1 == surfaces.size()
                                  ? n - cloud.size()
                                  : std::min(n - cloud.size(), std::size_t(double(n) * surfaces[i].area() / total_area));
    for (std::size_t j = 0; j < count; ++j) {
      const rpk::Vector3d on_surface = surfaces[i].sample(rng);
      const rpk::Vector3d p = on_surface + normal_vector(rng, noise_sigma);
      cloud.positions.push_back(p.cast<float>());
    }
  }
  // Fisher-Yates with our own Rng (std::shuffle's algorithm differs between standard libraries).
  for (std::size_t i = cloud.size(); i > 1; --i) {
    const std::size_t j = std::size_t(rng.uniform_int(0, std::int64_t(i - 1)));
    std::swap(cloud.positions[i - 1], cloud.positions[j]);
  }
  return cloud;
}

void write_both(const rpk::PointCloud& cloud, const std::string& stem) {
  rpk::io::WriteCloudSettings settings;
  settings.encoding = rpk::io::Encoding::binary_little_endian;
  rpk::io::write_point_cloud(stem + ".ply", cloud, settings);
  rpk::io::write_point_cloud(stem + ".pcd", cloud, settings);
  std::printf("{\"points\": %zu, \"diagonal\": %.6g}\n", cloud.size(), double(rpk::bounding_box(cloud).diagonal()));
}

int usage() {
  std::fprintf(stderr,
               "usage: rpk_bench_make_inputs generate N OUT_STEM [SEED]\n"
               "       rpk_bench_make_inputs convert IN OUT_STEM\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) return usage();
  const std::string mode = argv[1];
  try {
    if (mode == "generate") {
      const long n = std::atol(argv[2]);
      if (n <= 0) return usage();
      const std::uint64_t seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 20261213;
      write_both(generate_room(std::size_t(n), seed), argv[3]);
    } else if (mode == "convert") {
      const rpk::PointCloud scan = rpk::io::read_point_cloud(argv[2]);
      write_both(rpk::PointCloud(rpk::remove_non_finite(scan).positions), argv[3]);
    } else {
      return usage();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rpk_bench_make_inputs: %s\n", e.what());
    return 1;
  }
  return 0;
}
