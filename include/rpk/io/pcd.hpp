#pragma once
// PCD (Point Cloud Data, the PCL file format, v0.7; v0.6 headers accepted): ascii, binary and
// binary_compressed (LZF, fields stored column by column). Fields x y z, normal_x normal_y normal_z,
// rgb / rgba (packed 0x00RRGGBB as float or uint32), intensity, label, curvature; other fields become
// scalar_fields, a field NAME with COUNT c > 1 (e.g. fpfh 33) as c scalar fields NAME_0 .. NAME_{c-1};
// padding fields ("_") are skipped.
// Organized clouds (HEIGHT > 1) keep width / height. NaN positions are kept (PCL's "no measurement");
// infinite positions are rejected (see docs/io.md).
#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "rpk/core/point_cloud.hpp"
#include "rpk/io/point_cloud_io.hpp"

namespace rpk::io {

struct PcdField {
  std::string name;
  int size = 4;     ///< bytes per value: 1, 2, 4 or 8
  char type = 'F';  ///< 'I' signed, 'U' unsigned, 'F' float
  int count = 1;    ///< values per point
};

struct PcdHeader {
  std::string version;
  std::vector<PcdField> fields;
  std::size_t width = 0;
  std::size_t height = 1;
  std::array<double, 7> viewpoint = {0, 0, 0, 1, 0, 0, 0};  ///< tx ty tz qw qx qy qz
  std::size_t points = 0;
  Encoding encoding = Encoding::ascii;  ///< ascii, binary_little_endian ("binary") or binary_compressed
  std::size_t header_bytes = 0;         ///< offset of the first payload byte
  std::size_t header_lines = 0;
};

/// Parses only the header. Throws IoError / ParseError naming the header line.
PcdHeader read_pcd_header(const std::filesystem::path& path);
PointCloud read_pcd(const std::filesystem::path& path);
/// Encodings: ascii, binary_little_endian (PCD "binary"), binary_compressed. Organized clouds keep
/// WIDTH / HEIGHT.
void write_pcd(const std::filesystem::path& path, const PointCloud& cloud, const WriteCloudSettings& settings = {});

}  // namespace rpk::io
