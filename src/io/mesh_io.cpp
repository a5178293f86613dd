// Mesh files: PLY (via ply.cpp), STL ascii / binary and Wavefront OBJ. STL stores unshared triangle
// corners; reading merges bit-identical positions so the mesh comes back indexed.
#include "rpk/io/mesh_io.hpp"

#include <cmath>
#include <cstring>
#include <unordered_map>

#include "io/internal/file_bytes.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"
#include "rpk/io/ply.hpp"

namespace rpk::io {

using internal::LineCursor;

namespace {

struct PositionKey {
  std::uint32_t x, y, z;
  bool operator==(const PositionKey&) const = default;
};
struct PositionHash {
  std::size_t operator()(const PositionKey& k) const {
    std::uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
    h ^= (k.y + 0x7F4A7C15ull + (h << 6) + (h >> 2)) * 0xBF58476D1CE4E5B9ull;
    h ^= (k.z + 0x94D049BBull + (h << 6) + (h >> 2)) * 0x94D049BB133111EBull;
    return std::size_t(h ^ (h >> 31));
  }
};

// Merges corners with bit-identical positions (+0 and -0 unified).
class VertexMerger {
 public:
  explicit VertexMerger(TriangleMesh& mesh) : mesh_(mesh) {}
  std::uint32_t add(Vector3f p) {
    for (int k = 0; k < 3; ++k)
      if (p[k] == 0.0f) p[k] = 0.0f;
    PositionKey key;
    std::memcpy(&key.x, &p.x(), 4);
    std::memcpy(&key.y, &p.y(), 4);
    std::memcpy(&key.z, &p.z(), 4);
    auto [it, inserted] = index_.try_emplace(key, std::uint32_t(mesh_.vertices.size()));
    if (inserted) mesh_.vertices.push_back(p);
    return it->second;
  }

