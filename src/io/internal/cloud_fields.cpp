// Field roles and typed column copies shared by the cloud readers (see cloud_fields.hpp).
#include "io/internal/cloud_fields.hpp"

#include <cmath>
#include <limits>

namespace rpk::io::internal {

std::size_t scalar_size(ScalarType t) {
  return visit_scalar_type(t, [](auto v) { return sizeof(v); });
}

bool is_integer(ScalarType t) { return t != ScalarType::float32 && t != ScalarType::float64; }

double load_as_double(ScalarType t, const char* p, bool swap) {
  return visit_scalar_type(t, [&](auto v) { return double(load<decltype(v)>(p, swap)); });
}

namespace {
Role role_of(const std::string& n) {
  if (n == "x") return Role::x;
  if (n == "y") return Role::y;
  if (n == "z") return Role::z;
  if (n == "nx" || n == "normal_x") return Role::nx;
  if (n == "ny" || n == "normal_y") return Role::ny;
  if (n == "nz" || n == "normal_z") return Role::nz;
  if (n == "red" || n == "r" || n == "diffuse_red") return Role::red;
  if (n == "green" || n == "g" || n == "diffuse_green") return Role::green;
  if (n == "blue" || n == "b" || n == "diffuse_blue") return Role::blue;
  if (n == "intensity" || n == "scalar_intensity") return Role::intensity;
  if (n == "label") return Role::label;
  if (n == "curvature") return Role::curvature;
  return Role::scalar;
}

float color_scale(ScalarType t) {
  switch (t) {
    case ScalarType::int8:
    case ScalarType::uint8:
    case ScalarType::int32:
    case ScalarType::uint32: return 1.0f / 255.0f;
    case ScalarType::int16:
    case ScalarType::uint16: return 1.0f / 65535.0f;
    default: return 1.0f;
  }
}
}  // namespace

std::vector<FieldRole> resolve_roles(const std::vector<std::string>& names, const std::vector<ScalarType>& types,
                                     const std::vector<bool>& skip) {
  std::vector<FieldRole> roles(names.size());
  int count[int(Role::skip) + 1] = {};
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (skip[k]) continue;
    roles[k].role = role_of(names[k]);
    if (roles[k].role != Role::scalar && count[int(roles[k].role)]++ > 0) roles[k].role = Role::scalar;  // duplicate
    if (roles[k].role == Role::scalar) roles[k].scalar_name = names[k];
  }
  auto complete = [&](Role a, Role b, Role c) { return count[int(a)] > 0 && count[int(b)] > 0 && count[int(c)] > 0; };
  const bool normals = complete(Role::nx, Role::ny, Role::nz);
  const bool colors = complete(Role::red, Role::green, Role::blue);
  for (std::size_t k = 0; k < roles.size(); ++k) {
    auto& r = roles[k];
    const bool is_normal = r.role == Role::nx || r.role == Role::ny || r.role == Role::nz;
    const bool is_color = r.role == Role::red || r.role == Role::green || r.role == Role::blue;
    if ((is_normal && !normals) || (is_color && !colors)) {
      r.role = Role::scalar;
      r.scalar_name = names[k];
    }
    if (is_color && colors) r.scale = color_scale(types[k]);
  }
  return roles;
}

bool has_positions(const std::vector<FieldRole>& roles) {
  bool x = false, y = false, z = false;
  for (const auto& r : roles) {
    x |= r.role == Role::x;
    y |= r.role == Role::y;
    z |= r.role == Role::z;
  }
  return x && y && z;
}

void allocate_fields(PointCloud& cloud, const std::vector<FieldRole>& roles, std::size_t n) {
  cloud.positions.resize(n);
  for (const auto& r : roles) {
    switch (r.role) {
      case Role::nx: cloud.normals.resize(n); break;
      case Role::red: cloud.colors.resize(n); break;
      case Role::intensity: cloud.intensities.resize(n); break;
      case Role::label: cloud.labels.resize(n); break;
      case Role::curvature: cloud.curvatures.resize(n); break;
      case Role::scalar: cloud.scalar_fields[r.scalar_name].resize(n); break;
      default: break;
    }
  }
}

