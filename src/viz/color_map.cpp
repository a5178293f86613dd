// Palettes and scalar maps. The label palette starts with Okabe & Ito's eight colour-blind-safe
// colours (2008) and continues with Paul Tol's muted scheme; viridis is sampled at 9 knots from the
// published map (van der Walt & Smith, 2015) and interpolated linearly between them.
#include "rpk/viz/color_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "rpk/core/error.hpp"

namespace rpk::viz {
namespace {

// Order chosen so neighbouring labels are far apart in hue; black is left out (it is the text colour).
constexpr std::array<std::array<float, 3>, 16> kPalette{{
    {0.000f, 0.447f, 0.698f},  // blue (Okabe-Ito)
    {0.902f, 0.624f, 0.000f},  // orange
    {0.000f, 0.620f, 0.451f},  // bluish green
    {0.835f, 0.369f, 0.000f},  // vermillion
    {0.800f, 0.475f, 0.655f},  // reddish purple
    {0.337f, 0.706f, 0.914f},  // sky blue
    {0.941f, 0.894f, 0.259f},  // yellow
    {0.200f, 0.133f, 0.533f},  // indigo (Tol muted)
    {0.533f, 0.800f, 0.933f},  // cyan
    {0.267f, 0.667f, 0.600f},  // teal
    {0.067f, 0.467f, 0.200f},  // green
    {0.600f, 0.600f, 0.200f},  // olive
    {0.867f, 0.800f, 0.467f},  // sand
    {0.800f, 0.400f, 0.467f},  // rose
    {0.533f, 0.133f, 0.333f},  // wine
    {0.667f, 0.267f, 0.600f},  // purple
}};

constexpr std::array<std::array<float, 3>, 9> kViridis{{
    {0.267004f, 0.004874f, 0.329415f},
    {0.282623f, 0.140926f, 0.457517f},
    {0.253935f, 0.265254f, 0.529983f},
    {0.206756f, 0.371758f, 0.553117f},
    {0.163625f, 0.471133f, 0.558148f},
    {0.127568f, 0.566949f, 0.550556f},
    {0.134692f, 0.658636f, 0.517649f},
    {0.477504f, 0.821444f, 0.318195f},
    {0.993248f, 0.906157f, 0.143936f},
}};

Color from(const std::array<float, 3>& c) { return {c[0], c[1], c[2]}; }

// SplitMix64 finalizer: a fixed integer hash, identical on every platform.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

std::size_t palette_size() { return kPalette.size(); }

Color label_color(std::int32_t label) {
  if (label < 0) return {0.6f, 0.6f, 0.6f};
  if (std::size_t(label) < kPalette.size()) return from(kPalette[std::size_t(label)]);
  const std::uint64_t h = mix(std::uint64_t(label));
  const Color base = from(kPalette[h % kPalette.size()]);
  // Shift lightness by up to +-25 % so hashed labels that share a palette entry still differ.
  const float shift = (float((h >> 32) % 1001) / 1000.0f - 0.5f) * 0.5f;
  const Color target = shift > 0 ? Color(1, 1, 1) : Color(0, 0, 0);
  return base + std::abs(shift) * (target - base);
}

Color series_color(std::size_t index) { return from(kPalette[index % kPalette.size()]); }

Color viridis(float t) {
  if (!std::isfinite(t)) return {0.5f, 0.5f, 0.5f};
  t = std::clamp(t, 0.0f, 1.0f);
  const float x = t * float(kViridis.size() - 1);
  const std::size_t i = std::min<std::size_t>(std::size_t(x), kViridis.size() - 2);
  const float f = x - float(i);
  return (1.0f - f) * from(kViridis[i]) + f * from(kViridis[i + 1]);
}

float ScalarRange::normalized(float v) const {
  if (!(max > min)) return 0.5f;
  return std::clamp((v - min) / (max - min), 0.0f, 1.0f);
}

ScalarRange robust_range(const std::vector<float>& values, double lo_quantile, double hi_quantile) {
  if (!(lo_quantile >= 0.0 && lo_quantile <= hi_quantile && hi_quantile <= 1.0))
    throw InvalidArgument("robust_range: quantiles must satisfy 0 <= lo <= hi <= 1");
  std::vector<float> finite;
  finite.reserve(values.size());
  for (float v : values)
    if (std::isfinite(v)) finite.push_back(v);
  if (finite.empty()) throw InvalidArgument("robust_range: no finite value among " + std::to_string(values.size()));
  auto at = [&](double q) {
    const std::size_t k = std::size_t(std::lround(q * double(finite.size() - 1)));
    std::nth_element(finite.begin(), finite.begin() + std::ptrdiff_t(k), finite.end());
    return finite[k];
  };
  ScalarRange r;
  r.min = at(lo_quantile);
  r.max = at(hi_quantile);
  return r;
}

Rgb8 to_rgb8(const Color& c) {
  Rgb8 out;
  for (int k = 0; k < 3; ++k) {
    const float v = std::isfinite(c[k]) ? std::clamp(c[k], 0.0f, 1.0f) : 0.0f;
    out[std::size_t(k)] = std::uint8_t(std::lround(v * 255.0f));
  }
  return out;
}

std::string to_hex(const Color& c) {
  const Rgb8 b = to_rgb8(c);
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", b[0], b[1], b[2]);
  return buf;
}

}  // namespace rpk::viz
