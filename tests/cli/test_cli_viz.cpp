// End-to-end tests of rpk render / plot / view: files written here, the CLI run as a user would, outputs
// checked against hand-computed pixels, SVG structure and page contents.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "cli_runner.hpp"
#include "rpk/io/carmen.hpp"
#include "rpk/io/image_io.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/io/trajectory_io.hpp"
#include "testing/shared_data.hpp"

using rpk::test::run_rpk;
namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}
rpk::Trajectory line_trajectory(double vy, int n) {
  rpk::Trajectory t;
  for (int i = 0; i < n; ++i) {
    rpk::StampedPose p;
    p.timestamp = 10.0 + 0.1 * i;
    p.pose.translation() = rpk::Vector3d(0.1 * i, vy * i, 0.0);
    t.push_back(p);
  }
  return t;
}
}  // namespace

TEST(CliViz, RenderPutsPointsWhereTheCameraFileSays) {
  const auto dir = rpk::test::scratch_dir("cli_viz_render");
  rpk::PointCloud cloud({rpk::Vector3f(0, 0, 0), rpk::Vector3f(0.5f, 0.5f, 0)});
  cloud.colors = {rpk::Vector3f(1, 0, 0), rpk::Vector3f(0, 0, 1)};
  rpk::io::write_point_cloud(dir / "two.ply", cloud);
  std::ofstream(dir / "cam.json") << R"({"projection": "orthographic", "eye": [0, 0, 5], "target": [0, 0, 0],
                                         "up": [0, 1, 0], "ortho_height": 2})";
  const auto r = run_rpk({"render", (dir / "two.ply").string(), "--view", (dir / "cam.json").string(), "--color-by", "rgb",
                          "--width", "101", "--height", "101", "--point-size", "1", "--no-shading", "-o", (dir / "two.png").string(),
                          "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"points_visible\": 2"), std::string::npos) << r.out;
  const rpk::ColorImage img = rpk::io::read_color_png(dir / "two.png");
  ASSERT_EQ(img.width, 101);
  EXPECT_EQ(img.at(50, 50), (rpk::Rgb8{255, 0, 0}));
  EXPECT_EQ(img.at(75, 25), (rpk::Rgb8{0, 0, 255}));
  EXPECT_EQ(img.at(60, 60), (rpk::Rgb8{255, 255, 255}));
  // Presets and overlays work too.
  rpk::io::write_point_cloud(dir / "shifted.ply", cloud);
  const auto o = run_rpk({"render", (dir / "two.ply").string(), (dir / "shifted.ply").string(), "--view", "top", "--width", "64",
                          "--height", "48", "-o", (dir / "overlay.png").string()});
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(rpk::io::read_color_png(dir / "overlay.png").height, 48);
}

TEST(CliViz, RenderBadInput) {
  const auto dir = rpk::test::scratch_dir("cli_viz_render_bad");
  rpk::io::write_point_cloud(dir / "empty.ply", rpk::PointCloud{});
  const auto e = run_rpk({"render", (dir / "empty.ply").string(), "-o", (dir / "empty.png").string(), "--width", "200", "--height",
                          "100"});
  EXPECT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.err.find("note: empty scene"), std::string::npos) << e.err;
  EXPECT_TRUE(fs::exists(dir / "empty.png"));
  rpk::PointCloud cloud({rpk::Vector3f(0, 0, 0), rpk::Vector3f(NAN, 0, 0)});
  rpk::io::write_point_cloud(dir / "nan.pcd", cloud);
  const auto n = run_rpk({"render", (dir / "nan.pcd").string(), "-o", (dir / "nan.png").string(), "--json"});
  EXPECT_EQ(n.exit_code, 0) << n.err;
  EXPECT_NE(n.out.find("\"points_non_finite\": 1"), std::string::npos) << n.out;
  const auto l = run_rpk({"render", (dir / "nan.pcd").string(), "--color-by", "label", "-o", (dir / "x.png").string()});
  EXPECT_EQ(l.exit_code, 1);
  EXPECT_NE(l.err.find("no labels"), std::string::npos) << l.err;
  EXPECT_EQ(run_rpk({"render", (dir / "nan.pcd").string(), "--color-by", "rainbow", "-o", (dir / "x.png").string()}).exit_code, 1);
  EXPECT_EQ(run_rpk({"render", (dir / "nan.pcd").string(), "--view", "sideways", "-o", (dir / "x.png").string()}).exit_code, 1);
  EXPECT_EQ(run_rpk({"render", (dir / "missing.ply").string(), "-o", (dir / "x.png").string()}).exit_code, 1);
  EXPECT_FALSE(fs::exists(dir / "x.png"));
  EXPECT_EQ(run_rpk({"render", (dir / "nan.pcd").string()}).exit_code, 2);  // -o is required
}

