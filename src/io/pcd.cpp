// PCD reader and writer (PCL's Point Cloud Data format, v0.7). Binary payloads are read with one bulk
// read and copied per field with precomputed offsets; binary_compressed is LZF over a field-major layout.
#include "rpk/io/pcd.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "io/internal/cloud_fields.hpp"
#include "io/internal/file_bytes.hpp"
#include "io/internal/lzf.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"

namespace rpk::io {

using internal::FieldRole;
using internal::LineCursor;
using internal::Role;
using internal::ScalarType;

namespace {

bool scalar_type_of(const PcdField& f, ScalarType& t) {
  switch (f.type) {
    case 'I':
      if (f.size == 1) t = ScalarType::int8;
      else if (f.size == 2) t = ScalarType::int16;
      else if (f.size == 4) t = ScalarType::int32;
      else return false;
      return true;
    case 'U':
      if (f.size == 1) t = ScalarType::uint8;
      else if (f.size == 2) t = ScalarType::uint16;
      else if (f.size == 4) t = ScalarType::uint32;
      else return false;
      return true;
    case 'F':
      if (f.size == 4) t = ScalarType::float32;
      else if (f.size == 8) t = ScalarType::float64;
      else return false;
      return true;
    default: return false;
  }
}

PcdHeader parse_header(const std::filesystem::path& path, std::string_view bytes) {
  PcdHeader h;
  LineCursor cur(bytes);
  std::vector<std::string_view> tok;
  bool have_data = false, have_width = false, have_points = false, have_fields = false, have_size = false, have_type = false;
  std::vector<int> counts;
  std::size_t fields_line = 0;
  auto parse_list = [&](std::size_t ln, const char* key, auto& values) {
    values.clear();
    for (std::size_t k = 1; k < tok.size(); ++k) {
      std::remove_reference_t<decltype(values[0])> v;
      if (!internal::parse_number(tok[k], v))
        throw ParseError(path, ln, std::string(key) + ": expected a number, got " + internal::quote(tok[k]));
      values.push_back(v);
    }
  };
  while (!cur.at_end()) {
    const std::string_view line = cur.next();
    const std::size_t ln = cur.line();
    const auto t = internal::trim(line);
    if (t.empty() || t.front() == '#') continue;
    internal::split_blanks(t, tok);
    const std::string_view key = tok[0];
    if (key == "VERSION") {
      if (tok.size() != 2) throw ParseError(path, ln, "expected 'VERSION 0.7'");
      h.version = std::string(tok[1]);
      if (h.version != "0.7" && h.version != ".7" && h.version != "0.6" && h.version != ".6" && h.version != "0.5" && h.version != ".5")
        throw ParseError(path, ln, "unsupported PCD version " + internal::quote(tok[1]) + ", expected 0.7 (or 0.6)");
    } else if (key == "FIELDS" || key == "COLUMNS") {
      h.fields.clear();
      for (std::size_t k = 1; k < tok.size(); ++k) h.fields.push_back({std::string(tok[k]), 4, 'F', 1});
      if (h.fields.empty()) throw ParseError(path, ln, "FIELDS lists no fields");
      have_fields = true;
      fields_line = ln;
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      if (!have_fields) throw ParseError(path, ln, std::string(key) + " before FIELDS");
      if (tok.size() - 1 != h.fields.size())
        throw ParseError(path, ln, std::string(key) + " has " + std::to_string(tok.size() - 1) + " entries, FIELDS (line " +
                                       std::to_string(fields_line) + ") has " + std::to_string(h.fields.size()));
      if (key == "TYPE") {
        for (std::size_t k = 1; k < tok.size(); ++k) {
          if (tok[k].size() != 1 || std::string_view("IUF").find(tok[k][0]) == std::string_view::npos)
            throw ParseError(path, ln, "TYPE: expected I, U or F, got " + internal::quote(tok[k]));
          h.fields[k - 1].type = tok[k][0];
        }
        have_type = true;
      } else {
        std::vector<int> v;
        parse_list(ln, std::string(key).c_str(), v);
        for (std::size_t k = 0; k < v.size(); ++k) {
          if (key == "SIZE") {
            if (v[k] != 1 && v[k] != 2 && v[k] != 4 && v[k] != 8) throw ParseError(path, ln, "SIZE: expected 1, 2, 4 or 8, got " + std::to_string(v[k]));
            h.fields[k].size = v[k];
          } else {
            if (v[k] < 1) throw ParseError(path, ln, "COUNT: expected a positive count, got " + std::to_string(v[k]));
            h.fields[k].count = v[k];
          }
        }
        have_size |= key == "SIZE";
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      std::size_t v;
      if (tok.size() != 2 || !internal::parse_number(tok[1], v))
        throw ParseError(path, ln, std::string(key) + ": expected one non-negative integer");
      if (key == "WIDTH") h.width = v, have_width = true;
      else if (key == "HEIGHT") h.height = v;
      else h.points = v, have_points = true;
    } else if (key == "VIEWPOINT") {
      std::vector<double> v;
      parse_list(ln, "VIEWPOINT", v);
      if (v.size() != 7) throw ParseError(path, ln, "VIEWPOINT: expected 7 numbers (tx ty tz qw qx qy qz)");
      std::copy(v.begin(), v.end(), h.viewpoint.begin());
    } else if (key == "DATA") {
      if (tok.size() != 2) throw ParseError(path, ln, "expected 'DATA ascii|binary|binary_compressed'");
      if (tok[1] == "ascii") h.encoding = Encoding::ascii;
      else if (tok[1] == "binary") h.encoding = Encoding::binary_little_endian;
      else if (tok[1] == "binary_compressed") h.encoding = Encoding::binary_compressed;
      else throw ParseError(path, ln, "unknown PCD data encoding " + internal::quote(tok[1]) + ", expected ascii, binary or binary_compressed");
      have_data = true;
      break;
    } else {
      throw ParseError(path, ln, "unknown PCD header keyword " + internal::quote(key) +
                                     " (expected VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS or DATA)");
    }
  }
  if (!have_data) throw ParseError(path, cur.line(), "PCD header has no DATA line");
  if (!have_fields) throw ParseError(path, cur.line(), "PCD header has no FIELDS line");
  if (!have_size && h.encoding != Encoding::ascii) throw ParseError(path, cur.line(), "PCD header has no SIZE line");
  if (!have_type && h.encoding != Encoding::ascii) throw ParseError(path, cur.line(), "PCD header has no TYPE line");
  if (!have_width) throw ParseError(path, cur.line(), "PCD header has no WIDTH line");
  if (h.height != 0 && h.width > std::numeric_limits<std::size_t>::max() / h.height)
    throw ParseError(path, cur.line(), "WIDTH x HEIGHT overflows");
  if (!have_points) h.points = h.width * h.height;
  if (h.width * h.height != h.points)
    throw ParseError(path, cur.line(), "WIDTH x HEIGHT = " + std::to_string(h.width) + " x " + std::to_string(h.height) +
                                           " does not match POINTS " + std::to_string(h.points));
  for (const auto& f : h.fields) {
    ScalarType t = ScalarType::float32;
    if (!scalar_type_of(f, t))
      throw ParseError(path, cur.line(), "field '" + f.name + "' has an unsupported TYPE/SIZE pair " + f.type + std::to_string(f.size));
  }
  h.header_bytes = cur.offset();
  h.header_lines = cur.line();
  return h;
}

// How each column of the file lands in the cloud. A field with COUNT c > 1 is c columns named
// NAME_0 .. NAME_{c-1} (e.g. fpfh_0 .. fpfh_32), each read into a scalar field.
struct FieldPlan {
  std::vector<FieldRole> roles;     // per column
  std::vector<ScalarType> types;    // per column
  std::vector<bool> packed_rgb;     // per column
  std::vector<std::size_t> field;   // per column: index into PcdHeader::fields
  std::vector<std::size_t> element; // per column: which of the field's COUNT values
  std::vector<std::size_t> offset;  // per column: byte offset inside a point record
  std::size_t stride = 0;           // bytes per point record
};

FieldPlan plan_fields(const std::filesystem::path& path, const PcdHeader& h) {
  FieldPlan p;
  std::vector<std::string> names;
  std::vector<bool> skip;
  int rgb_fields = 0;
  for (std::size_t k = 0; k < h.fields.size(); ++k) {
    const auto& f = h.fields[k];
    ScalarType t = ScalarType::float32;
    scalar_type_of(f, t);
    const bool rgb = (f.name == "rgb" || f.name == "rgba") && f.size == 4 && f.count == 1 && rgb_fields++ == 0;
    for (int j = 0; j < f.count; ++j) {
      p.types.push_back(t);
      p.field.push_back(k);
      p.element.push_back(std::size_t(j));
      p.offset.push_back(p.stride + std::size_t(j) * std::size_t(f.size));
      p.packed_rgb.push_back(rgb);
      names.push_back(f.count == 1 ? f.name : f.name + "_" + std::to_string(j));
      skip.push_back(rgb || f.name == "_");
    }
    p.stride += std::size_t(f.size) * std::size_t(f.count);
  }
  p.roles = internal::resolve_roles(names, p.types, skip);
  if (!internal::has_positions(p.roles)) throw ParseError(path, 0, "PCD file has no x, y and z fields");
  return p;
}

/// The scratch buffer binary_compressed expands into (the whole uncompressed payload). Large ones are mapped
/// directly and marked for transparent huge pages on Linux: a fresh buffer is faulted in on every read, and
/// with 4 KB pages those faults cost more than the LZF expansion itself on a virtual machine.
class ScratchBytes {
 public:
  explicit ScratchBytes(std::size_t n) : size_(std::max<std::size_t>(n, 1)) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::size_t kHuge = std::size_t(2) << 20;
    if (size_ >= 2 * kHuge) {
      map_bytes_ = ((size_ + kHuge - 1) & ~(kHuge - 1)) + kHuge;
      void* m = mmap(nullptr, map_bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (m != MAP_FAILED) {
        map_ = m;
        const std::uintptr_t aligned = (reinterpret_cast<std::uintptr_t>(m) + kHuge - 1) & ~(kHuge - 1);
        madvise(reinterpret_cast<void*>(aligned), map_bytes_ - kHuge, MADV_HUGEPAGE);  // a hint; failure is harmless
        data_ = reinterpret_cast<std::uint8_t*>(aligned);
        return;
      }
      map_bytes_ = 0;
    }
#endif
    owned_ = std::make_unique_for_overwrite<std::uint8_t[]>(size_);
    data_ = owned_.get();
  }
  ~ScratchBytes() {
#if defined(__linux__)
    if (map_ != nullptr) munmap(map_, map_bytes_);
#endif
  }
  ScratchBytes(const ScratchBytes&) = delete;
  ScratchBytes& operator=(const ScratchBytes&) = delete;
  std::uint8_t* get() { return data_; }

 private:
  std::size_t size_;
  std::uint8_t* data_ = nullptr;
  std::unique_ptr<std::uint8_t[]> owned_;
  void* map_ = nullptr;
  std::size_t map_bytes_ = 0;
};

inline Vector3f unpack_rgb(std::uint32_t v) {
  return Vector3f(float((v >> 16) & 0xff), float((v >> 8) & 0xff), float(v & 0xff)) / 255.0f;
}

void reject_infinite(const std::filesystem::path& path, const PointCloud& cloud, const std::vector<std::size_t>* lines) {
  for (std::size_t k = 0; k < cloud.size(); ++k) {
    const auto& q = cloud.positions[k];
    if (std::isinf(q.x()) || std::isinf(q.y()) || std::isinf(q.z()))
      throw ParseError(path, lines ? (*lines)[k] : 0,
                       "point " + std::to_string(k) + " has an infinite coordinate; PCD allows NaN (no measurement) but not Inf");
  }
}

// Copies field-major or point-major binary data into the cloud.
void copy_binary(const char* data, const PcdHeader& h, const FieldPlan& p, bool field_major, PointCloud& cloud) {
  if (!field_major) {
    // Point-major records: copy in blocks that stay in cache while every field is visited.
    const std::size_t block = std::max<std::size_t>(1, (64u << 10) / std::max<std::size_t>(p.stride, 1));
    for (std::size_t first = 0; first < h.points; first += block) {
      const std::size_t m = std::min(block, h.points - first);
      for (std::size_t k = 0; k < p.roles.size(); ++k) {
        const char* base = data + first * p.stride + p.offset[k];
        if (p.packed_rgb[k]) {
          for (std::size_t i = 0; i < m; ++i) cloud.colors[first + i] = unpack_rgb(internal::load<std::uint32_t>(base + i * p.stride, false));
        } else if (p.roles[k].role != Role::skip) {
          internal::ColumnTarget t = internal::column_target(cloud, p.roles[k]);
          if (t.f) t.f += first * t.stride;
          if (t.i) t.i += first * t.stride;
          internal::copy_column(p.types[k], base, p.stride, m, false, t);
        }
      }
    }
    return;
  }
  // Field-major: field f occupies n * SIZE * COUNT bytes, point after point.
  const std::size_t n = h.points;
  std::vector<std::size_t> field_start(h.fields.size(), 0);
  for (std::size_t f = 1; f < h.fields.size(); ++f)
    field_start[f] = field_start[f - 1] + std::size_t(h.fields[f - 1].size) * std::size_t(h.fields[f - 1].count) * n;
  for (std::size_t k = 0; k < p.roles.size(); ++k) {
    const PcdField& f = h.fields[p.field[k]];
    const std::size_t stride = std::size_t(f.size) * std::size_t(f.count);
    const char* base = data + field_start[p.field[k]] + p.element[k] * std::size_t(f.size);
    if (p.packed_rgb[k]) {
      for (std::size_t i = 0; i < n; ++i) cloud.colors[i] = unpack_rgb(internal::load<std::uint32_t>(base + i * stride, false));
    } else if (p.roles[k].role != Role::skip) {
      internal::copy_column(p.types[k], base, stride, n, false, internal::column_target(cloud, p.roles[k]));
    }
  }
}

PointCloud read_pcd_impl(const std::filesystem::path& path) {
  const auto file = internal::read_file_bytes(path);
  const std::string_view bytes = file.view();
  const PcdHeader h = parse_header(path, bytes);
  const FieldPlan p = plan_fields(path, h);
  const std::size_t n = h.points;
  const std::size_t available = bytes.size() - h.header_bytes;
  PointCloud cloud;
  if (h.encoding != Encoding::ascii) {
    if (p.stride != 0 && n > available / p.stride && h.encoding == Encoding::binary_little_endian)
      throw ParseError(path, 0, "truncated binary payload: header declares " + std::to_string(n) + " points of " + std::to_string(p.stride) +
                                    " bytes (" + std::to_string(n * p.stride) + " bytes from offset " + std::to_string(h.header_bytes) +
                                    "), the file has " + std::to_string(available) + " (point " +
                                    std::to_string(available / std::max<std::size_t>(p.stride, 1)) + " is incomplete)");
  } else if (n > available) {
    throw ParseError(path, h.header_lines, "header declares " + std::to_string(n) + " points but only " + std::to_string(available) +
                                               " bytes of data follow");
  }
  if (h.encoding == Encoding::binary_compressed && p.stride != 0 && n > std::size_t(0xFFFFFFFFu) / p.stride)
    throw ParseError(path, 0, "binary_compressed: " + std::to_string(n) + " points of " + std::to_string(p.stride) +
                                  " bytes exceed the format's 4 GiB payload limit; POINTS is wrong");
  if (h.encoding == Encoding::binary_compressed && available >= 8) {
    const std::uint32_t uncompressed = internal::load<std::uint32_t>(bytes.data() + h.header_bytes + 4, !internal::host_is_little_endian());
    if (std::size_t(uncompressed) != n * p.stride)
      throw ParseError(path, 0, "binary_compressed: uncompressed size " + std::to_string(uncompressed) + " (byte offset " +
                                    std::to_string(h.header_bytes + 4) + ") does not match " + std::to_string(n) + " points x " +
                                    std::to_string(p.stride) + " bytes = " + std::to_string(n * p.stride));
  }
  internal::allocate_fields(cloud, p.roles, n);
  if (std::find(p.packed_rgb.begin(), p.packed_rgb.end(), true) != p.packed_rgb.end()) cloud.colors.resize(n);

  if (h.encoding == Encoding::binary_little_endian) {
    if (!internal::host_is_little_endian()) throw IoError(path, "binary PCD reading needs a little-endian host");
    copy_binary(bytes.data() + h.header_bytes, h, p, false, cloud);
    const std::size_t used = n * p.stride;
    const auto rest = bytes.substr(h.header_bytes + used);
    if (!std::all_of(rest.begin(), rest.end(), [](char c) { return c == '\n' || c == '\r' || c == ' ' || c == '\0'; }))
      throw ParseError(path, 0, std::to_string(rest.size()) + " bytes of data after the last point at byte offset " +
                                    std::to_string(h.header_bytes + used) + "; POINTS or the field sizes do not match the payload");
    reject_infinite(path, cloud, nullptr);
  } else if (h.encoding == Encoding::binary_compressed) {
    const std::size_t at = h.header_bytes;
    if (available < 8)
      throw ParseError(path, 0, "truncated binary_compressed payload: expected an 8-byte size header at byte offset " + std::to_string(at));
    const std::uint32_t compressed = internal::load<std::uint32_t>(bytes.data() + at, !internal::host_is_little_endian());
    const std::uint32_t uncompressed = internal::load<std::uint32_t>(bytes.data() + at + 4, !internal::host_is_little_endian());
    if (std::size_t(uncompressed) != n * p.stride)
      throw ParseError(path, 0, "binary_compressed: uncompressed size " + std::to_string(uncompressed) + " (byte offset " +
                                    std::to_string(at + 4) + ") does not match " + std::to_string(n) + " points x " +
                                    std::to_string(p.stride) + " bytes = " + std::to_string(n * p.stride));
    if (std::size_t(compressed) > available - 8)
      throw ParseError(path, 0, "binary_compressed: compressed size " + std::to_string(compressed) + " (byte offset " + std::to_string(at) +
                                    ") exceeds the " + std::to_string(available - 8) + " bytes left in the file");
    ScratchBytes raw(uncompressed);
    if (uncompressed > 0 &&
        !internal::lzf_decompress(reinterpret_cast<const std::uint8_t*>(bytes.data() + at + 8), compressed, raw.get(), uncompressed))
      throw ParseError(path, 0, "binary_compressed: corrupt LZF data at byte offset " + std::to_string(at + 8) + " (expected " +
                                    std::to_string(compressed) + " compressed bytes to expand to " + std::to_string(uncompressed) + ")");
    copy_binary(reinterpret_cast<const char*>(raw.get()), h, p, true, cloud);
    reject_infinite(path, cloud, nullptr);
  } else {
    LineCursor cur(bytes.substr(h.header_bytes), h.header_lines + 1);
    std::vector<std::string_view> tok;
    std::vector<internal::ColumnTarget> targets;
    for (const auto& r : p.roles) targets.push_back(internal::column_target(cloud, r));
    std::size_t values_per_point = 0;
    for (const auto& f : h.fields) values_per_point += std::size_t(f.count);
    std::vector<std::size_t> lines(n);
    std::size_t i = 0;
    while (!cur.at_end()) {
      const std::string_view line = cur.next();
      if (internal::trim(line).empty()) continue;
      if (i == n)
        throw ParseError(path, cur.line(), "more points than the header's POINTS " + std::to_string(n));
      internal::split_blanks(line, tok);
      if (tok.size() != values_per_point)
        throw ParseError(path, cur.line(), "expected " + std::to_string(values_per_point) + " values per point (FIELDS x COUNT), found " +
                                               std::to_string(tok.size()));
      for (std::size_t k = 0; k < p.roles.size(); ++k) {  // columns are in token order
        const auto& f = h.fields[p.field[k]];
        const std::size_t t = k;
        if (p.packed_rgb[k]) {
          std::uint32_t packed;
          if (f.type == 'F') {
            float v;
            if (!internal::parse_number(tok[t], v))
              throw ParseError(path, cur.line(), "field '" + f.name + "': expected a packed float colour, got " + internal::quote(tok[t]));
            // Packed floats are tiny (top byte 0); a value >= 1 is an integer written in decimal.
            if (!(std::abs(v) < 4294967296.0f))
              throw ParseError(path, cur.line(), "field '" + f.name + "': packed colour " + internal::quote(tok[t]) + " out of range");
            if (std::abs(v) >= 1.0f) packed = std::uint32_t(std::abs(v));
            else std::memcpy(&packed, &v, 4);
          } else {
            double v;
            if (!internal::parse_typed(tok[t], p.types[k], v))
              throw ParseError(path, cur.line(), "field '" + f.name + "': expected a packed integer colour, got " + internal::quote(tok[t]));
            packed = std::uint32_t(std::int64_t(v));
          }
          cloud.colors[i] = unpack_rgb(packed);
        } else if (p.roles[k].role != Role::skip) {
          double v;
          if (!internal::parse_typed(tok[t], p.types[k], v))
            throw ParseError(path, cur.line(), "field '" + f.name + "': expected a " + std::string(1, f.type) + std::to_string(f.size) +
                                                   " value, got " + internal::quote(tok[t]));
          internal::store_value(targets[k], i, v);
        }
      }
      lines[i++] = cur.line();
    }
    if (i != n)
      throw ParseError(path, cur.line() + 1, "unexpected end of file: header declares " + std::to_string(n) + " points, found " +
                                                 std::to_string(i));
    reject_infinite(path, cloud, &lines);
  }
  if (h.height > 1) {
    cloud.width = int(h.width);
    cloud.height = int(h.height);
  }
  return cloud;
}

struct OutField {
  std::string name;
  char type;  // 'F', 'I', 'U'
  const float* f = nullptr;
  const std::int32_t* i = nullptr;
  const Vector3f* rgb = nullptr;
  std::size_t stride = 1;
};

std::uint32_t pack_rgb(const Vector3f& c) {
  auto b = [](float v) { return std::uint32_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
  return b(c.x()) << 16 | b(c.y()) << 8 | b(c.z());
}

}  // namespace

PcdHeader read_pcd_header(const std::filesystem::path& path) {
  const auto file = internal::read_file_bytes(path);
  return parse_header(path, file.view());
}

PointCloud read_pcd(const std::filesystem::path& path) { return read_pcd_impl(path); }

void write_pcd(const std::filesystem::path& path, const PointCloud& cloud, const WriteCloudSettings& s) {
  cloud.check_consistent();
  if (s.encoding == Encoding::binary_big_endian)
    throw InvalidArgument(path.string() + ": PCD has no big-endian encoding; use ascii, binary or binary_compressed");
  const bool ascii = s.encoding == Encoding::ascii;
  const std::size_t n = cloud.size();
  std::vector<OutField> fields;
  auto vec3 = [&](const std::vector<Vector3f>& v, const char* a, const char* b, const char* c) {
    const char* names[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) fields.push_back({names[k], 'F', v.empty() ? nullptr : v.data()->data() + k, nullptr, nullptr, 3});
  };
  vec3(cloud.positions, "x", "y", "z");
  if (s.write_normals && cloud.has_normals()) vec3(cloud.normals, "normal_x", "normal_y", "normal_z");
  if (s.write_colors && cloud.has_colors()) fields.push_back({"rgb", ascii ? 'U' : 'F', nullptr, nullptr, cloud.colors.data(), 1});
  if (cloud.has_intensities()) fields.push_back({"intensity", 'F', cloud.intensities.data(), nullptr, nullptr, 1});
  if (s.write_labels && cloud.has_labels()) fields.push_back({"label", 'I', nullptr, cloud.labels.data(), nullptr, 1});
  if (cloud.has_curvatures()) fields.push_back({"curvature", 'F', cloud.curvatures.data(), nullptr, nullptr, 1});
  if (s.write_scalar_fields)
    for (const auto& [name, v] : cloud.scalar_fields)
      if (cloud.has_scalar_field(name)) {
        if (name.empty() || name.find_first_of(" \t\r\n") != std::string::npos)
          throw InvalidArgument("scalar field name '" + name + "' cannot be written to PCD (empty or contains whitespace)");
        fields.push_back({name, 'F', v.data(), nullptr, nullptr, 1});
      }
  const bool organized = cloud.is_organized();
  std::string h = "# .PCD v0.7 - Point Cloud Data file format (written by rpk)\nVERSION 0.7\nFIELDS";
  for (const auto& f : fields) h += " " + f.name;
  h += "\nSIZE";
  for (std::size_t k = 0; k < fields.size(); ++k) h += " 4";
  h += "\nTYPE";
  for (const auto& f : fields) h += std::string(" ") + f.type;
  h += "\nCOUNT";
  for (std::size_t k = 0; k < fields.size(); ++k) h += " 1";
  h += "\nWIDTH " + std::to_string(organized ? std::size_t(cloud.width) : n) + "\nHEIGHT " +
       std::to_string(organized ? std::size_t(cloud.height) : std::size_t(1)) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
       "\nDATA " + (ascii ? "ascii" : s.encoding == Encoding::binary_compressed ? "binary_compressed" : "binary") + "\n";
  AtomicFile file(path);
  auto& os = file.stream();
  os.write(h.data(), std::streamsize(h.size()));
  if (ascii) {
    std::string line;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < fields.size(); ++k) {
        if (k) line += ' ';
        const auto& f = fields[k];
        if (f.rgb) internal::append_number(line, pack_rgb(f.rgb[i]));
        else if (f.i) internal::append_number(line, f.i[i]);
        else {
          const float v = f.f[i * f.stride];
          if (std::isnan(v)) line += "nan";
          else internal::append_number(line, v, s.ascii_precision);
        }
      }
      line += '\n';
      if (line.size() > (1u << 20)) {
        os.write(line.data(), std::streamsize(line.size()));
        line.clear();
      }
    }
    os.write(line.data(), std::streamsize(line.size()));
  } else {
    const bool compressed = s.encoding == Encoding::binary_compressed;
    const std::size_t stride = 4 * fields.size();
    std::vector<char> buf(n * stride);
    for (std::size_t k = 0; k < fields.size(); ++k) {
      const auto& f = fields[k];
      // Point-major for "binary", field-major for "binary_compressed".
      char* base = compressed ? buf.data() + k * 4 * n : buf.data() + 4 * k;
      const std::size_t step = compressed ? 4 : stride;
      for (std::size_t i = 0; i < n; ++i) {
        char* d = base + i * step;
        if (f.rgb) {
          const std::uint32_t v = pack_rgb(f.rgb[i]);
          std::memcpy(d, &v, 4);
        } else if (f.i) {
          std::memcpy(d, &f.i[i], 4);
        } else {
          std::memcpy(d, &f.f[i * f.stride], 4);
        }
      }
    }
    if (compressed) {
      const auto packed = internal::lzf_compress(reinterpret_cast<const std::uint8_t*>(buf.data()), buf.size());
      char sizes[8];
      internal::store(sizes, std::uint32_t(packed.size()), !internal::host_is_little_endian());
      internal::store(sizes + 4, std::uint32_t(buf.size()), !internal::host_is_little_endian());
      os.write(sizes, 8);
      os.write(reinterpret_cast<const char*>(packed.data()), std::streamsize(packed.size()));
    } else {
      os.write(buf.data(), std::streamsize(buf.size()));
    }
  }
  file.commit();
}

}  // namespace rpk::io
