// Canvas backend writing SVG 1.1 by hand: text stays text, each data run is one <polyline>, and
// classes (series, legend, tick, title, xlabel, ylabel) make the structure machine-checkable.
#include <cstdio>
#include <sstream>

#include "viz/internal/canvas.hpp"

namespace rpk::viz::internal {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string attr_class(const std::string& cls) { return cls.empty() ? std::string() : " class=\"" + escape(cls) + "\""; }
std::string attr_series(const std::string& s) { return s.empty() ? std::string() : " data-series=\"" + escape(s) + "\""; }

class SvgCanvas final : public Canvas {
 public:
  SvgCanvas(int w, int h, const Color& bg) {
    out_ << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << w << "\" height=\"" << h
         << "\" viewBox=\"0 0 " << w << ' ' << h << "\" font-family=\"sans-serif\">\n"
         << "<rect class=\"background\" x=\"0\" y=\"0\" width=\"" << w << "\" height=\"" << h << "\" fill=\"" << to_hex(bg)
         << "\"/>\n";
  }
  void rect(double x, double y, double w, double h, const Color& fill, const std::string& cls) override {
    out_ << "<rect" << attr_class(cls) << " x=\"" << num(x) << "\" y=\"" << num(y) << "\" width=\"" << num(w)
         << "\" height=\"" << num(h) << "\" fill=\"" << to_hex(fill) << "\"/>\n";
  }
  void frame(double x, double y, double w, double h, const Color& stroke, double width, const std::string& cls) override {
    out_ << "<rect" << attr_class(cls) << " x=\"" << num(x) << "\" y=\"" << num(y) << "\" width=\"" << num(w)
         << "\" height=\"" << num(h) << "\" fill=\"none\" stroke=\"" << to_hex(stroke) << "\" stroke-width=\"" << num(width)
         << "\"/>\n";
  }
  void line(double x0, double y0, double x1, double y1, const Color& stroke, double width, const std::string& cls) override {
    out_ << "<line" << attr_class(cls) << " x1=\"" << num(x0) << "\" y1=\"" << num(y0) << "\" x2=\"" << num(x1) << "\" y2=\""
         << num(y1) << "\" stroke=\"" << to_hex(stroke) << "\" stroke-width=\"" << num(width) << "\"/>\n";
  }
  void polyline(const std::vector<Point2>& pts, const Color& stroke, double width, bool dashed, const std::string& cls,
                const std::string& series) override {
    if (pts.size() < 2) return;
    out_ << "<polyline" << attr_class(cls) << attr_series(series) << " fill=\"none\" stroke=\"" << to_hex(stroke)
         << "\" stroke-width=\"" << num(width) << "\" stroke-linejoin=\"round\"" << (dashed ? " stroke-dasharray=\"6,4\"" : "")
         << " points=\"";
    for (std::size_t i = 0; i < pts.size(); ++i) out_ << (i ? " " : "") << num(pts[i].first) << ',' << num(pts[i].second);
    out_ << "\"/>\n";
  }
  void circles(const std::vector<Point2>& centers, double r, const Color& fill, const std::string& cls,
               const std::string& series) override {
    if (centers.empty()) return;
    out_ << "<g" << attr_class(cls) << attr_series(series) << " fill=\"" << to_hex(fill) << "\">\n";
    for (const auto& c : centers)
      out_ << "<circle cx=\"" << num(c.first) << "\" cy=\"" << num(c.second) << "\" r=\"" << num(r) << "\"/>\n";
    out_ << "</g>\n";
  }
  void text(double x, double y, const std::string& s, double size, Anchor anchor, bool rotated, bool bold,
            const std::string& cls) override {
    const char* a = anchor == Anchor::start ? "start" : anchor == Anchor::middle ? "middle" : "end";
    out_ << "<text" << attr_class(cls) << " x=\"" << num(x) << "\" y=\"" << num(y) << "\" font-size=\"" << num(size)
         << "\" text-anchor=\"" << a << "\" fill=\"#1a1a1a\"" << (bold ? " font-weight=\"bold\"" : "");
    if (rotated) out_ << " transform=\"rotate(-90 " << num(x) << ' ' << num(y) << ")\"";
    out_ << '>' << escape(s) << "</text>\n";
  }
  void push_clip(double x, double y, double w, double h) override {
    const int id = ++clip_count_;
    out_ << "<clipPath id=\"clip" << id << "\"><rect x=\"" << num(x) << "\" y=\"" << num(y) << "\" width=\"" << num(w)
         << "\" height=\"" << num(h) << "\"/></clipPath>\n<g clip-path=\"url(#clip" << id << ")\">\n";
  }
  void pop_clip() override { out_ << "</g>\n"; }
  std::string finish() override {
    out_ << "</svg>\n";
    return out_.str();
  }

 private:
  std::ostringstream out_;
  int clip_count_ = 0;
};

}  // namespace

std::unique_ptr<Canvas> make_svg_canvas(int width, int height, const Color& background) {
  return std::make_unique<SvgCanvas>(width, height, background);
}

}  // namespace rpk::viz::internal
