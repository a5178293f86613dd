// PLY reader and writer (Turk, "The PLY Polygon File Format", 1994). The whole file is read with one
// bulk read; binary vertex data is copied one property column at a time with precomputed offsets,
// ascii is tokenised per line and parsed with std::from_chars.
#include "rpk/io/ply.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/internal/cloud_fields.hpp"
#include "io/internal/file_bytes.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"

namespace rpk::io {

using internal::FieldRole;
using internal::LineCursor;
using internal::Role;
using internal::ScalarType;

namespace {

ScalarType to_internal(PlyScalarType t) { return ScalarType(int(t)); }

bool parse_ply_type(std::string_view s, PlyScalarType& t) {
  if (s == "char" || s == "int8") t = PlyScalarType::int8;
  else if (s == "uchar" || s == "uint8") t = PlyScalarType::uint8;
  else if (s == "short" || s == "int16") t = PlyScalarType::int16;
  else if (s == "ushort" || s == "uint16") t = PlyScalarType::uint16;
  else if (s == "int" || s == "int32") t = PlyScalarType::int32;
  else if (s == "uint" || s == "uint32") t = PlyScalarType::uint32;
  else if (s == "float" || s == "float32") t = PlyScalarType::float32;
  else if (s == "double" || s == "float64") t = PlyScalarType::float64;
  else return false;
  return true;
}

PlyHeader parse_header(const std::filesystem::path& path, std::string_view bytes) {
  PlyHeader h;
  LineCursor cur(bytes);
  if (cur.at_end() || internal::trim(cur.next()) != "ply")
    throw ParseError(path, 1, "not a PLY file: expected the magic line 'ply'");
  bool have_format = false, have_end = false;
  std::vector<std::string_view> tok;
  while (!cur.at_end()) {
    const std::string_view line = cur.next();
    internal::split_blanks(line, tok);
    if (tok.empty()) continue;
    const std::string_view key = tok[0];
    const std::size_t ln = cur.line();
    if (key == "end_header") {
      have_end = true;
      break;
    } else if (key == "format") {
      if (tok.size() != 3) throw ParseError(path, ln, "expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
      if (tok[1] == "ascii") h.encoding = Encoding::ascii;
      else if (tok[1] == "binary_little_endian") h.encoding = Encoding::binary_little_endian;
      else if (tok[1] == "binary_big_endian") h.encoding = Encoding::binary_big_endian;
      else throw ParseError(path, ln, "unknown PLY encoding " + internal::quote(tok[1]) +
                                         ", expected ascii, binary_little_endian or binary_big_endian");
      if (tok[2] != "1.0") throw ParseError(path, ln, "unsupported PLY version " + internal::quote(tok[2]) + ", expected 1.0");
      have_format = true;
    } else if (key == "comment") {
      h.comments.emplace_back(internal::trim(line.substr(std::min(line.size(), line.find("comment") + 7))));
    } else if (key == "obj_info") {
      h.obj_info.emplace_back(internal::trim(line.substr(std::min(line.size(), line.find("obj_info") + 8))));
    } else if (key == "element") {
      std::size_t count = 0;
      if (tok.size() != 3 || !internal::parse_number(tok[2], count))
        throw ParseError(path, ln, "expected 'element <name> <count>' with a non-negative integer count");
      h.elements.push_back({std::string(tok[1]), count, {}});
    } else if (key == "property") {
      if (h.elements.empty()) throw ParseError(path, ln, "'property' before any 'element'");
      PlyProperty p;
      if (tok.size() >= 2 && tok[1] == "list") {
        if (tok.size() != 5 || !parse_ply_type(tok[2], p.list_count_type) || !parse_ply_type(tok[3], p.type))
          throw ParseError(path, ln, "expected 'property list <count type> <item type> <name>' with PLY scalar types");
        if (!internal::is_integer(to_internal(p.list_count_type)))
          throw ParseError(path, ln, "list count type must be an integer type, got " + internal::quote(tok[2]));
        p.is_list = true;
        p.name = std::string(tok[4]);
      } else {
        if (tok.size() != 3 || !parse_ply_type(tok[1], p.type))
          throw ParseError(path, ln, "expected 'property <type> <name>' with type char/uchar/short/ushort/int/uint/float/double "
                                     "(or int8..float64), got " + internal::quote(tok.size() > 1 ? tok[1] : line));
        p.name = std::string(tok[2]);
      }
      h.elements.back().properties.push_back(std::move(p));
    } else {
      throw ParseError(path, ln, "unknown PLY header keyword " + internal::quote(key));
    }
  }
  if (!have_end) throw ParseError(path, cur.line(), "PLY header has no 'end_header' line");
  if (!have_format) throw ParseError(path, cur.line(), "PLY header has no 'format' line");
  h.header_bytes = cur.offset();
  h.header_lines = cur.line();
  return h;
}

bool element_has_list(const PlyElement& e) {
  return std::any_of(e.properties.begin(), e.properties.end(), [](const PlyProperty& p) { return p.is_list; });
}

std::size_t fixed_stride(const PlyElement& e) {
  std::size_t s = 0;
  for (const auto& p : e.properties) s += ply_type_size(p.type);
  return s;
}

std::string truncated(const PlyElement& e, std::size_t item, std::size_t offset, std::size_t need, std::size_t have) {
  return "truncated binary payload: element '" + e.name + "' item " + std::to_string(item) + " at byte offset " +
         std::to_string(offset) + " needs " + std::to_string(need) + " more bytes, the file has " + std::to_string(have) +
         " (header declares " + std::to_string(e.count) + " items)";
}

struct PlyContent {
  PointCloud cloud;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  bool have_faces = false;
};

// Appends the fan triangulation of polygon `idx` (face number `face`).
void add_polygon(const std::filesystem::path& path, std::size_t line, std::size_t face, const std::vector<std::int64_t>& idx,
                 std::vector<std::array<std::uint32_t, 3>>& tris) {
  if (idx.size() < 3)
    throw ParseError(path, line, "face " + std::to_string(face) + " has " + std::to_string(idx.size()) +
                                     " vertex indices, expected at least 3");
  for (auto v : idx)
    if (v < 0 || v > std::int64_t(std::numeric_limits<std::uint32_t>::max()))
      throw ParseError(path, line, "face " + std::to_string(face) + " has invalid vertex index " + std::to_string(v));
  for (std::size_t k = 1; k + 1 < idx.size(); ++k)
    tris.push_back({std::uint32_t(idx[0]), std::uint32_t(idx[k]), std::uint32_t(idx[k + 1])});
}

bool is_face_index_list(const PlyElement& e, const PlyProperty& p) {
  return e.name == "face" && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index");
}

std::vector<FieldRole> vertex_roles(const std::filesystem::path& path, const PlyElement& e) {
  std::vector<std::string> names;
  std::vector<ScalarType> types;
  std::vector<bool> skip;
  for (const auto& p : e.properties) {
    names.push_back(p.name);
    types.push_back(to_internal(p.type));
    skip.push_back(p.is_list);
  }
  auto roles = internal::resolve_roles(names, types, skip);
  if (!internal::has_positions(roles))
    throw ParseError(path, 0, "PLY element 'vertex' has no x, y and z properties");
  return roles;
}

void reject_non_finite(const std::filesystem::path& path, const PointCloud& cloud, const std::vector<std::size_t>& lines,
                       std::size_t data_offset, std::size_t stride) {
  const std::size_t bad = internal::first_non_finite(cloud);
  if (bad == cloud.size()) return;
  const std::string what = "vertex " + std::to_string(bad) +
                           " has a non-finite coordinate (NaN/Inf); PLY clouds are unorganized, so non-finite positions "
                           "are rejected (see docs/io.md)";
  if (!lines.empty()) throw ParseError(path, lines[bad], what);
  throw ParseError(path, 0, what + (stride ? " at byte offset " + std::to_string(data_offset + bad * stride) : std::string()));
}

void read_binary(const std::filesystem::path& path, std::string_view bytes, const PlyHeader& h, bool want_faces, PlyContent& out) {
  const bool swap = (h.encoding == Encoding::binary_big_endian) == internal::host_is_little_endian();
  std::size_t pos = h.header_bytes;
  const std::size_t end = bytes.size();
  std::vector<std::int64_t> poly;
  for (const auto& e : h.elements) {
    const bool is_vertex = e.name == "vertex";
    if (!element_has_list(e)) {
      const std::size_t stride = fixed_stride(e);
      const std::size_t need = e.count * stride;
      if (stride != 0 && (e.count > (end - pos) / stride || need > end - pos)) {
        const std::size_t complete = (end - pos) / stride;
        throw ParseError(path, 0, truncated(e, complete, pos + complete * stride, stride, end - (pos + complete * stride)));
      }
      if (is_vertex) {
        const auto roles = vertex_roles(path, e);
        internal::allocate_fields(out.cloud, roles, e.count);
        std::vector<internal::ColumnTarget> targets;
        std::vector<std::size_t> offsets;
        std::size_t off = 0;
        for (std::size_t k = 0; k < e.properties.size(); ++k) {
          targets.push_back(internal::column_target(out.cloud, roles[k]));
          offsets.push_back(off);
          off += ply_type_size(e.properties[k].type);
        }
        // Blocks of points small enough to stay in cache while every property column is copied.
        const std::size_t block = std::max<std::size_t>(1, (64u << 10) / std::max<std::size_t>(stride, 1));
        for (std::size_t first = 0; first < e.count; first += block) {
          const std::size_t m = std::min(block, e.count - first);
          for (std::size_t k = 0; k < e.properties.size(); ++k) {
            if (roles[k].role == Role::skip) continue;
            internal::ColumnTarget t = targets[k];
            if (t.f) t.f += first * t.stride;
            if (t.i) t.i += first * t.stride;
            internal::copy_column(to_internal(e.properties[k].type), bytes.data() + pos + first * stride + offsets[k], stride, m, swap, t);
          }
        }
        reject_non_finite(path, out.cloud, {}, pos, stride);
      }
      pos += need;
      continue;
    }
    // Elements with list properties: walk item by item.
    std::vector<FieldRole> roles;
    std::vector<internal::ColumnTarget> targets;
    if (e.count > end - pos)  // every item holds at least one list count byte
      throw ParseError(path, 0, truncated(e, 0, pos, e.count, end - pos));
    if (is_vertex) {
      roles = vertex_roles(path, e);
      internal::allocate_fields(out.cloud, roles, e.count);
      for (const auto& r : roles) targets.push_back(internal::column_target(out.cloud, r));
    }
    for (std::size_t item = 0; item < e.count; ++item) {
      const std::size_t item_start = pos;
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const auto& p = e.properties[k];
        if (!p.is_list) {
          const std::size_t sz = ply_type_size(p.type);
          if (end - pos < sz) throw ParseError(path, 0, truncated(e, item, item_start, pos - item_start + sz, end - item_start));
          if (is_vertex && roles[k].role != Role::skip)
            internal::store_value(targets[k], item, internal::load_as_double(to_internal(p.type), bytes.data() + pos, swap));
          pos += sz;
          continue;
        }
        const std::size_t csz = ply_type_size(p.list_count_type);
        if (end - pos < csz) throw ParseError(path, 0, truncated(e, item, item_start, pos - item_start + csz, end - item_start));
        const double cnt_d = internal::load_as_double(to_internal(p.list_count_type), bytes.data() + pos, swap);
        if (cnt_d < 0)
          throw ParseError(path, 0, "element '" + e.name + "' item " + std::to_string(item) + " at byte offset " +
                                        std::to_string(pos) + ": negative list length");
        pos += csz;
        if (cnt_d > double(end - pos))
          throw ParseError(path, 0, truncated(e, item, item_start, pos - item_start + std::size_t(end - pos) + 1, end - item_start));
        const std::size_t cnt = std::size_t(cnt_d);
        const std::size_t isz = ply_type_size(p.type);
        if (cnt > (end - pos) / isz)
          throw ParseError(path, 0, truncated(e, item, item_start, pos - item_start + cnt * isz, end - item_start));
        if (want_faces && is_face_index_list(e, p)) {
          poly.resize(cnt);
          for (std::size_t j = 0; j < cnt; ++j) {
            const double v = internal::load_as_double(to_internal(p.type), bytes.data() + pos + j * isz, swap);
            poly[j] = v >= 0 && v < 4294967296.0 ? std::int64_t(v) : -1;
          }
          add_polygon(path, 0, item, poly, out.triangles);
        }
        pos += cnt * isz;
      }
    }
    if (is_vertex) reject_non_finite(path, out.cloud, {}, 0, 0);
  }
  if (pos < end) {
    const auto rest = bytes.substr(pos);
    const bool blank = std::all_of(rest.begin(), rest.end(), [](char c) { return c == '\n' || c == '\r' || c == ' ' || c == '\0'; });
    if (!blank)
      throw ParseError(path, 0, std::to_string(end - pos) + " bytes of data after the last element at byte offset " +
                                    std::to_string(pos) + "; the header's element counts or property types do not match the payload");
  }
}

void read_ascii(const std::filesystem::path& path, std::string_view bytes, const PlyHeader& h, bool want_faces, PlyContent& out) {
  LineCursor cur(bytes.substr(h.header_bytes), h.header_lines + 1);
  std::vector<std::string_view> tok;
  std::vector<std::int64_t> poly;
  std::vector<std::size_t> vertex_lines;
  auto next_nonblank = [&](const PlyElement& e, std::size_t item) -> std::string_view {
    while (!cur.at_end()) {
      const std::string_view line = cur.next();
      if (!internal::trim(line).empty()) return line;
    }
    throw ParseError(path, cur.line() + 1, "unexpected end of file in element '" + e.name + "': item " + std::to_string(item) +
                                               " missing (header declares " + std::to_string(e.count) + ")");
  };
  for (const auto& e : h.elements) {
    const bool is_vertex = e.name == "vertex";
    std::vector<FieldRole> roles;
    std::vector<internal::ColumnTarget> targets;
    if (e.count > bytes.size())  // an ascii item takes at least one byte
      throw ParseError(path, h.header_lines, "header declares " + std::to_string(e.count) + " '" + e.name +
                                                 "' items but the file has only " + std::to_string(bytes.size()) + " bytes");
    if (is_vertex) {
      roles = vertex_roles(path, e);
      internal::allocate_fields(out.cloud, roles, e.count);
      for (const auto& r : roles) targets.push_back(internal::column_target(out.cloud, r));
      vertex_lines.resize(e.count);
    }
    for (std::size_t item = 0; item < e.count; ++item) {
      internal::split_blanks(next_nonblank(e, item), tok);
      const std::size_t ln = cur.line();
      if (is_vertex) vertex_lines[item] = ln;
      std::size_t t = 0;
      auto need = [&](std::size_t more) {
        if (tok.size() < t + more)
          throw ParseError(path, ln, "element '" + e.name + "' item " + std::to_string(item) + ": expected more values (" +
                                         std::to_string(tok.size()) + " found)");
      };
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const auto& p = e.properties[k];
        double v;
        if (!p.is_list) {
          need(1);
          if (!internal::parse_typed(tok[t], to_internal(p.type), v))
            throw ParseError(path, ln, "property '" + p.name + "': expected a " + ply_type_name(p.type) + " value, got " +
                                           internal::quote(tok[t]));
          if (is_vertex && roles[k].role != Role::skip) internal::store_value(targets[k], item, v);
          ++t;
          continue;
        }
        need(1);
        double cnt_d;
        if (!internal::parse_typed(tok[t], to_internal(p.list_count_type), cnt_d) || cnt_d < 0)
          throw ParseError(path, ln, "list property '" + p.name + "': expected a non-negative count, got " + internal::quote(tok[t]));
        ++t;
        if (cnt_d > double(tok.size())) need(tok.size() + 1);
        const std::size_t cnt = std::size_t(cnt_d);
        need(cnt);
        const bool faces = want_faces && is_face_index_list(e, p);
        poly.resize(cnt);
        for (std::size_t j = 0; j < cnt; ++j, ++t) {
          if (!internal::parse_typed(tok[t], to_internal(p.type), v))
            throw ParseError(path, ln, "list property '" + p.name + "': expected a " + ply_type_name(p.type) + " value, got " +
                                           internal::quote(tok[t]));
          poly[j] = v >= 0 && v < 4294967296.0 ? std::int64_t(v) : -1;
        }
        if (faces) add_polygon(path, ln, item, poly, out.triangles);
      }
      if (t != tok.size())
        throw ParseError(path, ln, "element '" + e.name + "' item " + std::to_string(item) + ": expected " + std::to_string(t) +
                                       " values, found " + std::to_string(tok.size()));
    }
    if (is_vertex) reject_non_finite(path, out.cloud, vertex_lines, 0, 0);
  }
  while (!cur.at_end()) {
    const std::string_view line = cur.next();
    if (!internal::trim(line).empty())
      throw ParseError(path, cur.line(), "data after the last element; the header's element counts do not match the file");
  }
}

PlyContent read_content(const std::filesystem::path& path, bool want_faces) {
  const auto file = internal::read_file_bytes(path);
  const PlyHeader h = parse_header(path, file.view());
  if (!h.find("vertex")) throw ParseError(path, 0, "PLY file has no 'vertex' element");
  PlyContent out;
  if (h.encoding == Encoding::ascii) read_ascii(path, file.view(), h, want_faces, out);
  else read_binary(path, file.view(), h, want_faces, out);
  if (want_faces) {
    const std::size_t n = out.cloud.size();
    for (std::size_t f = 0; f < out.triangles.size(); ++f)
      for (auto v : out.triangles[f])
        if (v >= n)
          throw ParseError(path, 0, "triangle " + std::to_string(f) + " refers to vertex " + std::to_string(v) + ", but there are only " +
                                        std::to_string(n) + " vertices");
  }
  return out;
}

// ---- writing ----

struct OutProperty {
  std::string name;
  PlyScalarType type;
  const float* f = nullptr;
  const std::int32_t* i = nullptr;
  std::size_t stride = 1;
  bool color = false;  ///< float 0..1 -> uchar
};

std::vector<OutProperty> cloud_properties(const PointCloud& c, const WriteCloudSettings& s) {
  std::vector<OutProperty> props;
  auto vec3 = [&](const std::vector<Vector3f>& v, const char* a, const char* b, const char* d, PlyScalarType t, bool color) {
    const char* names[3] = {a, b, d};
    for (int k = 0; k < 3; ++k) props.push_back({names[k], t, v.empty() ? nullptr : v.data()->data() + k, nullptr, 3, color});
  };
  vec3(c.positions, "x", "y", "z", PlyScalarType::float32, false);
  if (s.write_normals && c.has_normals()) vec3(c.normals, "nx", "ny", "nz", PlyScalarType::float32, false);
  if (s.write_colors && c.has_colors()) vec3(c.colors, "red", "green", "blue", PlyScalarType::uint8, true);
  if (c.has_intensities()) props.push_back({"intensity", PlyScalarType::float32, c.intensities.data(), nullptr, 1, false});
  if (s.write_labels && c.has_labels()) props.push_back({"label", PlyScalarType::int32, nullptr, c.labels.data(), 1, false});
  if (c.has_curvatures()) props.push_back({"curvature", PlyScalarType::float32, c.curvatures.data(), nullptr, 1, false});
  if (s.write_scalar_fields)
    for (const auto& [name, v] : c.scalar_fields)
      if (c.has_scalar_field(name)) {
        if (name.empty() || name.find_first_of(" \t\r\n") != std::string::npos)
          throw InvalidArgument("scalar field name '" + name + "' cannot be written to PLY (empty or contains whitespace)");
        props.push_back({name, PlyScalarType::float32, v.data(), nullptr, 1, false});
      }
  return props;
}

std::uint8_t color_byte(float v) { return std::uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

void write_elements(std::ostream& os, const std::vector<OutProperty>& props, std::size_t n, Encoding enc,
                    const std::vector<std::array<std::uint32_t, 3>>* tris, int precision) {
  if (enc == Encoding::ascii) {
    std::string line;
    line.reserve(1 << 20);
    for (std::size_t k = 0; k < n; ++k) {
      for (std::size_t p = 0; p < props.size(); ++p) {
        if (p) line += ' ';
        const auto& q = props[p];
        if (q.i) internal::append_number(line, q.i[k * q.stride]);
        else if (q.color) internal::append_number(line, int(color_byte(q.f[k * q.stride])));
        else internal::append_number(line, q.f[k * q.stride], precision);
      }
      line += '\n';
      if (line.size() > (1 << 20) - 4096) {
        os.write(line.data(), std::streamsize(line.size()));
        line.clear();
      }
    }
    if (tris)
      for (const auto& t : *tris) {
        line += "3 ";
        internal::append_number(line, t[0]);
        line += ' ';
        internal::append_number(line, t[1]);
        line += ' ';
        internal::append_number(line, t[2]);
        line += '\n';
        if (line.size() > (1 << 20) - 4096) {
          os.write(line.data(), std::streamsize(line.size()));
          line.clear();
        }
      }
    os.write(line.data(), std::streamsize(line.size()));
    return;
  }
  const bool swap = (enc == Encoding::binary_big_endian) == internal::host_is_little_endian();
  std::size_t stride = 0;
  for (const auto& q : props) stride += ply_type_size(q.type);
  const std::size_t chunk = std::max<std::size_t>(1, (4u << 20) / std::max<std::size_t>(stride, 1));
  std::vector<char> buf(chunk * stride);
  for (std::size_t start = 0; start < n; start += chunk) {
    const std::size_t m = std::min(chunk, n - start);
    std::size_t off = 0;
    for (const auto& q : props) {
      char* dst = buf.data() + off;
      if (q.i)
        for (std::size_t k = 0; k < m; ++k) internal::store(dst + k * stride, q.i[(start + k) * q.stride], swap);
      else if (q.color)
        for (std::size_t k = 0; k < m; ++k) internal::store(dst + k * stride, color_byte(q.f[(start + k) * q.stride]), swap);
      else
        for (std::size_t k = 0; k < m; ++k) internal::store(dst + k * stride, q.f[(start + k) * q.stride], swap);
      off += ply_type_size(q.type);
    }
    os.write(buf.data(), std::streamsize(m * stride));
  }
  if (tris) {
    std::vector<char> fb(tris->size() * 13);
    for (std::size_t f = 0; f < tris->size(); ++f) {
      char* d = fb.data() + f * 13;
      d[0] = 3;
      for (int k = 0; k < 3; ++k) internal::store(d + 1 + 4 * k, std::int32_t((*tris)[f][std::size_t(k)]), swap);
    }
    os.write(fb.data(), std::streamsize(fb.size()));
  }
}

const char* encoding_name(Encoding e) {
  switch (e) {
    case Encoding::ascii: return "ascii";
    case Encoding::binary_little_endian: return "binary_little_endian";
    case Encoding::binary_big_endian: return "binary_big_endian";
    case Encoding::binary_compressed: break;
  }
  return "binary_compressed";
}

void write_ply_impl(const std::filesystem::path& path, const std::vector<OutProperty>& props, std::size_t n, Encoding enc,
                    const std::vector<std::array<std::uint32_t, 3>>* tris, int precision) {
  if (enc == Encoding::binary_compressed)
    throw InvalidArgument(path.string() + ": PLY has no compressed encoding; use ascii, binary_little_endian or binary_big_endian");
  AtomicFile file(path);
  auto& os = file.stream();
  std::string h = "ply\nformat ";
  h += encoding_name(enc);
  h += " 1.0\ncomment written by rpk\nelement vertex " + std::to_string(n) + "\n";
  for (const auto& q : props) h += std::string("property ") + ply_type_name(q.type) + " " + q.name + "\n";
  if (tris) h += "element face " + std::to_string(tris->size()) + "\nproperty list uchar int vertex_indices\n";
  h += "end_header\n";
  os.write(h.data(), std::streamsize(h.size()));
  write_elements(os, props, n, enc, tris, precision);
  file.commit();
}

}  // namespace

const PlyElement* PlyHeader::find(const std::string& name) const {
  for (const auto& e : elements)
    if (e.name == name) return &e;
  return nullptr;
}

std::size_t ply_type_size(PlyScalarType type) { return internal::scalar_size(to_internal(type)); }

const char* ply_type_name(PlyScalarType type) {
  switch (type) {
    case PlyScalarType::int8: return "char";
    case PlyScalarType::uint8: return "uchar";
    case PlyScalarType::int16: return "short";
    case PlyScalarType::uint16: return "ushort";
    case PlyScalarType::int32: return "int";
    case PlyScalarType::uint32: return "uint";
    case PlyScalarType::float32: return "float";
    case PlyScalarType::float64: break;
  }
  return "double";
}

PlyHeader read_ply_header(const std::filesystem::path& path) {
  const auto file = internal::read_file_bytes(path);
  return parse_header(path, file.view());
}

PointCloud read_ply(const std::filesystem::path& path) { return read_content(path, false).cloud; }

TriangleMesh read_ply_mesh(const std::filesystem::path& path) {
  PlyContent c = read_content(path, true);
  TriangleMesh mesh;
  mesh.vertices = std::move(c.cloud.positions);
  mesh.vertex_normals = std::move(c.cloud.normals);
  mesh.vertex_colors = std::move(c.cloud.colors);
  mesh.triangles = std::move(c.triangles);
  return mesh;
}

void write_ply(const std::filesystem::path& path, const PointCloud& cloud, const WriteCloudSettings& settings) {
  cloud.check_consistent();
  write_ply_impl(path, cloud_properties(cloud, settings), cloud.size(), settings.encoding, nullptr, settings.ascii_precision);
}

void write_ply_mesh(const std::filesystem::path& path, const TriangleMesh& mesh, Encoding encoding) {
  mesh.check_consistent();
  PointCloud c;
  c.positions = mesh.vertices;
  if (mesh.has_vertex_normals()) c.normals = mesh.vertex_normals;
  if (mesh.has_vertex_colors()) c.colors = mesh.vertex_colors;
  write_ply_impl(path, cloud_properties(c, {}), c.size(), encoding, &mesh.triangles, 9);
}

}  // namespace rpk::io
