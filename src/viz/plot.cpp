// Figure layout shared by the PNG and SVG backends: data ranges, "nice" ticks (Heckbert, "Nice numbers
// for graph labels", Graphics Gems, 1990), axes, grid, legend, line / scatter series and bar groups.
#include "rpk/viz/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"
#include "viz/internal/canvas.hpp"

namespace rpk::viz {
namespace {

using internal::Anchor;
using internal::Canvas;
using internal::Point2;

const Color kInk{0.1f, 0.1f, 0.1f};
const Color kGrid{0.88f, 0.88f, 0.88f};

// Heckbert's nicenum: a number 1, 2, 5 or 10 times a power of ten close to x.
double nice_number(double x, bool round) {
  const double e = std::floor(std::log10(x));
  const double f = x / std::pow(10.0, e);
  double nf;
  if (round) nf = f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10;
  else nf = f <= 1 ? 1 : f <= 2 ? 2 : f <= 5 ? 5 : 10;
  return nf * std::pow(10.0, e);
}

double tick_step(const std::vector<double>& ticks) { return ticks.size() >= 2 ? ticks[1] - ticks[0] : 1.0; }

std::string tick_label(double v, double step) {
  if (std::abs(v) < step * 1e-9) v = 0.0;
  const int decimals = std::max(0, int(-std::floor(std::log10(step) + 1e-9)));
  char buf[48];
  if (std::abs(v) >= 1e6 || (std::abs(v) > 0 && std::abs(v) < 1e-4)) std::snprintf(buf, sizeof buf, "%.3g", v);
  else std::snprintf(buf, sizeof buf, "%.*f", std::min(decimals, 8), v);
  return buf;
}

AxisRange padded(double lo, double hi) {
  if (!(lo <= hi)) return {0.0, 1.0};
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(lo))) {
    const double pad = std::abs(lo) > 0 ? std::abs(lo) * 0.1 : 0.5;
    return {lo - pad, hi + pad};
  }
  const double pad = 0.04 * (hi - lo);
  return {lo - pad, hi + pad};
}

void check_size(const FigureSettings& s) {
  if (s.width < 100 || s.height < 80 || s.width > 10000 || s.height > 10000)
    throw InvalidArgument("figure: width x height must be within [100, 10000] x [80, 10000] px, got " +
                          std::to_string(s.width) + " x " + std::to_string(s.height));
  if (!(s.font_size > 3.0 && s.font_size < 200.0)) throw InvalidArgument("figure: font_size must be in (3, 200) px");
}

std::unique_ptr<Canvas> make_canvas(FigureFormat f, const FigureSettings& s) {
  return f == FigureFormat::png ? internal::make_cairo_png_canvas(s.width, s.height, s.background)
                                : internal::make_svg_canvas(s.width, s.height, s.background);
}

struct Frame {
  double left, top, width, height;
  AxisRange x, y;
  double X(double v) const { return left + (v - x.min) / (x.max - x.min) * width; }
  double Y(double v) const { return top + height - (v - y.min) / (y.max - y.min) * height; }
};

struct LegendEntry {
  std::string name;
  Color color;
  bool line, marker, dashed, swatch;
};

void draw_legend(Canvas& c, const Frame& f, const std::vector<LegendEntry>& entries, double fs) {
  if (entries.empty()) return;
  double text_w = 0;
  for (const auto& e : entries) text_w = std::max(text_w, internal::text_width(e.name, fs));
  const double row = fs * 1.45, sample = 26.0, pad = fs * 0.5;
  const double w = pad * 3 + sample + text_w, h = pad * 2 + row * double(entries.size()) - (row - fs);
  const double x0 = f.left + f.width - w - 8, y0 = f.top + 8;
  c.rect(x0, y0, w, h, Color(1, 1, 1), "legend-box");
  c.frame(x0, y0, w, h, Color(0.7f, 0.7f, 0.7f), 1.0, "legend-box");
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const auto& e = entries[i];
    const double cy = y0 + pad + double(i) * row + fs * 0.5;
    if (e.swatch) c.rect(x0 + pad, cy - fs * 0.4, sample, fs * 0.8, e.color, "legend");
    if (e.line) c.polyline({{x0 + pad, cy}, {x0 + pad + sample, cy}}, e.color, 2.0, e.dashed, "legend", e.name);
    if (e.marker) c.circles({{x0 + pad + sample / 2, cy}}, 3.0, e.color, "legend", e.name);
    c.text(x0 + pad * 2 + sample, cy + fs * 0.35, e.name, fs, Anchor::start, false, false, "legend");
  }
}

