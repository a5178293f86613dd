#pragma once
// Point cloud files by extension: .ply, .pcd, .xyz, .xyzn, .xyzrgb, .csv, .pts.
// Readers throw IoError / ParseError naming the file, the line or field, and what was expected.
// Writers write to a temporary name in the same folder and rename, so a failed write leaves nothing.
#include <filesystem>
#include <string>

#include "rpk/core/point_cloud.hpp"

namespace rpk::io {

enum class Encoding { ascii, binary_little_endian, binary_big_endian, binary_compressed };

struct WriteCloudSettings {
  Encoding encoding = Encoding::binary_little_endian;  ///< PLY: ascii / binary LE / BE; PCD: ascii / binary / compressed
  bool write_normals = true;
  bool write_colors = true;
  bool write_labels = true;
  bool write_scalar_fields = true;
  int ascii_precision = 9;  ///< significant digits for text formats
};

/// Reads any supported cloud format, chosen by extension (case-insensitive).
PointCloud read_point_cloud(const std::filesystem::path& path);
/// Writes any supported cloud format, chosen by extension. Never overwrites `path` with a partial file.
void write_point_cloud(const std::filesystem::path& path, const PointCloud& cloud, const WriteCloudSettings& settings = {});
/// True if read_point_cloud knows the extension.
bool is_point_cloud_extension(const std::filesystem::path& path);

/// What a cloud or mesh file is, from its extension and header (the payload is not parsed).
struct FileFormatInfo {
  std::string format;    ///< "PLY", "PCD", "XYZ", "XYZN", "XYZRGB", "CSV", "PTS", "STL", "OBJ"
  std::string encoding;  ///< "ascii", "binary_little_endian", "binary_big_endian", "binary" (PCD/STL), "binary_compressed"
  bool is_mesh = false;  ///< STL, OBJ, or PLY with a non-empty face element
};
/// Throws IoError / ParseError for unreadable files or bad headers, InvalidArgument for unknown extensions.
FileFormatInfo describe_file(const std::filesystem::path& path);
/// Encoding by name: "ascii", "binary" (= binary_little_endian), "binary_little_endian",
/// "binary_big_endian", "compressed" / "binary_compressed". Throws InvalidArgument otherwise.
Encoding encoding_from_name(const std::string& name);

}  // namespace rpk::io
