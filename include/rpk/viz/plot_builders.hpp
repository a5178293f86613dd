#pragma once
// Ready-made figures for the common pictures: trajectories from above (ground truth against
// estimates), error curves over time, and 2D laser scans / point maps.
#include <string>
#include <vector>

#include "rpk/core/trajectory.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/viz/plot.hpp"

namespace rpk::viz {

struct NamedTrajectory {
  std::string name;
  Trajectory trajectory;
};

struct TrajectoryPlotSettings {
  std::string title = "Trajectory (top view)";
  bool first_is_ground_truth = true;  ///< draw the first trajectory dashed and dark
  std::string unit = "m";
};

/// x-y positions of each trajectory, equal aspect, one series per trajectory plus a start marker.
LinePlot trajectory_top_view_plot(const std::vector<NamedTrajectory>& trajectories, const TrajectoryPlotSettings& settings = {});

struct ErrorCurve {
  std::string name;
  std::vector<double> time;   ///< [s]
  std::vector<double> error;  ///< in the plot's unit
};

/// One line per curve against time.
LinePlot error_curve_plot(const std::vector<ErrorCurve>& curves, const std::string& title, const std::string& y_label);

/// Distance between each estimate's position and the ground truth's at the nearest timestamp (within
/// max_dt [s]), against time since the ground truth's first pose. No alignment is done: align first
/// (rpk::eval) when the frames differ.
std::vector<ErrorCurve> position_error_curves(const NamedTrajectory& ground_truth, const std::vector<NamedTrajectory>& estimates,
                                              double max_dt = 0.02);

struct ScanPlotInput {
  std::vector<float> ranges;        ///< [m]
  double start_angle = 0.0;         ///< [rad] bearing of beam 0 in the laser frame
  double angular_resolution = 0.0;  ///< [rad]
  double max_range = 0.0;           ///< [m] readings >= this are no-returns (0 = no limit)
  SE2 laser_pose;                   ///< where the laser is in the plot frame
  std::string title = "Laser scan";
};

struct ScanPlotResult {
  LinePlot plot;
  std::size_t points = 0;   ///< valid returns drawn
  std::size_t invalid = 0;  ///< no-returns, non-finite or non-positive readings left out
};

/// Returns as points in the plot frame, the laser position and heading, equal aspect.
ScanPlotResult scan_plot(const ScanPlotInput& scan);

}  // namespace rpk::viz
