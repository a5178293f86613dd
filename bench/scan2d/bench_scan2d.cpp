// Google Benchmark: time per 2D scan match (features of the new scan + matching against the previous
// scan, ICP target built once per reference as in the odometry) for each rpk::scan2d method, on 200
// consecutive scan pairs of the Intel (180 beams) and FR079 (360 beams) logs. Single thread. Counter
// median_ms: median thread CPU time of one match (the goal is < 1 ms for the median match).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <string>

#include "rpk/io/carmen.hpp"
#include "rpk/scan2d/scan_matcher.hpp"
#include "scan2d/room_raycaster.hpp"

using namespace rpk;
using namespace rpk::scan2d;

namespace {

double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

std::vector<LaserScan2D> load(const std::string& name) {
  static std::map<std::string, std::vector<LaserScan2D>> cache;
  if (auto it = cache.find(name); it != cache.end()) return it->second;
  const char* env = std::getenv("RPK_SHARED_DATA");
  const std::filesystem::path dir = env ? env : RPK_SHARED_DATA_DIR;
  const auto path = dir / "freiburg_slam_benchmark_2d" / (name + ".clf.gz");
  std::vector<LaserScan2D> scans;
  if (std::filesystem::exists(path)) {
    const auto log = io::read_carmen_log(path);
    for (std::size_t i = 1000; i < log.scans.size() && scans.size() < 201; ++i) {
      const auto& c = log.scans[i];
      LaserScan2D s;
      s.ranges = c.ranges;
      s.angle_min = c.start_angle;
      s.angle_increment = c.angular_resolution;
      s.range_max = 81.0;
      s.odometry = c.robot_pose;
      scans.push_back(std::move(s));
    }
  } else {  // synthetic stand-in with the same beam count
    test::RenderSettings rs;
    rs.beams = name == "fr079" ? 360 : 180;
    rs.angle_increment = 3.14159265358979 / double(rs.beams);
    rs.noise_sigma = 0.01;
    SE2 pose;
    for (int i = 0; i < 201; ++i) {
      pose = pose * SE2{0.05, 0.0, 0.01};
      auto s = test::render_scan(test::l_shaped_room(), pose, rs);
      s.odometry = pose;
      scans.push_back(std::move(s));
    }
  }
  cache[name] = scans;
  return scans;
}

void BM_ScanMatch(benchmark::State& state, const std::string& log, ScanMatchMethod method) {
  const auto scans = load(log);
  ScanMatchSettings s;
  s.method = method;
  std::vector<ScanFeatures> features;
  std::vector<std::unique_ptr<registration::Icp2dTarget>> targets;
  for (const auto& sc : scans) {
    features.push_back(compute_scan_features(sc, s));
    targets.push_back(std::make_unique<registration::Icp2dTarget>(make_icp_target(features.back().points.points, s)));
  }
  std::size_t i = 0;
  std::vector<double> times;
  for (auto _ : state) {
    const double t0 = cpu_ms();
    const std::size_t a = i % (scans.size() - 1), b = a + 1;
    const SE2 guess = scans[a].odometry->inverse() * *scans[b].odometry;
    // Per scan: its features, the match, and building its own ICP target for the next match.
    auto f = compute_scan_features(scans[b], s);
    auto r = match_scans(features[a], f, guess, s, targets[a].get());
    benchmark::DoNotOptimize(r);
    if (method == ScanMatchMethod::icp || method == ScanMatchMethod::directional_icp || method == ScanMatchMethod::directional_plicp) {
      auto t = make_icp_target(f.points.points, s);
      benchmark::DoNotOptimize(t);
    }
    times.push_back(cpu_ms() - t0);
    ++i;
  }
  state.counters["beams"] = double(scans.front().ranges.size());
  // The goal is stated for the median match: CPU time of each match, median over all iterations.
  std::nth_element(times.begin(), times.begin() + std::ptrdiff_t(times.size() / 2), times.end());
  state.counters["median_ms"] = times[times.size() / 2];
}

const int registered = [] {
  for (const char* log : {"intel", "fr079"})
    for (auto m : {ScanMatchMethod::icp, ScanMatchMethod::endpoints, ScanMatchMethod::directional, ScanMatchMethod::directional_icp,
                   ScanMatchMethod::directional_plicp})
      benchmark::RegisterBenchmark((std::string("ScanMatch/") + log + "/" + to_string(m)).c_str(),
                                   [log = std::string(log), m](benchmark::State& st) { BM_ScanMatch(st, log, m); })
          ->Unit(benchmark::kMicrosecond)
          ->Repetitions(3)
          ->ReportAggregatesOnly(true);
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