 private:
  TriangleMesh& mesh_;
  std::unordered_map<PositionKey, std::uint32_t, PositionHash> index_;
};

bool stl_size_matches(std::string_view bytes) {
  if (bytes.size() < 84) return false;
  const std::uint32_t n = internal::load<std::uint32_t>(bytes.data() + 80, !internal::host_is_little_endian());
  return bytes.size() == 84 + 50 * std::uint64_t(n);
}

// Ascii STL: "solid" first, then (after the name line) "facet" or "endsolid". Binary files whose
// 80-byte header happens to start with "solid" fail the second test.
bool looks_like_ascii_stl(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size() && internal::is_space(bytes[i])) ++i;
  if (bytes.substr(i, 5) != "solid") return false;
  const std::size_t nl = bytes.find('\n', i);
  if (nl == std::string_view::npos) return false;
  i = nl + 1;
  while (i < bytes.size() && (internal::is_space(bytes[i]) || bytes[i] == '\n')) ++i;
  return bytes.substr(i, 5) == "facet" || bytes.substr(i, 8) == "endsolid";
}

TriangleMesh read_stl_binary(const std::filesystem::path& path, std::string_view bytes) {
  if (bytes.size() < 84)
    throw ParseError(path, 0, "binary STL needs an 84-byte header (80 bytes + triangle count), the file has " + std::to_string(bytes.size()));
  const std::uint32_t n = internal::load<std::uint32_t>(bytes.data() + 80, !internal::host_is_little_endian());
  const std::uint64_t expected = 84 + 50 * std::uint64_t(n);
  if (bytes.size() != expected)
    throw ParseError(path, 0, "STL triangle count mismatch: the header (byte offset 80) declares " + std::to_string(n) +
                                  " triangles = " + std::to_string(expected) + " bytes, the file has " + std::to_string(bytes.size()));
  TriangleMesh mesh;
  VertexMerger merge(mesh);
  mesh.triangles.reserve(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    const char* p = bytes.data() + 84 + 50 * std::size_t(t) + 12;  // skip the facet normal
    std::array<std::uint32_t, 3> tri;
    for (int c = 0; c < 3; ++c) {
      Vector3f v;
      for (int k = 0; k < 3; ++k) v[k] = internal::load<float>(p + 12 * c + 4 * k, !internal::host_is_little_endian());
      if (!v.allFinite())
        throw ParseError(path, 0, "triangle " + std::to_string(t) + " (byte offset " + std::to_string(84 + 50 * std::size_t(t)) +
                                      ") has a non-finite vertex");
      tri[std::size_t(c)] = merge.add(v);
    }
    mesh.triangles.push_back(tri);
  }
  return mesh;
}

TriangleMesh read_stl_ascii(const std::filesystem::path& path, std::string_view bytes) {
  TriangleMesh mesh;
  VertexMerger merge(mesh);
  LineCursor cur(bytes);
  std::vector<std::string_view> tok;
  std::array<std::uint32_t, 3> tri{};
  int corners = -1;  // -1: outside a facet loop
  bool ended = false;
  while (!cur.at_end()) {
    internal::split_blanks(cur.next(), tok);
    if (tok.empty()) continue;
    const auto key = tok[0];
    const std::size_t ln = cur.line();
    if (key == "solid" || key == "facet" || key == "endsolid") {
      ended = key == "endsolid";
      continue;
    }
    if (key == "outer") {
      corners = 0;
    } else if (key == "vertex") {
      if (corners < 0 || corners >= 3) throw ParseError(path, ln, "'vertex' outside an 'outer loop' or more than 3 per facet");
      if (tok.size() != 4) throw ParseError(path, ln, "expected 'vertex x y z'");
      Vector3f v;
      for (int k = 0; k < 3; ++k)
        if (!internal::parse_number(tok[std::size_t(k) + 1], v[k]))
          throw ParseError(path, ln, "expected a number, got " + internal::quote(tok[std::size_t(k) + 1]));
      if (!v.allFinite()) throw ParseError(path, ln, "non-finite vertex coordinate");
      tri[std::size_t(corners++)] = merge.add(v);
    } else if (key == "endloop") {
      if (corners != 3) throw ParseError(path, ln, "facet has " + std::to_string(std::max(corners, 0)) + " vertices, expected 3");
      mesh.triangles.push_back(tri);
      corners = -1;
    } else if (key == "endfacet") {
    } else {
      throw ParseError(path, ln, "unexpected STL keyword " + internal::quote(key));
    }
  }
  if (corners >= 0) throw ParseError(path, cur.line(), "unexpected end of file inside a facet");
  if (!ended) throw ParseError(path, cur.line(), "ascii STL ends without 'endsolid' (truncated?)");
  return mesh;
}

// OBJ index (1-based, or negative = relative to the end) to 0-based.
std::int64_t obj_index(const std::filesystem::path& path, std::size_t ln, std::string_view tok, std::size_t count, const char* what) {
  std::int64_t i;
  if (!internal::parse_number(tok, i) || i == 0)
    throw ParseError(path, ln, std::string("expected a non-zero ") + what + " index, got " + internal::quote(tok));
  const std::int64_t idx = i > 0 ? i - 1 : std::int64_t(count) + i;
  if (idx < 0 || idx >= std::int64_t(count))
    throw ParseError(path, ln, std::string(what) + " index " + std::to_string(i) + " out of range (only " + std::to_string(count) +
                                   " defined so far)");
  return idx;
}

}  // namespace

bool is_mesh_extension(const std::filesystem::path& path) {
  const auto e = internal::lower_extension(path);
  return e == ".ply" || e == ".stl" || e == ".obj";
}

bool is_binary_stl(const std::filesystem::path& path) {
  const auto f = internal::read_file_bytes(path);
  return stl_size_matches(f.view()) || !looks_like_ascii_stl(f.view());
}