// Axes box, grid, ticks and labels, title. Returns nothing; series are drawn by the caller inside.
void draw_axes(Canvas& c, const Frame& f, const std::vector<double>& xt, const std::vector<double>& yt,
               const std::vector<std::string>& xt_labels, const std::string& title, const std::string& xl,
               const std::string& yl, bool grid, double fs, const FigureSettings& s, double y_label_x) {
  if (grid) {
    for (double t : xt) c.line(f.X(t), f.top, f.X(t), f.top + f.height, kGrid, 1.0, "grid");
    for (double t : yt) c.line(f.left, f.Y(t), f.left + f.width, f.Y(t), kGrid, 1.0, "grid");
  }
  c.frame(f.left, f.top, f.width, f.height, kInk, 1.2, "axes");
  const double ys = tick_step(yt);
  for (std::size_t i = 0; i < xt.size(); ++i) {
    const double x = f.X(xt[i]);
    c.line(x, f.top + f.height, x, f.top + f.height + 5, kInk, 1.0, "tick");
    c.text(x, f.top + f.height + 6 + fs, xt_labels[i], fs * 0.9, Anchor::middle, false, false, "tick-label");
  }
  for (double t : yt) {
    const double y = f.Y(t);
    c.line(f.left - 5, y, f.left, y, kInk, 1.0, "tick");
    c.text(f.left - 8, y + fs * 0.32, tick_label(t, ys), fs * 0.9, Anchor::end, false, false, "tick-label");
  }
  if (!xl.empty()) c.text(f.left + f.width / 2, s.height - fs * 0.6, xl, fs, Anchor::middle, false, false, "xlabel");
  if (!yl.empty()) c.text(y_label_x, f.top + f.height / 2, yl, fs, Anchor::middle, true, false, "ylabel");
  if (!title.empty()) c.text(s.width / 2.0, fs * 1.5, title, fs * 1.2, Anchor::middle, false, true, "title");
}

std::vector<double> ticks_within(const AxisRange& r, int target) {
  std::vector<double> t;
  for (double v : nice_ticks(r.min, r.max, target))
    if (v >= r.min - 1e-9 * (r.max - r.min) && v <= r.max + 1e-9 * (r.max - r.min)) t.push_back(v);
  return t;
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) throw InvalidArgument("nice_ticks: range must be finite");
  if (lo > hi) std::swap(lo, hi);
  if (target < 2) target = 2;
  if (hi - lo < 1e-300) return {lo};
  const double range = nice_number(hi - lo, false);
  const double d = nice_number(range / double(target - 1), true);
  const double start = std::floor(lo / d) * d, stop = std::ceil(hi / d) * d;
  std::vector<double> out;
  for (double v = start; v <= stop + 0.5 * d; v += d) out.push_back(std::abs(v) < 1e-12 * d ? 0.0 : v);
  return out;
}

FigureFormat figure_format_from_path(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  if (ext == ".png") return FigureFormat::png;
  if (ext == ".svg") return FigureFormat::svg;
  throw InvalidArgument(path.string() + ": figure files must end in .png or .svg");
}

