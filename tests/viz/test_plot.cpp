// Tests of the 2D figures: tick choice by hand, and SVG structure (polylines per series, legend and axis
// texts, bars) rather than pixel hashes; PNG output is checked for its signature and size.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>

#include "rpk/core/error.hpp"
#include "rpk/viz/plot.hpp"
#include "rpk/viz/plot_builders.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;
using namespace rpk::viz;

namespace {
std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}
std::vector<std::string> texts_of_class(const std::string& svg, const std::string& cls) {
  std::vector<std::string> out;
  const std::regex re("<text class=\"" + cls + "\"[^>]*>([^<]*)</text>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it) out.push_back((*it)[1]);
  return out;
}
// Pixel extent of all points of the polylines of one series.
std::array<double, 4> series_extent(const std::string& svg, const std::string& name) {
  const std::regex re("<polyline class=\"series\" data-series=\"" + name + "\"[^>]*points=\"([^\"]*)\"");
  std::array<double, 4> e{1e9, -1e9, 1e9, -1e9};
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it) {
    std::string pts = (*it)[1];
    std::replace(pts.begin(), pts.end(), ',', ' ');
    std::istringstream in(pts);
    double x, y;
    while (in >> x >> y) {
      e[0] = std::min(e[0], x); e[1] = std::max(e[1], x);
      e[2] = std::min(e[2], y); e[3] = std::max(e[3], y);
    }
  }
  return e;
}
PlotSeries series(std::string name, std::vector<double> x, std::vector<double> y) {
  PlotSeries s;
  s.name = std::move(name);
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}
Trajectory circle(double radius, int n, double t0 = 0.0) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / (n - 1);
    StampedPose p;
    p.timestamp = t0 + 0.1 * i;
    p.pose.translation() = Vector3d(radius * std::cos(a), radius * std::sin(a), 0.0);
    t.push_back(p);
  }
  return t;
}
}  // namespace

