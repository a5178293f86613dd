// Dispatch of read_point_cloud / write_point_cloud by file extension.
#include "rpk/io/point_cloud_io.hpp"

#include <cctype>

#include "io/internal/file_bytes.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/pcd.hpp"
#include "rpk/io/ply.hpp"
#include "rpk/io/text_cloud.hpp"

namespace rpk::io {

namespace {
const char* const kExtensions = ".ply, .pcd, .xyz, .xyzn, .xyzrgb, .csv, .pts";

[[noreturn]] void unknown_extension(const std::filesystem::path& path) {
  throw InvalidArgument(path.string() + ": unknown point cloud format '" + path.extension().string() + "', expected one of " +
                        kExtensions);
}
}  // namespace

bool is_point_cloud_extension(const std::filesystem::path& path) {
  const std::string e = internal::lower_extension(path);
  return e == ".ply" || e == ".pcd" || is_text_cloud_extension(path);
}

PointCloud read_point_cloud(const std::filesystem::path& path) {
  const std::string e = internal::lower_extension(path);
  if (e == ".ply") return read_ply(path);
  if (e == ".pcd") return read_pcd(path);
  if (is_text_cloud_extension(path)) return read_text_cloud(path);
  unknown_extension(path);
}

void write_point_cloud(const std::filesystem::path& path, const PointCloud& cloud, const WriteCloudSettings& settings) {
  const std::string e = internal::lower_extension(path);
  if (e == ".ply") return write_ply(path, cloud, settings);
  if (e == ".pcd") return write_pcd(path, cloud, settings);
  if (is_text_cloud_extension(path)) return write_text_cloud(path, cloud, settings);
  unknown_extension(path);
}

FileFormatInfo describe_file(const std::filesystem::path& path) {
  const std::string e = internal::lower_extension(path);
  FileFormatInfo info;
  if (e == ".ply") {
    const PlyHeader h = read_ply_header(path);
    info.format = "PLY";
    info.encoding = h.encoding == Encoding::ascii ? "ascii"
                    : h.encoding == Encoding::binary_big_endian ? "binary_big_endian"
                                                                : "binary_little_endian";
    const PlyElement* faces = h.find("face");
    info.is_mesh = faces && faces->count > 0;
  } else if (e == ".pcd") {
    const PcdHeader h = read_pcd_header(path);
    info.format = "PCD";
    info.encoding = h.encoding == Encoding::ascii ? "ascii" : h.encoding == Encoding::binary_compressed ? "binary_compressed" : "binary";
  } else if (e == ".stl") {
    info.format = "STL";
    info.encoding = is_binary_stl(path) ? "binary" : "ascii";
    info.is_mesh = true;
  } else if (e == ".obj") {
    require_readable_file(path);
    info.format = "OBJ";
    info.encoding = "ascii";
    info.is_mesh = true;
  } else if (is_text_cloud_extension(path)) {
    require_readable_file(path);
    info.format = e.substr(1);
    for (auto& c : info.format) c = char(std::toupper(static_cast<unsigned char>(c)));
    info.encoding = "ascii";
  } else {
    throw InvalidArgument(path.string() + ": unknown file format '" + path.extension().string() + "', expected one of " + kExtensions +
                          ", .stl, .obj");
  }
  return info;
}

Encoding encoding_from_name(const std::string& name) {
  if (name == "ascii") return Encoding::ascii;
  if (name == "binary" || name == "binary_little_endian") return Encoding::binary_little_endian;
  if (name == "binary_big_endian") return Encoding::binary_big_endian;
  if (name == "compressed" || name == "binary_compressed") return Encoding::binary_compressed;
  throw InvalidArgument("unknown encoding '" + name + "', expected ascii, binary, binary_big_endian or compressed");
}

}  // namespace rpk::io
