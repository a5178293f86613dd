// PNG reading and writing with libpng. libpng reports errors by longjmp; all libpng calls live in
// decode_png / encode_png, whose frames hold only trivially destructible locals across setjmp, and
// results go to objects owned by the caller. Files are read in one bulk read and written via AtomicFile.
#include "rpk/io/image_io.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "io/internal/file_bytes.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"

namespace rpk::io {

namespace {

struct PngState {
  const unsigned char* data = nullptr;
  std::size_t size = 0;
  std::size_t pos = 0;
  char message[256] = {};
};

struct DecodedPng {
  std::uint32_t width = 0, height = 0;
  int channels = 0;   // after palette expansion: 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA
  int bit_depth = 0;  // 8 or 16 (16-bit samples already in host order)
  std::vector<unsigned char> pixels;
  std::vector<png_bytep> rows;
};

void on_error(png_structp png, png_const_charp msg) {
  auto* st = static_cast<PngState*>(png_get_error_ptr(png));
  std::snprintf(st->message, sizeof st->message, "%s", msg ? msg : "libpng error");
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

void read_from_memory(png_structp png, png_bytep out, png_size_t n) {
  auto* st = static_cast<PngState*>(png_get_io_ptr(png));
  if (st->size - st->pos < n) png_error(png, "truncated PNG data");
  std::memcpy(out, st->data + st->pos, n);
  st->pos += n;
}

// Returns false with st.message set on failure.
bool decode_png(PngState& st, DecodedPng& out) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &st, on_error, on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, &st, read_from_memory);
  png_read_info(png, info);
  const int color_type = png_get_color_type(png, info);
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color_type == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_bit_depth(png, info) == 16 && internal::host_is_little_endian()) png_set_swap(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  out.width = png_get_image_width(png, info);
  out.height = png_get_image_height(png, info);
  out.channels = png_get_channels(png, info);
  out.bit_depth = png_get_bit_depth(png, info);
  const std::size_t row_bytes = png_get_rowbytes(png, info);
  out.pixels.resize(row_bytes * out.height);
  out.rows.resize(out.height);
  for (std::uint32_t r = 0; r < out.height; ++r) out.rows[r] = out.pixels.data() + r * row_bytes;
  png_read_image(png, out.rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

DecodedPng load_png(const std::filesystem::path& path) {
  const auto f = internal::read_file_bytes(path);
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (f.size() < 8 || std::memcmp(f.data(), sig, 8) != 0) throw ParseError(path, 0, "not a PNG file (bad signature at byte offset 0)");
  PngState st;
  st.data = reinterpret_cast<const unsigned char*>(f.data());
  st.size = f.size();
  DecodedPng out;
  if (!decode_png(st, out)) throw ParseError(path, 0, std::string("cannot decode PNG: ") + (st.message[0] ? st.message : "out of memory"));
  if (out.bit_depth != 8 && out.bit_depth != 16) throw ParseError(path, 0, "unsupported PNG bit depth " + std::to_string(out.bit_depth));
  return out;
}

// Sample c of pixel i as 8 or 16 bits.
inline unsigned sample(const DecodedPng& d, std::size_t i, int c) {
  const std::size_t k = i * std::size_t(d.channels) + std::size_t(c);
  if (d.bit_depth == 8) return d.pixels[k];
  std::uint16_t v;
  std::memcpy(&v, d.pixels.data() + 2 * k, 2);
  return v;
}

void write_to_vector(png_structp png, png_bytep data, png_size_t n) {
  auto* buf = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  buf->insert(buf->end(), data, data + n);
}
void flush_nothing(png_structp) {}

// color_type PNG_COLOR_TYPE_GRAY / RGB; bit depth 8 / 16 (16-bit rows in host order).
bool encode_png(PngState& st, std::vector<unsigned char>& out, std::uint32_t w, std::uint32_t h, int color_type, int depth,
                std::vector<png_bytep>& rows) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &st, on_error, on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &out, write_to_vector, flush_nothing);
  png_set_IHDR(png, info, w, h, depth, color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);
  png_write_info(png, info);
  if (depth == 16 && internal::host_is_little_endian()) png_set_swap(png);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

template <class T>
void save_png(const std::filesystem::path& path, const Image<T>& image, int color_type, int depth) {
  if (image.width <= 0 || image.height <= 0 || image.pixels.size() != std::size_t(image.width) * std::size_t(image.height))
    throw InvalidArgument(path.string() + ": cannot write an empty or inconsistent image (" + std::to_string(image.width) + " x " +
                          std::to_string(image.height) + ", " + std::to_string(image.pixels.size()) + " pixels)");
  std::vector<png_bytep> rows(std::size_t(image.height));
  auto* base = reinterpret_cast<unsigned char*>(const_cast<T*>(image.pixels.data()));
  for (int r = 0; r < image.height; ++r) rows[std::size_t(r)] = base + std::size_t(r) * std::size_t(image.width) * sizeof(T);
  std::vector<unsigned char> bytes;
  PngState st;
  if (!encode_png(st, bytes, std::uint32_t(image.width), std::uint32_t(image.height), color_type, depth, rows))
    throw IoError(path, std::string("cannot encode PNG: ") + (st.message[0] ? st.message : "out of memory"));
  AtomicFile file(path);
  file.stream().write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  file.commit();
}

}  // namespace

ColorImage read_color_png(const std::filesystem::path& path) {
  const DecodedPng d = load_png(path);
  ColorImage img(int(d.width), int(d.height));
  const int shift = d.bit_depth == 16 ? 8 : 0;
  const bool grey = d.channels <= 2;
  for (std::size_t i = 0; i < img.size(); ++i)
    for (int c = 0; c < 3; ++c) img.pixels[i][std::size_t(c)] = std::uint8_t(sample(d, i, grey ? 0 : c) >> shift);
  return img;
}

GrayImage8 read_gray_png(const std::filesystem::path& path) {
  const DecodedPng d = load_png(path);
  GrayImage8 img(int(d.width), int(d.height));
  const int shift = d.bit_depth == 16 ? 8 : 0;
  for (std::size_t i = 0; i < img.size(); ++i) {
    if (d.channels <= 2) {
      img.pixels[i] = std::uint8_t(sample(d, i, 0) >> shift);
    } else {  // ITU-R BT.601 luma
      const double y = 0.299 * sample(d, i, 0) + 0.587 * sample(d, i, 1) + 0.114 * sample(d, i, 2);
      img.pixels[i] = std::uint8_t(std::min(255.0, std::round(y / double(1 << shift))));
    }
  }
  return img;
}

DepthImage16 read_depth_png(const std::filesystem::path& path) {
  const DecodedPng d = load_png(path);
  if (d.channels > 2)
    throw ParseError(path, 0, "expected a single-channel (grey) depth PNG, found " + std::to_string(d.channels) + " channels");
  DepthImage16 img(int(d.width), int(d.height));
  for (std::size_t i = 0; i < img.size(); ++i) img.pixels[i] = std::uint16_t(sample(d, i, 0));
  return img;
}

void write_color_png(const std::filesystem::path& path, const ColorImage& image) { save_png(path, image, PNG_COLOR_TYPE_RGB, 8); }
void write_depth_png(const std::filesystem::path& path, const DepthImage16& image) { save_png(path, image, PNG_COLOR_TYPE_GRAY, 16); }
void write_gray_png(const std::filesystem::path& path, const GrayImage8& image) { save_png(path, image, PNG_COLOR_TYPE_GRAY, 8); }

}  // namespace rpk::io