ColumnTarget column_target(PointCloud& cloud, const FieldRole& r) {
  ColumnTarget t;
  t.scale = r.scale;
  auto vec3 = [&](std::vector<Vector3f>& v, int c) {
    t.f = v.empty() ? nullptr : v.data()->data() + c;
    t.stride = 3;
  };
  switch (r.role) {
    case Role::x: vec3(cloud.positions, 0); break;
    case Role::y: vec3(cloud.positions, 1); break;
    case Role::z: vec3(cloud.positions, 2); break;
    case Role::nx: vec3(cloud.normals, 0); break;
    case Role::ny: vec3(cloud.normals, 1); break;
    case Role::nz: vec3(cloud.normals, 2); break;
    case Role::red: vec3(cloud.colors, 0); break;
    case Role::green: vec3(cloud.colors, 1); break;
    case Role::blue: vec3(cloud.colors, 2); break;
    case Role::intensity: t.f = cloud.intensities.data(); break;
    case Role::label: t.i = cloud.labels.data(); break;
    case Role::curvature: t.f = cloud.curvatures.data(); break;
    case Role::scalar: t.f = cloud.scalar_fields[r.scalar_name].data(); break;
    case Role::skip: break;
  }
  return t;
}

namespace {
template <class Src, class Dst>
void copy_typed(const char* base, std::size_t src_stride, std::size_t n, bool swap, Dst* dst, std::size_t dst_stride,
                float scale) {
  if constexpr (std::is_integral_v<Dst> && std::is_floating_point_v<Src>) {
    for (std::size_t k = 0; k < n; ++k) dst[k * dst_stride] = to_label(double(load<Src>(base + k * src_stride, swap)));
  } else if constexpr (std::is_integral_v<Dst>) {
    for (std::size_t k = 0; k < n; ++k) dst[k * dst_stride] = Dst(load<Src>(base + k * src_stride, swap));
  } else if constexpr (std::is_same_v<Src, float>) {
    if (scale == 1.0f) {
      for (std::size_t k = 0; k < n; ++k) dst[k * dst_stride] = load<Src>(base + k * src_stride, swap);
      return;
    }
    for (std::size_t k = 0; k < n; ++k) dst[k * dst_stride] = load<Src>(base + k * src_stride, swap) * scale;
  } else {
    for (std::size_t k = 0; k < n; ++k) dst[k * dst_stride] = Dst(double(load<Src>(base + k * src_stride, swap)) * scale);
  }
}
}  // namespace

void copy_column(ScalarType t, const char* base, std::size_t src_stride, std::size_t n, bool swap, const ColumnTarget& dst) {
  visit_scalar_type(t, [&](auto v) {
    using Src = decltype(v);
    if (dst.f) copy_typed<Src>(base, src_stride, n, swap, dst.f, dst.stride, dst.scale);
    else if (dst.i) copy_typed<Src>(base, src_stride, n, swap, dst.i, dst.stride, dst.scale);
  });
}

std::size_t first_non_finite(const PointCloud& cloud) {
  const std::size_t n = cloud.positions.size();
  for (std::size_t k = 0; k < n; ++k)
    if (!cloud.positions[k].allFinite()) return k;
  return n;
}

bool parse_typed(std::string_view token, ScalarType t, double& out) {
  switch (t) {
    case ScalarType::float32: {
      float f;
      if (!parse_number(token, f)) return false;
      out = f;
      return true;
    }
    case ScalarType::float64: return parse_number(token, out);
    default: {
      std::int64_t v;
      if (!parse_number(token, v)) return false;
      const bool ok = visit_scalar_type(t, [&](auto x) {
        using T = decltype(x);
        return v >= std::int64_t(std::numeric_limits<T>::lowest()) && v <= std::int64_t(std::numeric_limits<T>::max());
      });
      out = double(v);
      return ok;
    }
  }
}

}  // namespace rpk::io::internal
