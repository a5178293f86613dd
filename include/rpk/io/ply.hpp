#pragma once
// PLY (Stanford polygon format, Turk 1994): ascii, binary_little_endian and binary_big_endian.
// Vertex properties of any PLY scalar type map to PointCloud attributes: x y z -> positions,
// nx ny nz -> normals, red green blue -> colours (uchar /255, float as is), intensity /
// scalar_intensity -> intensities, label -> labels, curvature -> curvatures, anything else ->
// scalar_fields by name. Other elements (and list properties) are skipped; faces are read by read_ply_mesh.
// Non-finite vertex coordinates are rejected (PLY has no organized layout), see docs/io.md.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "rpk/core/point_cloud.hpp"
#include "rpk/core/triangle_mesh.hpp"
#include "rpk/io/point_cloud_io.hpp"

namespace rpk::io {

enum class PlyScalarType { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

struct PlyProperty {
  std::string name;
  PlyScalarType type = PlyScalarType::float32;  ///< element type (of the items, for a list)
  bool is_list = false;
  PlyScalarType list_count_type = PlyScalarType::uint8;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  Encoding encoding = Encoding::ascii;
  std::vector<PlyElement> elements;
  std::vector<std::string> comments;
  std::vector<std::string> obj_info;
  std::size_t header_bytes = 0;  ///< offset of the first payload byte
  std::size_t header_lines = 0;  ///< number of header lines including end_header
  /// The element called `name`, or nullptr.
  const PlyElement* find(const std::string& name) const;
};

/// Size in bytes of one value of `type`.
std::size_t ply_type_size(PlyScalarType type);
/// PLY spelling of the type ("uchar", "float", ...).
const char* ply_type_name(PlyScalarType type);

/// Parses only the header. Throws IoError / ParseError (with the header line) on bad input.
PlyHeader read_ply_header(const std::filesystem::path& path);
/// Reads the vertex element as a cloud (faces and other elements are skipped).
PointCloud read_ply(const std::filesystem::path& path);
/// Reads vertices (positions, normals, colours) and faces (polygons fan-triangulated).
TriangleMesh read_ply_mesh(const std::filesystem::path& path);

/// Encodings: ascii, binary_little_endian, binary_big_endian (binary_compressed is rejected).
void write_ply(const std::filesystem::path& path, const PointCloud& cloud, const WriteCloudSettings& settings = {});
void write_ply_mesh(const std::filesystem::path& path, const TriangleMesh& mesh,
                    Encoding encoding = Encoding::binary_little_endian);

}  // namespace rpk::io