std::string draw_figure(const LinePlot& plot, FigureFormat format, const FigureSettings& s) {
  check_size(s);
  double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const auto& sr = plot.series[k];
    if (sr.x.size() != sr.y.size())
      throw InvalidArgument("plot series '" + sr.name + "' has " + std::to_string(sr.x.size()) + " x values and " +
                            std::to_string(sr.y.size()) + " y values");
    for (std::size_t i = 0; i < sr.x.size(); ++i)
      if (std::isfinite(sr.x[i]) && std::isfinite(sr.y[i])) {
        xmin = std::min(xmin, sr.x[i]); xmax = std::max(xmax, sr.x[i]);
        ymin = std::min(ymin, sr.y[i]); ymax = std::max(ymax, sr.y[i]);
      }
  }
  const bool has_data = xmin <= xmax;
  AxisRange xr = plot.axes.x_range.value_or(has_data ? padded(xmin, xmax) : AxisRange{0, 1});
  AxisRange yr = plot.axes.y_range.value_or(has_data ? padded(ymin, ymax) : AxisRange{0, 1});
  if (!(xr.max > xr.min) || !(yr.max > yr.min)) throw InvalidArgument("plot: axis ranges must have max > min");

  const double fs = s.font_size;
  // Margins from the widest y tick label (estimated on the unadjusted range; equal aspect only widens it).
  double ytw = 0;
  {
    const auto yt = ticks_within(yr, 6);
    for (double t : yt) ytw = std::max(ytw, internal::text_width(tick_label(t, tick_step(yt)), fs * 0.9));
  }
  const double left = 14 + (plot.axes.y_label.empty() ? 0 : fs * 1.6) + ytw + 10;
  const double top = plot.axes.title.empty() ? fs : fs * 2.6;
  const double bottom = fs * 2.0 + (plot.axes.x_label.empty() ? 0 : fs * 1.6) + 6;
  const double right = 18;
  Frame f{left, top, s.width - left - right, s.height - top - bottom, xr, yr};
  if (f.width < 20 || f.height < 20) throw InvalidArgument("plot: figure too small for its labels");
  if (plot.axes.equal_aspect) {  // same metres per pixel on both axes: widen the tighter axis
    const double ux = (xr.max - xr.min) / f.width, uy = (yr.max - yr.min) / f.height;
    if (ux > uy) {
      const double c = 0.5 * (yr.min + yr.max), h = 0.5 * ux * f.height;
      f.y = {c - h, c + h};
    } else {
      const double c = 0.5 * (xr.min + xr.max), h = 0.5 * uy * f.width;
      f.x = {c - h, c + h};
    }
  }
  const int x_target = std::max(3, int(f.width / 90));
  const auto xt = ticks_within(f.x, x_target), yt = ticks_within(f.y, std::max(3, int(f.height / 60)));
  std::vector<std::string> xl;
  for (double t : xt) xl.push_back(tick_label(t, tick_step(xt)));

  auto c = make_canvas(format, s);
  draw_axes(*c, f, xt, yt, xl, plot.axes.title, plot.axes.x_label, plot.axes.y_label, plot.axes.grid, fs, s, 14 + fs * 0.8);
  c->push_clip(f.left, f.top, f.width, f.height);
  std::vector<LegendEntry> legend;
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const auto& sr = plot.series[k];
    const Color col = sr.color.value_or(series_color(k));
    const bool lines = sr.style != SeriesStyle::points, markers = sr.style != SeriesStyle::line;
    std::vector<Point2> run, all;
    auto flush = [&] {
      if (lines && run.size() >= 2) c->polyline(run, col, sr.line_width, sr.dashed, "series", sr.name);
      run.clear();
    };
    for (std::size_t i = 0; i < sr.x.size(); ++i) {
      if (!std::isfinite(sr.x[i]) || !std::isfinite(sr.y[i])) {
        flush();
        continue;
      }
      run.emplace_back(f.X(sr.x[i]), f.Y(sr.y[i]));
      all.push_back(run.back());
    }
    flush();
    if (markers) c->circles(all, sr.marker_radius, col, "series-points", sr.name);
    if (!sr.name.empty()) legend.push_back({sr.name, col, lines, markers, sr.dashed, false});
  }
  c->pop_clip();
  if (!has_data)
    c->text(f.left + f.width / 2, f.top + f.height / 2, "no data", fs * 1.2, Anchor::middle, false, false, "note");
  if (plot.axes.legend) draw_legend(*c, f, legend, fs);
  return c->finish();
}

