// Cairo overlays on rendered images. The image is copied into a Cairo RGB24 surface, drawn on, and
// copied back, so the renderer itself stays a plain z-buffer over rpk::ColorImage.
#include "viz/internal/overlay.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace rpk::viz::internal {
namespace {

class CairoOnImage {
 public:
  explicit CairoOnImage(ColorImage& image) : image_(image) {
    surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, image.width, image.height);
    cairo_surface_flush(surface_);
    unsigned char* data = cairo_image_surface_get_data(surface_);
    const int stride = cairo_image_surface_get_stride(surface_);
    for (int v = 0; v < image.height; ++v) {
      auto* row = reinterpret_cast<std::uint32_t*>(data + std::ptrdiff_t(v) * stride);
      for (int u = 0; u < image.width; ++u) {
        const Rgb8& p = image.at(u, v);
        row[u] = (std::uint32_t(p[0]) << 16) | (std::uint32_t(p[1]) << 8) | std::uint32_t(p[2]);
      }
    }
    cairo_surface_mark_dirty(surface_);
    cr_ = cairo_create(surface_);
    cairo_select_font_face(cr_, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }
  ~CairoOnImage() {
    cairo_destroy(cr_);
    cairo_surface_flush(surface_);
    const unsigned char* data = cairo_image_surface_get_data(surface_);
    const int stride = cairo_image_surface_get_stride(surface_);
    for (int v = 0; v < image_.height; ++v) {
      const auto* row = reinterpret_cast<const std::uint32_t*>(data + std::ptrdiff_t(v) * stride);
      for (int u = 0; u < image_.width; ++u)
        image_.at(u, v) = {std::uint8_t(row[u] >> 16), std::uint8_t(row[u] >> 8), std::uint8_t(row[u])};
    }
    cairo_surface_destroy(surface_);
  }
  CairoOnImage(const CairoOnImage&) = delete;
  CairoOnImage& operator=(const CairoOnImage&) = delete;
  cairo_t* cr() { return cr_; }

 private:
  ColorImage& image_;
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
};

void set_color(cairo_t* cr, const Color& c) { cairo_set_source_rgb(cr, c[0], c[1], c[2]); }

// Enough decimals to tell the bar's ticks apart (two more than the range's order of magnitude).
std::string format_value(float v, float span) {
  char buf[32];
  if (!(span > 0.0f) || span >= 1e6f || span < 1e-6f) {
    std::snprintf(buf, sizeof buf, "%.3g", double(v));
    return buf;
  }
  const int decimals = std::clamp(2 - int(std::floor(std::log10(double(span)))), 0, 8);
  std::snprintf(buf, sizeof buf, "%.*f", decimals, double(v));
  std::string out = buf;
  if (out[0] == '-' && out.find_first_not_of("0.", 1) == std::string::npos) out.erase(0, 1);  // "-0.00" -> "0.00"
  return out;
}

double font_size_for(const ColorImage& image) { return std::clamp(double(image.height) / 60.0, 9.0, 20.0); }

}  // namespace

void draw_color_bar(ColorImage& image, const ScalarRange& range, const std::string& caption) {
  if (image.width < 60 || image.height < 60) return;  // too small to carry a readable bar
  CairoOnImage c(image);
  cairo_t* cr = c.cr();
  const double fs = font_size_for(image);
  cairo_set_font_size(cr, fs);
  const double bar_w = std::max(8.0, image.width * 0.018), bar_h = image.height * 0.6;
  const double x0 = image.width - bar_w - 5.5 * fs, y0 = (image.height - bar_h) / 2.0;
  const int steps = 64;
  for (int i = 0; i < steps; ++i) {
    const double t0 = double(i) / steps;
    set_color(cr, viridis(float(1.0 - (i + 0.5) / steps)));
    cairo_rectangle(cr, x0, y0 + t0 * bar_h, bar_w, bar_h / steps + 0.5);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, x0 + 0.5, y0 + 0.5, bar_w, bar_h);
  cairo_stroke(cr);
  for (int k = 0; k <= 2; ++k) {
    const double t = k / 2.0;
    const float value = range.min + float(t) * (range.max - range.min);
    const double y = y0 + (1.0 - t) * bar_h;
    cairo_move_to(cr, x0 + bar_w, y);
    cairo_line_to(cr, x0 + bar_w + 4, y);
    cairo_stroke(cr);
    cairo_move_to(cr, x0 + bar_w + 6, y + fs * 0.35);
    cairo_show_text(cr, format_value(value, range.max - range.min).c_str());
  }
  cairo_text_extents_t ext;
  cairo_text_extents(cr, caption.c_str(), &ext);
  cairo_move_to(cr, std::max(2.0, x0 + bar_w / 2 - ext.width / 2), y0 - fs * 0.8);
  cairo_show_text(cr, caption.c_str());
}

void draw_legend(ColorImage& image, const std::vector<std::string>& names, const std::vector<Color>& colors) {
  if (names.empty() || image.width < 40 || image.height < 40) return;
  CairoOnImage c(image);
  cairo_t* cr = c.cr();
  const double fs = font_size_for(image);
  cairo_set_font_size(cr, fs);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const double y = fs * 1.0 + double(i) * fs * 1.5;
    set_color(cr, i < colors.size() ? colors[i] : Color(0.5f, 0.5f, 0.5f));
    cairo_rectangle(cr, fs * 0.8, y, fs, fs);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_move_to(cr, fs * 2.2, y + fs * 0.85);
    cairo_show_text(cr, names[i].c_str());
  }
}

void draw_centered_note(ColorImage& image, const std::vector<std::string>& lines) {
  if (lines.empty() || image.width < 20 || image.height < 20) return;
  CairoOnImage c(image);
  cairo_t* cr = c.cr();
  const double fs = font_size_for(image) * 1.3;
  cairo_set_font_size(cr, fs);
  cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
  const double y0 = image.height / 2.0 - (double(lines.size()) - 1) * fs * 0.75;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    cairo_text_extents_t ext;
    cairo_text_extents(cr, lines[i].c_str(), &ext);
    cairo_move_to(cr, image.width / 2.0 - ext.width / 2 - ext.x_bearing, y0 + double(i) * fs * 1.5);
    cairo_show_text(cr, lines[i].c_str());
  }
}

void draw_footer(ColorImage& image, const std::string& text) {
  if (text.empty() || image.width < 40 || image.height < 40) return;
  CairoOnImage c(image);
  cairo_t* cr = c.cr();
  const double fs = font_size_for(image) * 0.85;
  cairo_set_font_size(cr, fs);
  cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  cairo_move_to(cr, fs * 0.6, image.height - fs * 0.6);
  cairo_show_text(cr, text.c_str());
}

}  // namespace rpk::viz::internal
