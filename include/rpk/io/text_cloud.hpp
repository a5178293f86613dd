#pragma once
// Plain-text point clouds, one point per line, chosen by extension:
//   .xyz     x y z [further columns ignored]
//   .xyzn    x y z nx ny nz
//   .xyzrgb  x y z r g b          (colour 0..1; if any value exceeds 1 the file is read as 0..255)
//   .csv     header row of names, comma separated (names map as in PLY: x y z nx ny nz red green blue
//            intensity label curvature, others -> scalar_fields)
//   .pts     first line the point count, then x y z [intensity] [r g b] (r g b 0..255)
// Blank lines and lines starting with '#' are skipped (.xyz / .xyzn / .xyzrgb / .pts). Non-finite
// coordinates are rejected with the line number (see docs/io.md).
#include <filesystem>

#include "rpk/core/point_cloud.hpp"
#include "rpk/io/point_cloud_io.hpp"

namespace rpk::io {

/// True for .xyz, .xyzn, .xyzrgb, .csv, .pts (case-insensitive).
bool is_text_cloud_extension(const std::filesystem::path& path);
/// Reads a text cloud; the extension selects the layout.
PointCloud read_text_cloud(const std::filesystem::path& path);
/// Writes a text cloud; the extension selects the layout. .xyzn needs normals, .xyzrgb needs colours.
void write_text_cloud(const std::filesystem::path& path, const PointCloud& cloud, const WriteCloudSettings& settings = {});

}  // namespace rpk::io
