// Google Benchmark kernels of rpk::registration on an in-code scene (a bumpy closed surface, two partial
// views 30 deg apart): point-to-plane ICP, GICP, FPFH, RANSAC. Peer comparisons on real pairs are run by
// run.sh (bench_registration_pairs + open3d_registration.py).
#include <cmath>
#include <map>

#include <benchmark/benchmark.h>

#include "rpk/core/random.hpp"
#include "rpk/features/fpfh.hpp"
#include "rpk/registration/global_ransac.hpp"
#include "rpk/registration/icp.hpp"

namespace reg = rpk::registration;

namespace {

rpk::PointCloud blob(std::size_t n, double view_angle, std::uint64_t seed) {
  rpk::Rng rng(seed);
  rpk::PointCloud c;
  const Eigen::Vector3d v(std::cos(view_angle), std::sin(view_angle), 0.2);
  auto point = [](double th, double ph) {
    const double r = 1.0 + 0.12 * std::sin(3 * th) * std::cos(4 * ph) + 0.08 * std::cos(5 * th + ph);
    return Eigen::Vector3d(r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph), r * std::cos(th));
  };
  while (c.size() < n) {
    const double th = std::acos(rng.uniform(-1, 1)), ph = rng.uniform(0, 2 * M_PI);
    const Eigen::Vector3d p = point(th, ph);
    if (p.dot(v.normalized()) < -0.2) continue;
    const double h = 1e-5;
    Eigen::Vector3d n = ((point(th + h, ph) - point(th - h, ph)).cross(point(th, ph + h) - point(th, ph - h)));
    if (n.norm() < 1e-12) continue;
    n.normalize();
    if (n.dot(p) < 0) n = -n;
    c.positions.push_back((p + Eigen::Vector3d(rng.normal(0, 0.002), rng.normal(0, 0.002), rng.normal(0, 0.002))).cast<float>());
    c.normals.push_back(n.cast<float>());
  }
  return c;
}

struct Scene {
  rpk::PointCloud source, target;
  Scene(std::size_t n) {
    target = blob(n, 0.0, 1);
    rpk::Isometry3d T = rpk::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    T.translation() << 0.05, -0.03, 0.02;
    source = rpk::transformed(blob(n, 0.5, 2), T.inverse());
  }
};

const Scene& scene(std::size_t n) {
  static std::map<std::size_t, Scene> scenes;
  auto it = scenes.find(n);
  if (it == scenes.end()) it = scenes.emplace(n, Scene(n)).first;
  return it->second;
}

void run_icp(benchmark::State& state, reg::IcpCost cost) {
  const Scene& s = scene(std::size_t(state.range(0)));
  reg::IcpSettings is;
  is.cost = cost;
  is.max_correspondence_distance = 0.15;
  for (auto _ : state) benchmark::DoNotOptimize(reg::icp(s.source, s.target, is));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_PointToPlaneIcp(benchmark::State& state) { run_icp(state, reg::IcpCost::point_to_plane); }
void BM_Gicp(benchmark::State& state) { run_icp(state, reg::IcpCost::generalized); }
void BM_PointToPointIcp(benchmark::State& state) { run_icp(state, reg::IcpCost::point_to_point); }

void BM_Fpfh(benchmark::State& state) {
  const Scene& s = scene(std::size_t(state.range(0)));
  rpk::FpfhSettings fs;
  fs.radius = 0.25f;
  for (auto _ : state) benchmark::DoNotOptimize(rpk::compute_fpfh(s.target, fs));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

}  // namespace

BENCHMARK(BM_PointToPointIcp)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PointToPlaneIcp)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Gicp)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fpfh)->Arg(5000)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
