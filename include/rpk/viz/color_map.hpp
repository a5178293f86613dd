#pragma once
// Colours for pictures: a stable colour-blind-safe palette for labels and series (Okabe & Ito,
// "Color Universal Design", 2008, extended with Tol's muted scheme), the viridis scalar map (van der
// Walt & Smith, matplotlib 2015), and robust value ranges for colour bars.
#include <cstdint>
#include <string>
#include <vector>

#include "rpk/core/image.hpp"
#include "rpk/core/point_cloud.hpp"

namespace rpk::viz {

/// RGB in [0, 1].
using Color = Vector3f;

/// Colour of a label value: labels 0..15 take the fixed palette in order, larger ones a hashed
/// position on it with a hashed lightness shift; -1 (no label) is grey. Same label, same colour, always.
Color label_color(std::int32_t label);
/// Colour of the i-th series / overlay (source, target, aligned, ...): the palette in order, cycling.
Color series_color(std::size_t index);
/// Number of entries in the fixed palette.
std::size_t palette_size();

/// viridis(t) for t in [0, 1] (clamped; NaN gives grey).
Color viridis(float t);

struct ScalarRange {
  float min = 0.0f;
  float max = 1.0f;
  /// t in [0, 1] for value v (clamped); a degenerate range maps everything to 0.5.
  float normalized(float v) const;
};

/// Range of the finite values between the lo and hi quantiles (robust to outliers). Throws
/// InvalidArgument when no value is finite.
ScalarRange robust_range(const std::vector<float>& values, double lo_quantile = 0.02, double hi_quantile = 0.98);

/// [0, 1] colour to 8-bit (rounded, clamped).
Rgb8 to_rgb8(const Color& c);
/// "#rrggbb".
std::string to_hex(const Color& c);

}  // namespace rpk::viz