TEST(CliViz, PlotTrajectoryAndErrorsSvgStructure) {
  const auto dir = rpk::test::scratch_dir("cli_viz_plot");
  rpk::io::write_tum_trajectory(dir / "gt.txt", line_trajectory(0.0, 30));
  rpk::io::write_tum_trajectory(dir / "est1.txt", line_trajectory(0.01, 30));
  rpk::io::write_tum_trajectory(dir / "est2.txt", line_trajectory(-0.02, 30));
  const auto r = run_rpk({"plot", "trajectory", (dir / "gt.txt").string(), (dir / "est1.txt").string(), (dir / "est2.txt").string(),
                          "--names", "ground truth,icp,gicp", "-o", (dir / "traj.svg").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = slurp(dir / "traj.svg");
  EXPECT_EQ(count(svg, "<polyline class=\"series\""), 3u);
  for (const char* name : {">ground truth</text>", ">icp</text>", ">gicp</text>", ">x [m]</text>", ">y [m]</text>"})
    EXPECT_EQ(count(svg, name), 1u) << name;
  const auto e = run_rpk({"plot", "errors", (dir / "gt.txt").string(), (dir / "est1.txt").string(), (dir / "est2.txt").string(), "-o",
                          (dir / "err.svg").string(), "--json"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.out.find("\"matched_poses\": 30"), std::string::npos) << e.out;
  const std::string esvg = slurp(dir / "err.svg");
  EXPECT_EQ(count(esvg, "<polyline class=\"series\""), 2u);
  EXPECT_EQ(count(esvg, ">time [s]</text>"), 1u);
  const auto p = run_rpk({"plot", "trajectory", (dir / "gt.txt").string(), "-o", (dir / "traj.png").string()});
  EXPECT_EQ(p.exit_code, 0) << p.err;
  EXPECT_EQ(slurp(dir / "traj.png").substr(1, 3), "PNG");
  EXPECT_EQ(run_rpk({"plot", "trajectory", (dir / "gt.txt").string(), "-o", (dir / "traj.jpg").string()}).exit_code, 1);
  EXPECT_EQ(run_rpk({"plot", "trajectory", (dir / "nope.txt").string(), "-o", (dir / "t.svg").string()}).exit_code, 1);
}

TEST(CliViz, PlotScanFromCarmenLog) {
  const auto dir = rpk::test::scratch_dir("cli_viz_scan");
  rpk::io::CarmenLog log;
  for (int k = 0; k < 2; ++k) {
    rpk::io::CarmenLaserScan s;
    s.ranges.assign(180, 2.0f);
    for (int i = 0; i < 180; i += 10) s.ranges[std::size_t(i)] = 0.0f;  // 18 no-returns
    rpk::io::carmen_flaser_geometry(180, M_PI, s.start_angle, s.angular_resolution);
    s.fov = M_PI;
    s.timestamp = 1.0 + k;
    log.scans.push_back(s);
  }
  rpk::io::write_carmen_log(dir / "two.log", log);
  const auto r = run_rpk({"plot", "scan", (dir / "two.log").string(), "--frame", "1", "-o", (dir / "scan.svg").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"points\": 162"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"invalid\": 18"), std::string::npos) << r.out;
  const std::string svg = slurp(dir / "scan.svg");
  EXPECT_EQ(count(svg, "<g class=\"series-points\" data-series=\"returns\""), 1u);
  const auto bad = run_rpk({"plot", "scan", (dir / "two.log").string(), "--frame", "5", "-o", (dir / "s.svg").string()});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("holds 2 scans"), std::string::npos) << bad.err;
}

TEST(CliViz, ViewWritesOneSelfContainedPageAndSaysWhatItDecimated) {
  const auto dir = rpk::test::scratch_dir("cli_viz_view");
  rpk::PointCloud big;
  for (int i = 0; i < 3000; ++i) big.positions.push_back(rpk::Vector3f(float(i % 50), float(i / 50), 0.0f));
  rpk::io::write_point_cloud(dir / "big.ply", big);
  rpk::io::write_tum_trajectory(dir / "path.txt", line_trajectory(0.1, 10));
  std::ofstream(dir / "boxes.json") << R"({"boxes": [{"center": [1, 2, 0], "size": [1, 1, 1], "label": "car"}]})";
  const auto r = run_rpk({"view", (dir / "big.ply").string(), (dir / "path.txt").string(), (dir / "boxes.json").string(),
                          "--max-points", "1000", "-o", (dir / "page.html").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"shown\": 1000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"total\": 3000"), std::string::npos) << r.out;
  const std::string html = slurp(dir / "page.html");
  EXPECT_NE(html.find("WebGLRenderer"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org"));  // no links out but XML namespaces
  const auto u = run_rpk({"view", (dir / "boxes.txt.bad").string(), "-o", (dir / "x.html").string()});
  EXPECT_EQ(u.exit_code, 1);
  EXPECT_EQ(run_rpk({"view", (dir / "big.ply").string()}).exit_code, 1);  // neither -o nor --serve
}

TEST(CliViz, ViewServesThePageOnLoopback) {
  const auto dir = rpk::test::scratch_dir("cli_viz_serve");
  rpk::io::write_point_cloud(dir / "c.ply", rpk::PointCloud({rpk::Vector3f(0, 0, 0), rpk::Vector3f(1, 1, 1)}));
  // Pick a free port, then let rpk bind it.
  int port = 0;
  {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
    ::close(fd);
  }
  rpk::test::CliRun run;
  std::thread server([&] {
    run = run_rpk({"view", (dir / "c.ply").string(), "--serve", "--port", std::to_string(port), "--max-requests", "1", "--quiet"});
  });
  std::string reply;
  for (int attempt = 0; attempt < 100 && reply.empty(); ++attempt) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(std::uint16_t(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
      const std::string req = "GET / HTTP/1.0\r\n\r\n";
      ::send(fd, req.data(), req.size(), 0);
      char buf[65536];
      for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) reply.append(buf, std::size_t(n));
    }
    ::close(fd);
    if (reply.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  server.join();
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(reply.rfind("HTTP/1.0 200 OK", 0), 0u);
  EXPECT_NE(reply.find("WebGLRenderer"), std::string::npos);
}

TEST(CliViz, PlotScanOfThePublicIntelLog) {
  RPK_REQUIRE_SHARED_DATA(log, "radish_corrected_2d_logs/intel-corrected.log.gz");
  const auto dir = rpk::test::scratch_dir("cli_viz_intel");
  const auto r = run_rpk({"plot", "scan", log.string(), "--frame", "100", "--world", "-o", (dir / "scan.svg").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The corrected Intel log's FLASER scans carry 180 beams; every beam of scan 100 is a return.
  EXPECT_NE(r.out.find("\"points\": 180"), std::string::npos) << r.out;
  const std::string svg = slurp(dir / "scan.svg");
  EXPECT_EQ(count(svg, "<circle"), 180u + 1u + 2u);  // returns, laser position, legend markers
}

namespace {
// y pixel coordinates of the first data polyline of an SVG written by rpk plot.
std::vector<double> series_y(const std::string& svg) {
  const auto at = svg.find("<polyline class=\"series\"");
  const auto p = svg.find("points=\"", at);
  const auto e = svg.find('"', p + 8);
  std::vector<double> ys;
  std::stringstream ss(svg.substr(p + 8, e - p - 8));
  std::string pair;
  while (ss >> pair) ys.push_back(std::stod(pair.substr(pair.find(',') + 1)));
  return ys;
}
}  // namespace

TEST(CliViz, PlotAlignFirstPutsAnOdometryFrameEstimateOnTheGroundTruth) {
  const auto dir = rpk::test::scratch_dir("cli_viz_align");
  rpk::Trajectory gt = line_trajectory(0.05, 30);
  for (std::size_t i = 0; i < gt.size(); ++i) gt[i].pose.translation().y() = std::sin(0.2 * double(i));  // not collinear
  // The same motion seen from another frame: rotated 30 deg and shifted, as odometry starting at identity.
  rpk::Isometry3d T = rpk::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.5236, rpk::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = rpk::Vector3d(-3, 2, 0);
  rpk::Trajectory est = gt;
  for (auto& p : est) p.pose = T * p.pose;
  rpk::io::write_tum_trajectory(dir / "gt.txt", gt);
  rpk::io::write_tum_trajectory(dir / "est.txt", est);
  for (const char* align : {"none", "first", "rigid"}) {
    const auto out = dir / (std::string(align) + ".svg");
    const auto r = run_rpk({"plot", "errors", (dir / "gt.txt").string(), (dir / "est.txt").string(), "--align", align, "-o",
                            out.string(), "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto at = r.out.find("\"max_error\": ");
    ASSERT_NE(at, std::string::npos) << r.out;
    const double max_error = std::stod(r.out.substr(at + 13));
    if (std::string(align) == "none") EXPECT_GT(max_error, 1.0) << "unaligned estimate is metres away";
    else EXPECT_LT(max_error, 1e-6) << align << ": aligned estimate should lie on the ground truth";
    EXPECT_EQ(series_y(slurp(out)).size(), 30u);
  }
  EXPECT_EQ(run_rpk({"plot", "trajectory", (dir / "gt.txt").string(), (dir / "est.txt").string(), "--align", "bogus", "-o",
                     (dir / "t.svg").string()}).exit_code, 1);
}
