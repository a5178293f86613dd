#include "rpk/core/image.hpp"

#include <cmath>

#include "rpk/core/error.hpp"

namespace rpk {

DepthImage depth_to_metres(const DepthImage16& raw, double depth_scale) {
  if (!(depth_scale > 0) || !std::isfinite(depth_scale)) throw InvalidArgument("depth_scale must be positive and finite");
  DepthImage out(raw.width, raw.height, 0.0f);
  const float inv = float(1.0 / depth_scale);
  for (std::size_t i = 0; i < raw.pixels.size(); ++i) out.pixels[i] = float(raw.pixels[i]) * inv;
  return out;
}

DepthImage16 depth_to_raw(const DepthImage& metres, double depth_scale) {
  if (!(depth_scale > 0) || !std::isfinite(depth_scale)) throw InvalidArgument("depth_scale must be positive and finite");
  DepthImage16 out(metres.width, metres.height, 0);
  for (std::size_t i = 0; i < metres.pixels.size(); ++i) {
    const double d = metres.pixels[i];
    if (!std::isfinite(d) || d <= 0) continue;
    out.pixels[i] = std::uint16_t(std::min(65535.0, std::round(d * depth_scale)));
  }
  return out;
}

}  // namespace rpk
