#pragma once
// A tiny 2D drawing interface with two backends: Cairo raster (PNG) and a hand-written SVG writer.
// Coordinates are pixels, y down. Text positions are baselines; text widths come from Cairo's toy font
// for both backends so the layouts match.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "rpk/viz/color_map.hpp"

namespace rpk::viz::internal {

using Point2 = std::pair<double, double>;
enum class Anchor { start, middle, end };

class Canvas {
 public:
  virtual ~Canvas() = default;
  virtual void rect(double x, double y, double w, double h, const Color& fill, const std::string& cls) = 0;
  virtual void frame(double x, double y, double w, double h, const Color& stroke, double width, const std::string& cls) = 0;
  virtual void line(double x0, double y0, double x1, double y1, const Color& stroke, double width, const std::string& cls) = 0;
  virtual void polyline(const std::vector<Point2>& points, const Color& stroke, double width, bool dashed,
                        const std::string& cls, const std::string& series) = 0;
  virtual void circles(const std::vector<Point2>& centers, double radius, const Color& fill, const std::string& cls,
                       const std::string& series) = 0;
  /// rotated: text runs bottom-to-top (y-axis labels).
  virtual void text(double x, double y, const std::string& s, double size, Anchor anchor, bool rotated, bool bold,
                    const std::string& cls) = 0;
  virtual void push_clip(double x, double y, double w, double h) = 0;
  virtual void pop_clip() = 0;
  /// The finished file (PNG bytes or SVG text).
  virtual std::string finish() = 0;
};

/// Width [px] of `s` at font `size` (Cairo toy font, sans-serif).
double text_width(const std::string& s, double size, bool bold = false);

std::unique_ptr<Canvas> make_cairo_png_canvas(int width, int height, const Color& background);
std::unique_ptr<Canvas> make_svg_canvas(int width, int height, const Color& background);

}  // namespace rpk::viz::internal