std::string draw_figure(const BarChart& chart, FigureFormat format, const FigureSettings& s) {
  check_size(s);
  if (chart.categories.empty()) throw InvalidArgument("bar chart: no categories");
  if (chart.groups.empty()) throw InvalidArgument("bar chart: no value groups");
  double vmin = 0, vmax = 0;
  for (const auto& g : chart.groups) {
    if (g.values.size() != chart.categories.size())
      throw InvalidArgument("bar chart group '" + g.name + "' has " + std::to_string(g.values.size()) + " values for " +
                            std::to_string(chart.categories.size()) + " categories");
    for (double v : g.values)
      if (std::isfinite(v)) { vmin = std::min(vmin, v); vmax = std::max(vmax, v); }
  }
  AxisRange yr{vmin, vmax > vmin ? vmax : vmin + 1};
  yr.max += 0.06 * (yr.max - yr.min);
  if (vmin < 0) yr.min -= 0.06 * (yr.max - yr.min);
  const double fs = s.font_size;
  const auto yt0 = ticks_within(yr, 6);
  double ytw = 0;
  for (double t : yt0) ytw = std::max(ytw, internal::text_width(tick_label(t, tick_step(yt0)), fs * 0.9));
  const double left = 14 + (chart.y_label.empty() ? 0 : fs * 1.6) + ytw + 10;
  const double top = chart.title.empty() ? fs : fs * 2.6;
  const double bottom = fs * 2.0 + (chart.x_label.empty() ? 0 : fs * 1.6) + 6;
  Frame f{left, top, s.width - left - 18, s.height - top - bottom, {0.0, double(chart.categories.size())}, yr};
  if (f.width < 20 || f.height < 20) throw InvalidArgument("bar chart: figure too small for its labels");
  const auto yt = ticks_within(yr, std::max(3, int(f.height / 60)));
  std::vector<double> xt;
  for (std::size_t i = 0; i < chart.categories.size(); ++i) xt.push_back(double(i) + 0.5);
  auto c = make_canvas(format, s);
  draw_axes(*c, f, xt, yt, chart.categories, chart.title, chart.x_label, chart.y_label, false, fs, s, 14 + fs * 0.8);
  for (double t : yt) c->line(f.left, f.Y(t), f.left + f.width, f.Y(t), kGrid, 0.8, "grid");
  const double slot = 0.8 / double(chart.groups.size());
  std::vector<LegendEntry> legend;
  for (std::size_t g = 0; g < chart.groups.size(); ++g) {
    const Color col = chart.groups[g].color.value_or(series_color(g));
    for (std::size_t i = 0; i < chart.categories.size(); ++i) {
      const double v = chart.groups[g].values[i];
      if (!std::isfinite(v)) continue;
      const double x0 = f.X(double(i) + 0.1 + slot * double(g)), x1 = f.X(double(i) + 0.1 + slot * double(g + 1));
      const double y0 = f.Y(std::max(0.0, v)), y1 = f.Y(std::min(0.0, v));
      c->rect(x0, y0, std::max(1.0, x1 - x0 - 1), std::max(0.5, y1 - y0), col, "bar");
    }
    if (!chart.groups[g].name.empty()) legend.push_back({chart.groups[g].name, col, false, false, false, true});
  }
  if (vmin < 0) c->line(f.left, f.Y(0), f.left + f.width, f.Y(0), kInk, 1.0, "zero");
  if (chart.legend) draw_legend(*c, f, legend, fs);
  return c->finish();
}

namespace {
template <class Fig>
void write_any(const std::filesystem::path& path, const Fig& fig, const FigureSettings& s) {
  const FigureFormat format = figure_format_from_path(path);
  const std::string bytes = draw_figure(fig, format, s);
  io::write_file_atomically(path, [&](std::ostream& os) { os.write(bytes.data(), std::streamsize(bytes.size())); });
}
}  // namespace

void write_figure(const std::filesystem::path& path, const LinePlot& plot, const FigureSettings& s) { write_any(path, plot, s); }
void write_figure(const std::filesystem::path& path, const BarChart& chart, const FigureSettings& s) { write_any(path, chart, s); }

}  // namespace rpk::viz
