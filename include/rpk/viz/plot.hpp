#pragma once
// 2D figures to PNG (Cairo) and SVG: line / scatter plots with axes, ticks, units, labels and a legend,
// and grouped bar charts. The same layout code draws both formats; the SVG keeps its text as <text>
// elements and each data run as one <polyline class="series">, so figures can be checked structurally.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rpk/viz/color_map.hpp"

namespace rpk::viz {

enum class SeriesStyle { line, points, line_and_points };

struct PlotSeries {
  std::string name;            ///< legend text; empty = not in the legend
  std::vector<double> x, y;    ///< same length; a NaN in either breaks the line
  SeriesStyle style = SeriesStyle::line;
  std::optional<Color> color;  ///< default: series_color(index)
  double line_width = 1.6;     ///< [px]
  double marker_radius = 2.5;  ///< [px]
  bool dashed = false;
};

struct AxisRange {
  double min = 0.0;
  double max = 1.0;
};

struct PlotAxes {
  std::string title;
  std::string x_label;              ///< with unit, e.g. "x [m]"
  std::string y_label;
  bool equal_aspect = false;        ///< one unit is as long on both axes (maps, trajectories)
  bool legend = true;
  bool grid = true;
  std::optional<AxisRange> x_range;  ///< default: data range with a margin
  std::optional<AxisRange> y_range;
};

struct LinePlot {
  PlotAxes axes;
  std::vector<PlotSeries> series;
};

struct BarGroup {
  std::string name;             ///< legend text
  std::vector<double> values;   ///< one per category
  std::optional<Color> color;
};

struct BarChart {
  std::string title;
  std::string y_label;
  std::string x_label;
  std::vector<std::string> categories;
  std::vector<BarGroup> groups;
  bool legend = true;
};

struct FigureSettings {
  int width = 800;           ///< [px]
  int height = 600;          ///< [px]
  double font_size = 13.0;   ///< [px]
  Color background{1.0f, 1.0f, 1.0f};
};

enum class FigureFormat { png, svg };

/// ".png" or ".svg" (case-insensitive); throws InvalidArgument otherwise.
FigureFormat figure_format_from_path(const std::filesystem::path& path);

/// The figure as file bytes (PNG) or text (SVG). Throws InvalidArgument on mismatched x / y lengths,
/// a bar group with the wrong number of values, or a bad size.
std::string draw_figure(const LinePlot& plot, FigureFormat format, const FigureSettings& settings = {});
std::string draw_figure(const BarChart& chart, FigureFormat format, const FigureSettings& settings = {});

/// Write by extension (.png / .svg), atomically.
void write_figure(const std::filesystem::path& path, const LinePlot& plot, const FigureSettings& settings = {});
void write_figure(const std::filesystem::path& path, const BarChart& chart, const FigureSettings& settings = {});

/// "Nice" tick positions covering [lo, hi] with about `target` ticks (Heckbert, Graphics Gems 1990).
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

}  // namespace rpk::viz