TriangleMesh read_stl(const std::filesystem::path& path) {
  const auto f = internal::read_file_bytes(path);
  // Binary files may start with "solid" too; the exact size identifies them.
  if (stl_size_matches(f.view()) || !looks_like_ascii_stl(f.view())) return read_stl_binary(path, f.view());
  return read_stl_ascii(path, f.view());
}

void write_stl(const std::filesystem::path& path, const TriangleMesh& mesh, Encoding encoding) {
  mesh.check_consistent();
  const auto normals = triangle_normals(mesh);
  AtomicFile file(path);
  auto& os = file.stream();
  if (encoding == Encoding::ascii) {
    std::string s = "solid rpk\n";
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      s += "facet normal ";
      for (int k = 0; k < 3; ++k) internal::append_number(s, normals[t][k], 9), s += k < 2 ? " " : "\n";
      s += " outer loop\n";
      for (auto v : mesh.triangles[t]) {
        s += "  vertex ";
        for (int k = 0; k < 3; ++k) internal::append_number(s, mesh.vertices[v][k], 9), s += k < 2 ? " " : "\n";
      }
      s += " endloop\nendfacet\n";
    }
    s += "endsolid rpk\n";
    os.write(s.data(), std::streamsize(s.size()));
  } else {
    std::vector<char> buf(84 + 50 * mesh.triangles.size(), 0);
    const char title[] = "binary STL written by rpk";
    std::memcpy(buf.data(), title, sizeof title);
    const bool swap = !internal::host_is_little_endian();
    internal::store(buf.data() + 80, std::uint32_t(mesh.triangles.size()), swap);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      char* p = buf.data() + 84 + 50 * t;
      for (int k = 0; k < 3; ++k) internal::store(p + 4 * k, normals[t][k], swap);
      for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) internal::store(p + 12 + 12 * c + 4 * k, mesh.vertices[mesh.triangles[t][std::size_t(c)]][k], swap);
    }
    os.write(buf.data(), std::streamsize(buf.size()));
  }
  file.commit();
}

TriangleMesh read_obj(const std::filesystem::path& path) {
  const auto f = internal::read_file_bytes(path);
  TriangleMesh mesh;
  std::vector<Vector3f> normals, colors;
  std::vector<std::int64_t> vertex_normal;  // normal index per vertex, -1 = none
  std::size_t texcoords = 0;
  LineCursor cur(f.view());
  std::vector<std::string_view> tok, parts;
  std::vector<std::uint32_t> poly;
  while (!cur.at_end()) {
    internal::split_blanks(cur.next(), tok);
    if (tok.empty() || tok[0].front() == '#') continue;
    const auto key = tok[0];
    const std::size_t ln = cur.line();
    auto vec3 = [&](std::size_t first) {
      Vector3f v;
      for (int k = 0; k < 3; ++k)
        if (!internal::parse_number(tok[first + std::size_t(k)], v[k]))
          throw ParseError(path, ln, "expected a number, got " + internal::quote(tok[first + std::size_t(k)]));
      return v;
    };
    if (key == "v") {
      if (tok.size() != 4 && tok.size() != 5 && tok.size() != 7)
        throw ParseError(path, ln, "expected 'v x y z [w]' or 'v x y z r g b', found " + std::to_string(tok.size() - 1) + " values");
      const Vector3f v = vec3(1);
      if (!v.allFinite()) throw ParseError(path, ln, "non-finite vertex coordinate");
      mesh.vertices.push_back(v);
      if (tok.size() == 7) colors.push_back(vec3(4));
      vertex_normal.push_back(-1);
    } else if (key == "vn") {
      if (tok.size() != 4) throw ParseError(path, ln, "expected 'vn x y z'");
      normals.push_back(vec3(1));
    } else if (key == "vt") {
      ++texcoords;
    } else if (key == "f") {
      if (tok.size() < 4) throw ParseError(path, ln, "a face needs at least 3 vertices, found " + std::to_string(tok.size() - 1));
      poly.clear();
      for (std::size_t k = 1; k < tok.size(); ++k) {
        internal::split_on(tok[k], '/', parts);
        if (parts.size() > 3) throw ParseError(path, ln, "expected v, v/vt, v//vn or v/vt/vn, got " + internal::quote(tok[k]));
        const auto v = obj_index(path, ln, parts[0], mesh.vertices.size(), "vertex");
        if (parts.size() >= 2 && !parts[1].empty()) obj_index(path, ln, parts[1], texcoords, "texture coordinate");
        if (parts.size() == 3 && !parts[2].empty()) vertex_normal[std::size_t(v)] = obj_index(path, ln, parts[2], normals.size(), "normal");
        poly.push_back(std::uint32_t(v));
      }
      for (std::size_t k = 1; k + 1 < poly.size(); ++k) mesh.triangles.push_back({poly[0], poly[k], poly[k + 1]});
    } else if (key == "o" || key == "g" || key == "s" || key == "usemtl" || key == "mtllib" || key == "l" || key == "p" ||
               key == "vp") {
      // groups, smoothing, materials, lines and points carry nothing a TriangleMesh holds
    } else {
      throw ParseError(path, ln, "unknown OBJ keyword " + internal::quote(key));
    }
  }
  if (colors.size() == mesh.vertices.size() && !colors.empty()) mesh.vertex_colors = std::move(colors);
  const bool all_normals = !mesh.vertices.empty() &&
                           std::all_of(vertex_normal.begin(), vertex_normal.end(), [](std::int64_t i) { return i >= 0; });
  if (all_normals) {
    mesh.vertex_normals.resize(mesh.vertices.size());
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) mesh.vertex_normals[v] = normals[std::size_t(vertex_normal[v])];
  }
  return mesh;
}

