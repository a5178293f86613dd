// PCL peer for the 2D scan matcher (bench/scan2d): on the same scan pairs, from the same initial guess,
// times and scores pcl::IterativeClosestPoint (plain point-to-point ICP, 2D points as z = 0) side by side
// with rpk's plain ICP and directional endpoints + ICP (seed 004). Pairs: the short relations (t2 - t1 <
// 2 s) of the Freiburg benchmark logs, so every match has a reference relative pose (Kuemmerle et al. 2009);
// the initial guess is the wheel-odometry delta. Time per match is thread CPU time (features of both scans
// + target structure + matching, for every method), single thread; medians over the pairs.
// Usage: bench_scan2d_pcl_icp [--data DIR] [--logs intel,aces,fr079] [--pairs 300] [--json FILE]
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "rpk/io/carmen.hpp"
#include "rpk/io/relations.hpp"
#include "rpk/scan2d/scan_matcher.hpp"

using namespace rpk;
using namespace rpk::scan2d;

namespace {

double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

/// Scans as the CLI reads them (front laser offset from PARAM, "no return" = largest reading in the log).
std::vector<LaserScan2D> load_scans(const std::filesystem::path& path) {
  const auto log = io::read_carmen_log(path);
  double offset = 0.0;
  if (auto it = log.params.find("robot_frontlaser_offset"); it != log.params.end()) offset = std::stod(it->second);
  float log_max = 0.0f;
  for (const auto& s : log.scans)
    for (float r : s.ranges)
      if (std::isfinite(r)) log_max = std::max(log_max, r);
  std::vector<LaserScan2D> out;
  for (const auto& c : log.scans) {
    LaserScan2D s;
    s.ranges = c.ranges;
    s.angle_min = c.start_angle;
    s.angle_increment = c.angular_resolution;
    s.range_max = c.max_range > 0.0 ? c.max_range : double(log_max);
    s.timestamp = c.timestamp;
    s.odometry = c.robot_pose;
    s.T_robot_sensor = SE2{c.kind == io::CarmenLaserKind::robot_laser ? 0.0 : offset, 0.0, 0.0};
    if (c.kind == io::CarmenLaserKind::robot_laser) s.T_robot_sensor = c.robot_pose.inverse() * c.laser_pose;
    out.push_back(std::move(s));
  }
  return out;
}

struct Errors {
  std::vector<double> trans, rot, ms;
  void add(const SE2& est, const SE2& ref, double t) {
    const SE2 e = ref.inverse() * est;
    trans.push_back(std::hypot(e.x, e.y));
    rot.push_back(std::abs(e.theta) * 180.0 / std::numbers::pi);
    ms.push_back(t);
  }
};
double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / double(v.size());
}
double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const std::vector<Eigen::Vector2d>& pts) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  c->reserve(pts.size());
  for (const auto& p : pts) c->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), 0.0f));
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path data = std::filesystem::path(RPK_SHARED_DATA_DIR) / "freiburg_slam_benchmark_2d";
  std::vector<std::string> logs{"intel", "aces", "fr079"};
  std::size_t max_pairs = 300;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--data") data = next();
    else if (a == "--pairs") max_pairs = std::stoul(next());
    else if (a == "--json") json_path = next();
    else if (a == "--logs") {
      logs.clear();
      std::stringstream ss(next());
      for (std::string t; std::getline(ss, t, ',');) logs.push_back(t);
    } else {
      std::cerr << "usage: bench_scan2d_pcl_icp [--data DIR] [--logs a,b] [--pairs N] [--json FILE]\n";
      return 2;
    }
  }
  std::ostringstream js;
  js << "{\"pcl_icp_peer\": [";
  std::printf("%-6s %5s %5s | %-22s %-22s %-22s %-22s | %s\n", "log", "beams", "pairs", "odometry m/deg", "rpk icp m/deg ms",
              "rpk dir+icp m/deg ms", "PCL icp m/deg ms", "PCL / rpk dir+icp time");
  bool first_log = true;
  for (const auto& name : logs) {
    const auto clf = data / (name + ".clf.gz");
    const auto rel = data / (name + ".relations");
    if (!std::filesystem::exists(clf) || !std::filesystem::exists(rel)) {
      std::cerr << "skipping " << name << ": " << clf << " or " << rel << " missing\n";
      continue;
    }
    const auto scans = load_scans(clf);
    std::vector<std::size_t> order(scans.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scans[a].timestamp < scans[b].timestamp; });
    auto find_scan = [&](double t) -> long {
      auto it = std::lower_bound(order.begin(), order.end(), t, [&](std::size_t i, double v) { return scans[i].timestamp < v; });
      long best = -1;
      double bd = 1e-3;  // relation stamps are scan stamps
      for (auto j = it == order.begin() ? it : it - 1; j != order.end() && j <= it; ++j)
        if (std::abs(scans[*j].timestamp - t) <= bd) {
          bd = std::abs(scans[*j].timestamp - t);
          best = long(*j);
        }
      return best;
    };
    ScanMatchSettings s_icp, s_dir;
    s_icp.method = ScanMatchMethod::icp;
    s_dir.method = ScanMatchMethod::directional_icp;
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> pcl_icp;
    pcl_icp.setMaxCorrespondenceDistance(s_dir.icp.max_correspondence_distance);
    pcl_icp.setMaximumIterations(s_dir.icp.max_iterations);
    pcl_icp.setTransformationEpsilon(1e-8);
    pcl_icp.setEuclideanFitnessEpsilon(1e-8);
    Errors odo, ours_icp, ours_dir, pcl_err;
    std::size_t pcl_unconverged = 0;
    for (const auto& r : io::read_relations(rel)) {
      if (odo.trans.size() >= max_pairs) break;
      if (r.t2 - r.t1 >= 2.0) continue;
      const long a = find_scan(r.t1), b = find_scan(r.t2);
      if (a < 0 || b < 0 || !scans[std::size_t(a)].odometry || !scans[std::size_t(b)].odometry) continue;
      const LaserScan2D& A = scans[std::size_t(a)];
      const LaserScan2D& B = scans[std::size_t(b)];
      const SE2 guess = A.odometry->inverse() * *B.odometry;
      const SE2 ref = r.transform2d();
      odo.add(guess, ref, 0.0);
      {  // rpk plain ICP: both scans' points, the target, the match
        const double t0 = cpu_ms();
        const auto fa = compute_scan_features(A, s_icp), fb = compute_scan_features(B, s_icp);
        const auto target = make_icp_target(fa.points.points, s_icp);
        const auto m = match_scans(fa, fb, guess, s_icp, &target);
        ours_icp.add(m.T_ref_cur, ref, cpu_ms() - t0);
      }
      {  // rpk directional endpoints + ICP
        const double t0 = cpu_ms();
        const auto fa = compute_scan_features(A, s_dir), fb = compute_scan_features(B, s_dir);
        const auto target = make_icp_target(fa.points.points, s_dir);
        const auto m = match_scans(fa, fb, guess, s_dir, &target);
        ours_dir.add(m.T_ref_cur, ref, cpu_ms() - t0);
      }
      {  // PCL point-to-point ICP on the same points (z = 0), same guess
        const double t0 = cpu_ms();
        const auto fa = compute_scan_features(A, s_icp), fb = compute_scan_features(B, s_icp);
        auto src = to_pcl(fb.points.points), tgt = to_pcl(fa.points.points);
        pcl_icp.setInputSource(src);
        pcl_icp.setInputTarget(tgt);
        Eigen::Matrix4f init = Eigen::Matrix4f::Identity();
        init.block<2, 2>(0, 0) = guess.rotation().cast<float>();
        init(0, 3) = float(guess.x);
        init(1, 3) = float(guess.y);
        pcl::PointCloud<pcl::PointXYZ> aligned;
        pcl_icp.align(aligned, init);
        const Eigen::Matrix4f T = pcl_icp.getFinalTransformation();
        const double ms = cpu_ms() - t0;
        if (!pcl_icp.hasConverged()) ++pcl_unconverged;
        pcl_err.add(SE2{double(T(0, 3)), double(T(1, 3)), std::atan2(double(T(1, 0)), double(T(0, 0)))}, ref, ms);
      }
    }
    const std::size_t beams = scans.empty() ? 0 : scans.front().ranges.size();
    const double ratio = median(pcl_err.ms) / std::max(1e-9, median(ours_dir.ms));
    std::printf("%-6s %5zu %5zu | %.4f / %.3f          %.4f / %.3f %.3f    %.4f / %.3f %.3f    %.4f / %.3f %.3f    | %.1fx (PCL/rpk icp %.1fx)\n",
                name.c_str(), beams, odo.trans.size(), mean(odo.trans), mean(odo.rot), mean(ours_icp.trans), mean(ours_icp.rot),
                median(ours_icp.ms), mean(ours_dir.trans), mean(ours_dir.rot), median(ours_dir.ms), mean(pcl_err.trans),
                mean(pcl_err.rot), median(pcl_err.ms), ratio, median(pcl_err.ms) / std::max(1e-9, median(ours_icp.ms)));
    auto entry = [&](const char* method, const Errors& e) {
      std::ostringstream o;
      o << "{\"method\": \"" << method << "\", \"trans_mean_m\": " << mean(e.trans) << ", \"rot_mean_deg\": " << mean(e.rot)
        << ", \"median_ms\": " << median(e.ms) << ", \"mean_ms\": " << mean(e.ms) << "}";
      return o.str();
    };
    js << (first_log ? "" : ", ") << "{\"log\": \"" << name << "\", \"beams\": " << beams << ", \"pairs\": " << odo.trans.size()
       << ", \"pcl_unconverged\": " << pcl_unconverged << ", \"pcl_over_rpk_directional_icp_time\": " << ratio << ", \"methods\": ["
       << entry("odometry", odo) << ", " << entry("rpk icp", ours_icp) << ", " << entry("rpk directional+icp", ours_dir) << ", "
       << entry("pcl icp", pcl_err) << "]}";
    first_log = false;
  }
  js << "], \"pcl_version\": \"" << PCL_VERSION_PRETTY << "\"}\n";
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    f << js.str();
  } else {
    std::cout << js.str();
  }
  return 0;
}
