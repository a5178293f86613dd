#pragma once
// Shared by the PLY, PCD and CSV readers: scalar types of binary payloads, the mapping from a field
// name to a PointCloud attribute, and column copies (one typed loop per field, precomputed offsets).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "io/internal/file_bytes.hpp"
#include "rpk/core/point_cloud.hpp"

namespace rpk::io::internal {

enum class ScalarType { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

std::size_t scalar_size(ScalarType t);
bool is_integer(ScalarType t);

/// Calls f(T{}) with the C++ type of `t`.
template <class F>
decltype(auto) visit_scalar_type(ScalarType t, F&& f) {
  switch (t) {
    case ScalarType::int8: return f(std::int8_t{});
    case ScalarType::uint8: return f(std::uint8_t{});
    case ScalarType::int16: return f(std::int16_t{});
    case ScalarType::uint16: return f(std::uint16_t{});
    case ScalarType::int32: return f(std::int32_t{});
    case ScalarType::uint32: return f(std::uint32_t{});
    case ScalarType::float32: return f(float{});
    case ScalarType::float64: break;
  }
  return f(double{});
}

double load_as_double(ScalarType t, const char* p, bool swap);

/// What a field of a file becomes in a PointCloud.
enum class Role { x, y, z, nx, ny, nz, red, green, blue, intensity, label, curvature, scalar, skip };

struct FieldRole {
  Role role = Role::skip;
  std::string scalar_name;  ///< for Role::scalar
  float scale = 1.0f;       ///< multiplied into the value (colours stored as 0..255 integers -> 1/255)
};

/// Maps field names to roles (synonyms of PLY, PCD, CSV). A triple (x y z, normals, colours) that is
/// incomplete demotes its members to scalar fields; x y z missing is the caller's error. `types` gives
/// each field's type (used for the colour scale); `skip` marks fields that must be skipped (lists).
std::vector<FieldRole> resolve_roles(const std::vector<std::string>& names, const std::vector<ScalarType>& types,
                                     const std::vector<bool>& skip);

/// Sizes the attribute arrays the roles need for n points.
void allocate_fields(PointCloud& cloud, const std::vector<FieldRole>& roles, std::size_t n);
/// True when roles contain x, y and z.
bool has_positions(const std::vector<FieldRole>& roles);

/// Where one column goes.
struct ColumnTarget {
  float* f = nullptr;
  std::int32_t* i = nullptr;
  std::size_t stride = 1;  ///< in elements of the destination
  float scale = 1.0f;
};
ColumnTarget column_target(PointCloud& cloud, const FieldRole& role);

/// Copies n values of type t found at base + k * src_stride into the target.
void copy_column(ScalarType t, const char* base, std::size_t src_stride, std::size_t n, bool swap, const ColumnTarget& dst);

/// A number as an int32 label: integers wrap like the file's unsigned types; NaN / huge values give -1.
inline std::int32_t to_label(double v) {
  if (!(v > -9.0e18 && v < 9.0e18)) return -1;
  return std::int32_t(std::uint32_t(std::uint64_t(std::int64_t(v))));
}

/// Stores one value (text readers and rows with lists).
inline void store_value(const ColumnTarget& dst, std::size_t k, double v) {
  if (dst.f) dst.f[k * dst.stride] = float(v * dst.scale);
  else if (dst.i) dst.i[k * dst.stride] = to_label(v);
}

/// Index of the first point whose position is not finite, or size() if all are finite.
std::size_t first_non_finite(const PointCloud& cloud);

/// Parses a text token as a value of type t (integers must be integers in range). False on failure.
bool parse_typed(std::string_view token, ScalarType t, double& out);

}  // namespace rpk::io::internal
