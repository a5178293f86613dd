#pragma once
// PNG images: 8-bit colour (RGB; grey and RGBA are converted), 8-bit grey, and 16-bit depth
// (raw sensor units; the dataset gives the depth scale: TUM / ICL 5000 per metre, Redwood 1000).
#include <filesystem>

#include "rpk/core/image.hpp"

namespace rpk::io {

ColorImage read_color_png(const std::filesystem::path& path);
/// 16-bit single-channel PNG (8-bit grey is widened, so a badly exported depth image still loads).
DepthImage16 read_depth_png(const std::filesystem::path& path);
GrayImage8 read_gray_png(const std::filesystem::path& path);

void write_color_png(const std::filesystem::path& path, const ColorImage& image);
void write_depth_png(const std::filesystem::path& path, const DepthImage16& image);
void write_gray_png(const std::filesystem::path& path, const GrayImage8& image);

}  // namespace rpk::io
