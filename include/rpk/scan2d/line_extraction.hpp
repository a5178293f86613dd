#pragma once
// Line segments from an ordered 2D scan by split-and-merge (iterative end-point fit; Pavlidis & Horowitz
// 1974, as compared in Nguyen et al. 2005, "A comparison of line extraction algorithms using 2D laser
// rangefinder"), each segment refitted by total least squares.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace rpk::scan2d {

struct LineExtractionSettings {
  double distance_threshold = 0.04;  ///< [m] max point-to-line distance inside a segment (paper sweeps 0.01-0.10)
  std::size_t min_points = 6;        ///< segments with fewer points are dropped
  double min_length = 0.3;           ///< [m] shorter segments are dropped
  double max_gap = 0.3;              ///< [m] consecutive points farther apart start a new segment
  double max_gap_range_factor = 0.05;///< the gap limit grows by this times the range (sparser far beams)
};

struct LineSegment2D {
  Eigen::Vector2d start = Eigen::Vector2d::Zero();       ///< first endpoint (projection of the first point on the fitted line) [m]
  Eigen::Vector2d end = Eigen::Vector2d::Zero();         ///< last endpoint [m]
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();      ///< unit normal of the fitted line
  double offset = 0.0;         ///< line: normal . p = offset [m]
  std::size_t first = 0;       ///< index of the first point (into the input points)
  std::size_t last = 0;        ///< index of the last point (inclusive)
  double rms = 0.0;            ///< [m] RMS orthogonal distance of its points
  double length() const { return (end - start).norm(); }
  std::size_t num_points() const { return last - first + 1; }
};

/// Total-least-squares line through points[first..last]: normal, offset and RMS distance.
void fit_line_tls(const std::vector<Eigen::Vector2d>& points, std::size_t first, std::size_t last, Eigen::Vector2d& normal,
                  double& offset, double& rms);

/// Segments of an ordered point list (beam order), in order.
std::vector<LineSegment2D> extract_lines(const std::vector<Eigen::Vector2d>& points, const LineExtractionSettings& settings = {});

}  // namespace rpk::scan2d