void write_obj(const std::filesystem::path& path, const TriangleMesh& mesh) {
  mesh.check_consistent();
  AtomicFile file(path);
  auto& os = file.stream();
  std::string s = "# written by rpk\n";
  const bool normals = mesh.has_vertex_normals(), colors = mesh.has_vertex_colors();
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    s += "v";
    for (int k = 0; k < 3; ++k) s += ' ', internal::append_number(s, mesh.vertices[v][k], 9);
    if (colors)
      for (int k = 0; k < 3; ++k) s += ' ', internal::append_number(s, mesh.vertex_colors[v][k], 9);
    s += '\n';
  }
  if (normals)
    for (const auto& n : mesh.vertex_normals) {
      s += "vn";
      for (int k = 0; k < 3; ++k) s += ' ', internal::append_number(s, n[k], 9);
      s += '\n';
    }
  for (const auto& t : mesh.triangles) {
    s += 'f';
    for (auto v : t) {
      s += ' ';
      internal::append_number(s, v + 1);
      if (normals) s += "//", internal::append_number(s, v + 1);
    }
    s += '\n';
    if (s.size() > (1u << 20)) {
      os.write(s.data(), std::streamsize(s.size()));
      s.clear();
    }
  }
  os.write(s.data(), std::streamsize(s.size()));
  file.commit();
}

TriangleMesh read_mesh(const std::filesystem::path& path) {
  const auto e = internal::lower_extension(path);
  TriangleMesh mesh;
  if (e == ".ply") mesh = read_ply_mesh(path);
  else if (e == ".stl") mesh = read_stl(path);
  else if (e == ".obj") mesh = read_obj(path);
  else throw InvalidArgument(path.string() + ": unknown mesh format '" + path.extension().string() + "', expected .ply, .stl or .obj");
  return mesh;
}

void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh, const WriteMeshSettings& settings) {
  const auto e = internal::lower_extension(path);
  if (e == ".ply") return write_ply_mesh(path, mesh, settings.encoding);
  if (e == ".stl") return write_stl(path, mesh, settings.encoding);
  if (e == ".obj") return write_obj(path, mesh);
  throw InvalidArgument(path.string() + ": unknown mesh format '" + path.extension().string() + "', expected .ply, .stl or .obj");
}

}  // namespace rpk::io