TEST(Plot, NiceTicksByHand) {
  EXPECT_EQ(nice_ticks(0, 10, 6), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(nice_ticks(-0.37, 2.1, 5), (std::vector<double>{-1, 0, 1, 2, 3}));
  const auto t = nice_ticks(0.0012, 0.0047, 4);
  ASSERT_GE(t.size(), 2u);
  EXPECT_NEAR(t[1] - t[0], 0.002, 1e-12);  // nicenum(0.0035) = 0.005, nicenum(0.005 / 3, round) = 0.002
  EXPECT_NEAR(t.front(), 0.0, 1e-12);
  EXPECT_NEAR(t.back(), 0.006, 1e-12);
}

TEST(Plot, TrajectorySvgHasOnePolylinePerTrajectoryLegendAndAxisLabels) {
  std::vector<NamedTrajectory> trajs{{"ground truth", circle(1.0, 50)}, {"icp", circle(1.1, 50)}, {"gicp", circle(0.9, 50)}};
  const std::string svg = draw_figure(trajectory_top_view_plot(trajs), FigureFormat::svg, {800, 600});
  EXPECT_EQ(count(svg, "<polyline class=\"series\""), 3u);
  EXPECT_EQ(count(svg, "data-series=\"ground truth\" fill=\"none\" stroke=\"#262626\" stroke-width=\"1.60\" stroke-linejoin=\"round\" stroke-dasharray"), 1u);
  EXPECT_EQ(texts_of_class(svg, "legend"), (std::vector<std::string>{"ground truth", "icp", "gicp", "start"}));
  EXPECT_EQ(texts_of_class(svg, "xlabel"), (std::vector<std::string>{"x [m]"}));
  EXPECT_EQ(texts_of_class(svg, "ylabel"), (std::vector<std::string>{"y [m]"}));
  EXPECT_EQ(texts_of_class(svg, "title"), (std::vector<std::string>{"Trajectory (top view)"}));
  EXPECT_GE(texts_of_class(svg, "tick-label").size(), 6u);
  // Equal aspect: the ground-truth circle is as wide as it is tall on the page.
  const auto e = series_extent(svg, "ground truth");
  EXPECT_NEAR(e[1] - e[0], e[3] - e[2], 2.0);
  EXPECT_GT(e[1] - e[0], 100.0);
}

TEST(Plot, NaNBreaksALineIntoRuns) {
  LinePlot p;
  p.series.push_back(series("a", {0, 1, 2, NAN, 4, 5}, {0, 1, 0, 1, 0, 1}));
  p.series.push_back(series("b", {0, 5}, {2, 2}));
  const std::string svg = draw_figure(p, FigureFormat::svg);
  EXPECT_EQ(count(svg, "<polyline class=\"series\" data-series=\"a\""), 2u);
  EXPECT_EQ(count(svg, "<polyline class=\"series\" data-series=\"b\""), 1u);
}

TEST(Plot, ErrorCurvesAgainstTime) {
  NamedTrajectory gt{"gt", circle(1.0, 40, 100.0)};
  NamedTrajectory shifted{"shifted", gt.trajectory};
  for (auto& p : shifted.trajectory) p.pose.translation().x() += 0.25;
  const auto curves = position_error_curves(gt, {shifted});
  ASSERT_EQ(curves.size(), 1u);
  ASSERT_EQ(curves[0].error.size(), 40u);
  for (double e : curves[0].error) EXPECT_NEAR(e, 0.25, 1e-12);
  EXPECT_NEAR(curves[0].time.front(), 0.0, 1e-12);
  EXPECT_NEAR(curves[0].time.back(), 3.9, 1e-9);
  const std::string svg = draw_figure(error_curve_plot(curves, "Position error", "error [m]"), FigureFormat::svg);
  EXPECT_EQ(count(svg, "<polyline class=\"series\""), 1u);
  EXPECT_EQ(texts_of_class(svg, "xlabel"), (std::vector<std::string>{"time [s]"}));
  EXPECT_EQ(texts_of_class(svg, "ylabel"), (std::vector<std::string>{"error [m]"}));
}

TEST(Plot, BarChartHasOneBarPerValue) {
  BarChart b;
  b.title = "Runtime";
  b.y_label = "time [ms]";
  b.categories = {"icp", "gicp", "ndt"};
  b.groups = {{"rpk", {1.0, 2.0, 3.5}, {}}, {"pcl", {1.5, 4.0, 5.0}, {}}};
  const std::string svg = draw_figure(b, FigureFormat::svg);
  EXPECT_EQ(count(svg, "<rect class=\"bar\""), 6u);
  EXPECT_EQ(texts_of_class(svg, "tick-label").size() >= 3, true);
  EXPECT_EQ(texts_of_class(svg, "legend"), (std::vector<std::string>{"rpk", "pcl"}));
  b.groups[1].values.pop_back();
  EXPECT_THROW(draw_figure(b, FigureFormat::svg), InvalidArgument);
}

TEST(Plot, ScanPlotDropsNoReturnsAndShowsTheLaser) {
  ScanPlotInput s;
  s.ranges = {1.0f, 2.0f, 0.0f, 30.0f, NAN, 1.5f};
  s.start_angle = -M_PI / 2;
  s.angular_resolution = M_PI / 5;
  s.max_range = 30.0;
  s.laser_pose = SE2{1.0, 2.0, 0.0};
  const auto r = scan_plot(s);
  EXPECT_EQ(r.points, 3u);
  EXPECT_EQ(r.invalid, 3u);
  EXPECT_NEAR(r.plot.series[0].x[0], 1.0, 1e-9);  // beam 0 points along -y from (1, 2)
  EXPECT_NEAR(r.plot.series[0].y[0], 1.0, 1e-9);
  const std::string svg = draw_figure(r.plot, FigureFormat::svg);
  EXPECT_EQ(count(svg, "<circle"), 3u + 1u + 2u);  // returns, laser position, legend markers
  EXPECT_EQ(count(svg, "<polyline class=\"series\""), 1u);  // the heading
  EXPECT_EQ(texts_of_class(svg, "legend"), (std::vector<std::string>{"returns", "laser"}));
}

TEST(Plot, PngHasSignatureAndSizeAndFilesAreWrittenByExtension) {
  LinePlot p;
  p.axes.x_label = "t [s]";
  p.series.push_back(series("a", {0, 1, 2}, {1, 3, 2}));
  const std::string png = draw_figure(p, FigureFormat::png, {320, 240});
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  auto be32 = [&](std::size_t o) { return (unsigned char)png[o] << 24 | (unsigned char)png[o + 1] << 16 | (unsigned char)png[o + 2] << 8 | (unsigned char)png[o + 3]; };
  EXPECT_EQ(be32(16), 320u);
  EXPECT_EQ(be32(20), 240u);
  const auto dir = rpk::test::scratch_dir("viz_plot");
  write_figure(dir / "a.svg", p);
  write_figure(dir / "a.png", p);
  std::ifstream svg(dir / "a.svg");
  std::string first;
  std::getline(svg, first);
  EXPECT_NE(first.find("<?xml"), std::string::npos);
  EXPECT_GT(std::filesystem::file_size(dir / "a.png"), 100u);
  EXPECT_THROW(write_figure(dir / "a.jpg", p), InvalidArgument);
  LinePlot bad;
  bad.series.push_back(series("x", {0, 1}, {0}));
  EXPECT_THROW(draw_figure(bad, FigureFormat::svg), InvalidArgument);
}

TEST(Plot, EmptyPlotSaysNoData) {
  const std::string svg = draw_figure(LinePlot{}, FigureFormat::svg);
  EXPECT_EQ(texts_of_class(svg, "note"), (std::vector<std::string>{"no data"}));
}
