// Text point cloud formats (.xyz, .xyzn, .xyzrgb, .csv, .pts): one bulk read, per-line tokenising,
// std::from_chars for numbers.
#include "rpk/io/text_cloud.hpp"

#include <algorithm>
#include <cctype>

#include "io/internal/cloud_fields.hpp"
#include "io/internal/file_bytes.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"

namespace rpk::io {

using internal::LineCursor;

namespace {

enum class Layout { xyz, xyzn, xyzrgb, csv, pts, unknown };

Layout layout_of(const std::filesystem::path& path) {
  const std::string e = internal::lower_extension(path);
  if (e == ".xyz") return Layout::xyz;
  if (e == ".xyzn") return Layout::xyzn;
  if (e == ".xyzrgb") return Layout::xyzrgb;
  if (e == ".csv") return Layout::csv;
  if (e == ".pts") return Layout::pts;
  return Layout::unknown;
}

bool skip_line(std::string_view line) {
  const auto t = internal::trim(line);
  return t.empty() || t.front() == '#';
}

float parse_or_throw(const std::filesystem::path& path, std::size_t line, std::string_view tok, const char* what) {
  float v;
  if (!internal::parse_number(tok, v))
    throw ParseError(path, line, std::string("expected a number for ") + what + ", got " + internal::quote(tok));
  return v;
}

void check_finite(const std::filesystem::path& path, std::size_t line, const Vector3f& p) {
  if (!p.allFinite())
    throw ParseError(path, line, "non-finite coordinate (NaN/Inf); text clouds are unorganized, so non-finite positions are "
                                 "rejected (see docs/io.md)");
}

// 0..1 colours stay; anything above 1 means the file stores 0..255.
void normalise_colors(std::vector<Vector3f>& colors, bool force_255) {
  float mx = 0;
  for (const auto& c : colors) mx = std::max(mx, c.maxCoeff());
  if (force_255 || mx > 1.0f)
    for (auto& c : colors) c /= 255.0f;
}

PointCloud read_columns(const std::filesystem::path& path, std::string_view text, Layout layout) {
  PointCloud cloud;
  LineCursor cur(text);
  std::vector<std::string_view> tok;
  const std::size_t min_cols = layout == Layout::xyz ? 3 : 6;
  const char* names[6] = {"x", "y", "z", layout == Layout::xyzn ? "nx" : "r", layout == Layout::xyzn ? "ny" : "g",
                          layout == Layout::xyzn ? "nz" : "b"};
  while (!cur.at_end()) {
    const std::string_view line = cur.next();
    if (skip_line(line)) continue;
    internal::split_blanks(line, tok);
    if (tok.size() < min_cols)
      throw ParseError(path, cur.line(), "expected at least " + std::to_string(min_cols) + " columns, found " +
                                             std::to_string(tok.size()));
    float v[6];
    for (std::size_t k = 0; k < min_cols; ++k) v[k] = parse_or_throw(path, cur.line(), tok[k], names[k]);
    const Vector3f p(v[0], v[1], v[2]);
    check_finite(path, cur.line(), p);
    cloud.positions.push_back(p);
    if (layout == Layout::xyzn) cloud.normals.emplace_back(v[3], v[4], v[5]);
    if (layout == Layout::xyzrgb) cloud.colors.emplace_back(v[3], v[4], v[5]);
  }
  if (layout == Layout::xyzrgb) normalise_colors(cloud.colors, false);
  return cloud;
}

PointCloud read_csv(const std::filesystem::path& path, std::string_view text) {
  LineCursor cur(text);
  std::vector<std::string_view> tok;
  std::string_view header;
  while (!cur.at_end() && internal::trim(header = cur.next()).empty()) {
  }
  if (internal::trim(header).empty()) throw ParseError(path, 0, "CSV file has no header row");
  internal::split_on(header, ',', tok);
  std::vector<std::string> names;
  for (auto t : tok) {
    std::string n(t);
    if (n.size() >= 2 && n.front() == '"' && n.back() == '"') n = n.substr(1, n.size() - 2);
    if (n.empty()) throw ParseError(path, cur.line(), "empty column name in the CSV header");
    std::string lower = n;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    names.push_back(lower == "x" || lower == "y" || lower == "z" ? lower : n);
  }
  std::vector<std::string> role_names = names;
  for (auto& n : role_names) std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  const auto roles = internal::resolve_roles(role_names, std::vector<internal::ScalarType>(names.size(), internal::ScalarType::float32),
                                             std::vector<bool>(names.size(), false));
  auto fixed_roles = roles;
  for (std::size_t k = 0; k < fixed_roles.size(); ++k)
    if (fixed_roles[k].role == internal::Role::scalar) fixed_roles[k].scalar_name = names[k];
  if (!internal::has_positions(fixed_roles))
    throw ParseError(path, cur.line(), "CSV header must name columns x, y and z, got " + internal::quote(header));
  const std::size_t header_line = cur.line();
  // Count rows first so that every column is written in place.
  std::size_t rows = 0;
  {
    LineCursor count(cur.rest());
    while (!count.at_end())
      if (!internal::trim(count.next()).empty()) ++rows;
  }
  PointCloud cloud;
  internal::allocate_fields(cloud, fixed_roles, rows);
  std::vector<internal::ColumnTarget> targets;
  for (const auto& r : fixed_roles) targets.push_back(internal::column_target(cloud, r));
  std::size_t row = 0;
  LineCursor body(cur.rest(), header_line + 1);
  while (!body.at_end()) {
    const std::string_view line = body.next();
    if (internal::trim(line).empty()) continue;
    internal::split_on(line, ',', tok);
    if (tok.size() != names.size())
      throw ParseError(path, body.line(), "expected " + std::to_string(names.size()) + " comma-separated values (as in the header), found " +
                                              std::to_string(tok.size()));
    for (std::size_t k = 0; k < tok.size(); ++k) {
      double v;
      if (fixed_roles[k].role == internal::Role::label) {
        std::int64_t iv;
        if (!internal::parse_number(tok[k], iv))
          throw ParseError(path, body.line(), "column '" + names[k] + "': expected an integer label, got " + internal::quote(tok[k]));
        v = double(iv);
      } else {
        float f;
        if (!internal::parse_number(tok[k], f))
          throw ParseError(path, body.line(), "column '" + names[k] + "': expected a number, got " + internal::quote(tok[k]));
        v = f;
      }
      internal::store_value(targets[k], row, v);
    }
    check_finite(path, body.line(), cloud.positions[row]);
    ++row;
  }
  if (cloud.has_colors()) normalise_colors(cloud.colors, false);
  return cloud;
}

PointCloud read_pts(const std::filesystem::path& path, std::string_view text) {
  LineCursor cur(text);
  std::vector<std::string_view> tok;
  std::string_view first;
  while (!cur.at_end() && skip_line(first = cur.next())) {
  }
  std::size_t declared = 0;
  if (skip_line(first) || !internal::parse_number(internal::trim(first), declared))
    throw ParseError(path, cur.line(), "expected the point count on the first line of a .pts file, got " + internal::quote(first));
  const std::size_t count_line = cur.line();
  PointCloud cloud;
  if (declared <= text.size()) cloud.reserve(declared);
  std::size_t columns = 0;
  while (!cur.at_end()) {
    const std::string_view line = cur.next();
    if (skip_line(line)) continue;
    internal::split_blanks(line, tok);
    if (columns == 0) {
      columns = tok.size();
      if (columns != 3 && columns != 4 && columns != 6 && columns != 7)
        throw ParseError(path, cur.line(), "expected 3 (x y z), 4 (+ intensity), 6 (+ r g b) or 7 columns, found " +
                                               std::to_string(columns));
    } else if (tok.size() != columns) {
      throw ParseError(path, cur.line(), "expected " + std::to_string(columns) + " columns like the first point, found " +
                                             std::to_string(tok.size()));
    }
    static const char* names[7] = {"x", "y", "z", "intensity or r", "g", "b", "b"};
    float v[7];
    for (std::size_t k = 0; k < columns; ++k) v[k] = parse_or_throw(path, cur.line(), tok[k], names[k]);
    const Vector3f p(v[0], v[1], v[2]);
    check_finite(path, cur.line(), p);
    cloud.positions.push_back(p);
    if (columns == 4 || columns == 7) cloud.intensities.push_back(v[3]);
    if (columns == 6) cloud.colors.emplace_back(v[3], v[4], v[5]);
    if (columns == 7) cloud.colors.emplace_back(v[4], v[5], v[6]);
  }
  if (cloud.size() != declared)
    throw ParseError(path, count_line, "the first line declares " + std::to_string(declared) + " points but the file holds " +
                                           std::to_string(cloud.size()));
  normalise_colors(cloud.colors, true);
  return cloud;
}

void flush_if_big(std::ostream& os, std::string& s) {
  if (s.size() > (1u << 20)) {
    os.write(s.data(), std::streamsize(s.size()));
    s.clear();
  }
}

void append_vec(std::string& s, const Vector3f& v, int precision, char sep) {
  internal::append_number(s, v.x(), precision);
  s += sep;
  internal::append_number(s, v.y(), precision);
  s += sep;
  internal::append_number(s, v.z(), precision);
}

}  // namespace

bool is_text_cloud_extension(const std::filesystem::path& path) { return layout_of(path) != Layout::unknown; }

PointCloud read_text_cloud(const std::filesystem::path& path) {
  const Layout layout = layout_of(path);
  if (layout == Layout::unknown)
    throw InvalidArgument(path.string() + ": not a text cloud extension, expected .xyz, .xyzn, .xyzrgb, .csv or .pts");
  const auto file = internal::read_file_bytes(path);
  switch (layout) {
    case Layout::csv: return read_csv(path, file.view());
    case Layout::pts: return read_pts(path, file.view());
    default: return read_columns(path, file.view(), layout);
  }
}

void write_text_cloud(const std::filesystem::path& path, const PointCloud& cloud, const WriteCloudSettings& settings) {
  const Layout layout = layout_of(path);
  if (layout == Layout::unknown)
    throw InvalidArgument(path.string() + ": not a text cloud extension, expected .xyz, .xyzn, .xyzrgb, .csv or .pts");
  cloud.check_consistent();
  if (layout == Layout::xyzn && !cloud.has_normals())
    throw InvalidArgument(path.string() + ": .xyzn needs normals, but the cloud has none");
  if (layout == Layout::xyzrgb && !cloud.has_colors())
    throw InvalidArgument(path.string() + ": .xyzrgb needs colours, but the cloud has none");
  const int prec = settings.ascii_precision;
  AtomicFile file(path);
  auto& os = file.stream();
  std::string s;
  const std::size_t n = cloud.size();
  if (layout == Layout::csv) {
    const bool normals = settings.write_normals && cloud.has_normals();
    const bool colors = settings.write_colors && cloud.has_colors();
    const bool labels = settings.write_labels && cloud.has_labels();
    std::vector<const std::vector<float>*> extra;
    s = "x,y,z";
    if (normals) s += ",nx,ny,nz";
    if (colors) s += ",red,green,blue";
    if (cloud.has_intensities()) s += ",intensity";
    if (labels) s += ",label";
    if (cloud.has_curvatures()) s += ",curvature";
    if (settings.write_scalar_fields)
      for (const auto& [name, v] : cloud.scalar_fields)
        if (cloud.has_scalar_field(name)) {
          if (name.empty() || name.find_first_of(",\r\n") != std::string::npos)
            throw InvalidArgument("scalar field name '" + name + "' cannot be written as a CSV column");
          s += "," + name;
          extra.push_back(&v);
        }
    s += '\n';
    for (std::size_t i = 0; i < n; ++i) {
      append_vec(s, cloud.positions[i], prec, ',');
      if (normals) s += ',', append_vec(s, cloud.normals[i], prec, ',');
      if (colors) s += ',', append_vec(s, cloud.colors[i], prec, ',');
      if (cloud.has_intensities()) s += ',', internal::append_number(s, cloud.intensities[i], prec);
      if (labels) s += ',', internal::append_number(s, cloud.labels[i]);
      if (cloud.has_curvatures()) s += ',', internal::append_number(s, cloud.curvatures[i], prec);
      for (const auto* v : extra) s += ',', internal::append_number(s, (*v)[i], prec);
      s += '\n';
      flush_if_big(os, s);
    }
  } else if (layout == Layout::pts) {
    s = std::to_string(n) + "\n";
    for (std::size_t i = 0; i < n; ++i) {
      append_vec(s, cloud.positions[i], prec, ' ');
      if (cloud.has_intensities()) s += ' ', internal::append_number(s, cloud.intensities[i], prec);
      if (settings.write_colors && cloud.has_colors())
        for (int k = 0; k < 3; ++k) {
          s += ' ';
          internal::append_number(s, int(std::lround(std::clamp(cloud.colors[i][k], 0.0f, 1.0f) * 255.0f)));
        }
      s += '\n';
      flush_if_big(os, s);
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      append_vec(s, cloud.positions[i], prec, ' ');
      if (layout == Layout::xyzn) s += ' ', append_vec(s, cloud.normals[i], prec, ' ');
      if (layout == Layout::xyzrgb) s += ' ', append_vec(s, cloud.colors[i], prec, ' ');
      s += '\n';
      flush_if_big(os, s);
    }
  }
  os.write(s.data(), std::streamsize(s.size()));
  file.commit();
}

}  // namespace rpk::io
