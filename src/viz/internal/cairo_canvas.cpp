// Canvas backend that rasterizes with Cairo and encodes PNG in memory (then written atomically).
#include <cairo.h>

#include "rpk/core/error.hpp"
#include "viz/internal/canvas.hpp"

namespace rpk::viz::internal {
namespace {

void set_color(cairo_t* cr, const Color& c) { cairo_set_source_rgb(cr, c[0], c[1], c[2]); }

void select_font(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

cairo_status_t append_to_string(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

class CairoPngCanvas final : public Canvas {
 public:
  CairoPngCanvas(int w, int h, const Color& bg) {
    surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    cr_ = cairo_create(surface_);
    set_color(cr_, bg);
    cairo_paint(cr_);
  }
  ~CairoPngCanvas() override {
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
  }
  CairoPngCanvas(const CairoPngCanvas&) = delete;
  CairoPngCanvas& operator=(const CairoPngCanvas&) = delete;

  void rect(double x, double y, double w, double h, const Color& fill, const std::string&) override {
    set_color(cr_, fill);
    cairo_rectangle(cr_, x, y, w, h);
    cairo_fill(cr_);
  }
  void frame(double x, double y, double w, double h, const Color& stroke, double width, const std::string&) override {
    set_color(cr_, stroke);
    cairo_set_line_width(cr_, width);
    cairo_rectangle(cr_, x, y, w, h);
    cairo_stroke(cr_);
  }
  void line(double x0, double y0, double x1, double y1, const Color& stroke, double width, const std::string&) override {
    set_color(cr_, stroke);
    cairo_set_line_width(cr_, width);
    cairo_move_to(cr_, x0, y0);
    cairo_line_to(cr_, x1, y1);
    cairo_stroke(cr_);
  }
  void polyline(const std::vector<Point2>& pts, const Color& stroke, double width, bool dashed, const std::string&,
                const std::string&) override {
    if (pts.size() < 2) return;
    set_color(cr_, stroke);
    cairo_set_line_width(cr_, width);
    cairo_set_line_join(cr_, CAIRO_LINE_JOIN_ROUND);
    const double dash[2] = {6.0, 4.0};
    cairo_set_dash(cr_, dash, dashed ? 2 : 0, 0.0);
    cairo_move_to(cr_, pts[0].first, pts[0].second);
    for (std::size_t i = 1; i < pts.size(); ++i) cairo_line_to(cr_, pts[i].first, pts[i].second);
    cairo_stroke(cr_);
    cairo_set_dash(cr_, nullptr, 0, 0.0);
  }
  void circles(const std::vector<Point2>& centers, double r, const Color& fill, const std::string&, const std::string&) override {
    set_color(cr_, fill);
    for (const auto& c : centers) {
      cairo_new_sub_path(cr_);
      cairo_arc(cr_, c.first, c.second, r, 0.0, 6.283185307179586);
    }
    cairo_fill(cr_);
  }
  void text(double x, double y, const std::string& s, double size, Anchor anchor, bool rotated, bool bold,
            const std::string&) override {
    select_font(cr_, size, bold);
    cairo_text_extents_t ext;
    cairo_text_extents(cr_, s.c_str(), &ext);
    const double shift = anchor == Anchor::start ? 0.0 : anchor == Anchor::middle ? ext.x_advance / 2 : ext.x_advance;
    cairo_save(cr_);
    cairo_set_source_rgb(cr_, 0.1, 0.1, 0.1);
    cairo_translate(cr_, x, y);
    if (rotated) cairo_rotate(cr_, -1.5707963267948966);
    cairo_move_to(cr_, -shift, 0.0);
    cairo_show_text(cr_, s.c_str());
    cairo_restore(cr_);
  }
  void push_clip(double x, double y, double w, double h) override {
    cairo_save(cr_);
    cairo_rectangle(cr_, x, y, w, h);
    cairo_clip(cr_);
  }
  void pop_clip() override { cairo_restore(cr_); }
  std::string finish() override {
    cairo_surface_flush(surface_);
    std::string out;
    if (cairo_surface_write_to_png_stream(surface_, append_to_string, &out) != CAIRO_STATUS_SUCCESS)
      throw Error("cairo could not encode the PNG");
    return out;
  }

 private:
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
};

}  // namespace

double text_width(const std::string& s, double size, bool bold) {
  static thread_local cairo_surface_t* scratch = cairo_image_surface_create(CAIRO_FORMAT_A8, 1, 1);
  cairo_t* cr = cairo_create(scratch);
  select_font(cr, size, bold);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, s.c_str(), &ext);
  cairo_destroy(cr);
  return ext.x_advance;
}

std::unique_ptr<Canvas> make_cairo_png_canvas(int width, int height, const Color& background) {
  return std::make_unique<CairoPngCanvas>(width, height, background);
}

}  // namespace rpk::viz::internal
