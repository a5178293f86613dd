#pragma once
// Triangle meshes by extension: .ply (vertex + face elements), .stl (ascii or binary, detected by the
// file size, not by the "solid" prefix; duplicate corners are merged into shared vertices) and .obj
// (v, vn, f with v / v/vt / v//vn / v/vt/vn, negative indices; polygons fan-triangulated).
#include <filesystem>
#include <string>

#include "rpk/core/triangle_mesh.hpp"
#include "rpk/io/point_cloud_io.hpp"

namespace rpk::io {

struct WriteMeshSettings {
  Encoding encoding = Encoding::binary_little_endian;  ///< PLY: ascii / binary LE / BE; STL: ascii or binary; OBJ: always ascii
};

TriangleMesh read_mesh(const std::filesystem::path& path);
void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh, const WriteMeshSettings& settings = {});
/// True for .ply, .stl, .obj (case-insensitive).
bool is_mesh_extension(const std::filesystem::path& path);

TriangleMesh read_stl(const std::filesystem::path& path);
/// Binary unless encoding == ascii.
void write_stl(const std::filesystem::path& path, const TriangleMesh& mesh, Encoding encoding = Encoding::binary_little_endian);
/// True if the STL file is binary (size == 84 + 50 x triangle count).
bool is_binary_stl(const std::filesystem::path& path);
TriangleMesh read_obj(const std::filesystem::path& path);
void write_obj(const std::filesystem::path& path, const TriangleMesh& mesh);

}  // namespace rpk::io
