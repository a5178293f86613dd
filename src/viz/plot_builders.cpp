// Figures built from robotics data: trajectories, error curves and laser scans.
#include "rpk/viz/plot_builders.hpp"

#include <cmath>

#include "rpk/core/error.hpp"

namespace rpk::viz {

LinePlot trajectory_top_view_plot(const std::vector<NamedTrajectory>& trajectories, const TrajectoryPlotSettings& settings) {
  if (trajectories.empty()) throw InvalidArgument("trajectory plot: no trajectories given");
  LinePlot plot;
  plot.axes.title = settings.title;
  plot.axes.x_label = "x [" + settings.unit + "]";
  plot.axes.y_label = "y [" + settings.unit + "]";
  plot.axes.equal_aspect = true;
  PlotSeries starts;
  starts.name = "start";
  starts.style = SeriesStyle::points;
  starts.color = Color(0.1f, 0.1f, 0.1f);
  starts.marker_radius = 4.0;
  for (std::size_t k = 0; k < trajectories.size(); ++k) {
    const auto& t = trajectories[k];
    PlotSeries s;
    s.name = t.name;
    s.x.reserve(t.trajectory.size());
    s.y.reserve(t.trajectory.size());
    for (const auto& p : t.trajectory) {
      s.x.push_back(p.pose.translation().x());
      s.y.push_back(p.pose.translation().y());
    }
    if (settings.first_is_ground_truth && k == 0) {
      s.color = Color(0.15f, 0.15f, 0.15f);
      s.dashed = true;
    } else {
      s.color = series_color(k - (settings.first_is_ground_truth ? 1 : 0));
    }
    if (!t.trajectory.empty()) {
      starts.x.push_back(s.x.front());
      starts.y.push_back(s.y.front());
    }
    plot.series.push_back(std::move(s));
  }
  if (!starts.x.empty()) plot.series.push_back(std::move(starts));
  return plot;
}

LinePlot error_curve_plot(const std::vector<ErrorCurve>& curves, const std::string& title, const std::string& y_label) {
  LinePlot plot;
  plot.axes.title = title;
  plot.axes.x_label = "time [s]";
  plot.axes.y_label = y_label;
  for (std::size_t k = 0; k < curves.size(); ++k) {
    PlotSeries s;
    s.name = curves[k].name;
    s.x = curves[k].time;
    s.y = curves[k].error;
    s.color = series_color(k);
    plot.series.push_back(std::move(s));
  }
  return plot;
}

std::vector<ErrorCurve> position_error_curves(const NamedTrajectory& gt, const std::vector<NamedTrajectory>& estimates,
                                              double max_dt) {
  if (gt.trajectory.empty()) throw InvalidArgument("position error: the ground truth '" + gt.name + "' is empty");
  const double t0 = gt.trajectory.front().timestamp;
  std::vector<ErrorCurve> out;
  for (const auto& e : estimates) {
    ErrorCurve c;
    c.name = e.name;
    for (const auto& [i, j] : associate_by_time(gt.trajectory, e.trajectory, max_dt)) {
      c.time.push_back(gt.trajectory[i].timestamp - t0);
      c.error.push_back((gt.trajectory[i].pose.translation() - e.trajectory[j].pose.translation()).norm());
    }
    out.push_back(std::move(c));
  }
  return out;
}

ScanPlotResult scan_plot(const ScanPlotInput& scan) {
  if (!std::isfinite(scan.start_angle) || !std::isfinite(scan.angular_resolution))
    throw InvalidArgument("scan plot: start angle and angular resolution must be finite");
  ScanPlotResult r;
  r.plot.axes.title = scan.title;
  r.plot.axes.x_label = "x [m]";
  r.plot.axes.y_label = "y [m]";
  r.plot.axes.equal_aspect = true;
  PlotSeries pts;
  pts.name = "returns";
  pts.style = SeriesStyle::points;
  pts.marker_radius = 1.8;
  pts.color = series_color(0);
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double range = scan.ranges[i];
    if (!std::isfinite(range) || range <= 0.0 || (scan.max_range > 0.0 && range >= scan.max_range)) {
      ++r.invalid;
      continue;
    }
    const double a = scan.start_angle + double(i) * scan.angular_resolution;
    const Eigen::Vector2d p = scan.laser_pose * Eigen::Vector2d(range * std::cos(a), range * std::sin(a));
    pts.x.push_back(p.x());
    pts.y.push_back(p.y());
  }
  r.points = pts.x.size();
  // The laser position (a marker) and its heading (a short unnamed line, 10 % of the scan's extent,
  // at least 0.2 m).
  double extent = 0.2;
  for (std::size_t i = 0; i < pts.x.size(); ++i)
    extent = std::max(extent, 0.1 * std::hypot(pts.x[i] - scan.laser_pose.x, pts.y[i] - scan.laser_pose.y));
  PlotSeries heading;
  heading.color = series_color(3);
  heading.line_width = 2.0;
  heading.x = {scan.laser_pose.x, scan.laser_pose.x + extent * std::cos(scan.laser_pose.theta)};
  heading.y = {scan.laser_pose.y, scan.laser_pose.y + extent * std::sin(scan.laser_pose.theta)};
  PlotSeries laser;
  laser.name = "laser";
  laser.style = SeriesStyle::points;
  laser.color = series_color(3);
  laser.marker_radius = 4.0;
  laser.x = {scan.laser_pose.x};
  laser.y = {scan.laser_pose.y};
  r.plot.series.push_back(std::move(pts));
  r.plot.series.push_back(std::move(heading));
  r.plot.series.push_back(std::move(laser));
  return r;
}

}  // namespace rpk::viz
