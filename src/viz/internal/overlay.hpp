#pragma once
// Text and colour-bar overlays drawn with Cairo onto a rendered ColorImage (internal to rpk::viz).
#include <string>
#include <vector>

#include "rpk/core/image.hpp"
#include "rpk/viz/color_map.hpp"

namespace rpk::viz::internal {

/// Vertical viridis bar at the right edge with min / max / mid tick labels and a caption.
void draw_color_bar(ColorImage& image, const ScalarRange& range, const std::string& caption);
/// Legend swatches with names in the top-left corner.
void draw_legend(ColorImage& image, const std::vector<std::string>& names, const std::vector<Color>& colors);
/// Lines of text centred in the image (used for "empty scene" notes).
void draw_centered_note(ColorImage& image, const std::vector<std::string>& lines);
/// One line of small text in the bottom-left corner.
void draw_footer(ColorImage& image, const std::string& text);

}  // namespace rpk::viz::internal
