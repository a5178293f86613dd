#pragma once
// Image<T>: a row-major owning pixel buffer. Colour images are Image<Rgb8>, depth images Image<uint16_t>
// (raw sensor units; the depth scale comes from the dataset) or Image<float> in metres.
#include <array>
#include <cstdint>
#include <vector>

namespace rpk {

using Rgb8 = std::array<std::uint8_t, 3>;

template <class T>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<T> pixels;  ///< row-major, pixels[v * width + u]

  Image() = default;
  Image(int w, int h, const T& fill = T{}) : width(w), height(h), pixels(std::size_t(w) * std::size_t(h), fill) {}
  bool empty() const { return pixels.empty(); }
  std::size_t size() const { return pixels.size(); }
  T& at(int u, int v) { return pixels[std::size_t(v) * std::size_t(width) + std::size_t(u)]; }
  const T& at(int u, int v) const { return pixels[std::size_t(v) * std::size_t(width) + std::size_t(u)]; }
  bool contains(int u, int v) const { return u >= 0 && v >= 0 && u < width && v < height; }
};

using ColorImage = Image<Rgb8>;
using DepthImage16 = Image<std::uint16_t>;
using DepthImage = Image<float>;  ///< [m], 0 or NaN = no measurement
using GrayImage8 = Image<std::uint8_t>;
using GrayImage16 = Image<std::uint16_t>;

/// Convert raw 16-bit depth to metres: depth_m = raw / depth_scale (TUM/ICL: 5000, Redwood: 1000).
DepthImage depth_to_metres(const DepthImage16& raw, double depth_scale);
/// Convert metric depth to raw 16-bit (rounded, clamped; non-finite or <= 0 becomes 0).
DepthImage16 depth_to_raw(const DepthImage& metres, double depth_scale);

}  // namespace rpk
