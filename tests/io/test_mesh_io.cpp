// Mesh files (PLY, STL ascii / binary, OBJ): round trips of an indexed cube, vertex merging, the
// "solid" binary STL trap, OBJ index forms, broken files.
#include <gtest/gtest.h>

#include <cstring>

#include "io/test_cloud_helpers.hpp"
#include "rpk/io/mesh_io.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;
using rpk::test::error_message;
using rpk::test::write_bytes;

namespace {
bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

TriangleMesh unit_cube() {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1));
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    m.triangles.push_back({std::uint32_t(f[0]), std::uint32_t(f[1]), std::uint32_t(f[2])});
    m.triangles.push_back({std::uint32_t(f[0]), std::uint32_t(f[2]), std::uint32_t(f[3])});
  }
  return m;
}
}  // namespace

TEST(MeshIo, RoundTripEveryFormat) {
  const auto dir = test::scratch_dir("mesh_round_trip");
  TriangleMesh cube = unit_cube();
  compute_vertex_normals(cube);
  for (const char* name : {"a.ply", "b.stl", "c.obj"}) {
    for (auto enc : {io::Encoding::ascii, io::Encoding::binary_little_endian}) {
      io::WriteMeshSettings s;
      s.encoding = enc;
      io::write_mesh(dir / name, cube, s);
      const TriangleMesh back = io::read_mesh(dir / name);
      if (std::string(name) == "b.stl") {
        // STL stores corners; merging restores the 8 shared vertices (numbered by first use).
        EXPECT_EQ(back.vertices.size(), 8u);
        ASSERT_EQ(back.triangles.size(), cube.triangles.size());
        for (std::size_t t = 0; t < cube.triangles.size(); ++t)
          for (std::size_t c = 0; c < 3; ++c)
            EXPECT_EQ(back.vertices[back.triangles[t][c]], cube.vertices[cube.triangles[t][c]]);
      } else {
        EXPECT_EQ(back.vertices, cube.vertices) << name;
        EXPECT_EQ(back.triangles, cube.triangles) << name;
      }
      EXPECT_NEAR(surface_area(back), 6.0, 1e-6) << name;
      if (std::string(name) != "b.stl") test::expect_vec3_eq(back.vertex_normals, cube.vertex_normals, 0.0f, name);
    }
  }
  EXPECT_TRUE(io::is_binary_stl(dir / "b.stl"));  // the last write was binary
}

TEST(MeshIo, BinaryStlStartingWithSolidIsReadAsBinary) {
  const auto dir = test::scratch_dir("mesh_stl_solid");
  io::write_stl(dir / "m.stl", unit_cube(), io::Encoding::binary_little_endian);
  std::string bytes;
  {
    std::ifstream in(dir / "m.stl", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::memcpy(bytes.data(), "solid cube exported by a CAD tool", 33);
  write_bytes(dir / "solid.stl", bytes);
  EXPECT_TRUE(io::is_binary_stl(dir / "solid.stl"));
  const TriangleMesh m = io::read_stl(dir / "solid.stl");
  EXPECT_EQ(m.vertices.size(), 8u);  // 36 corners merged into 8 shared vertices
  EXPECT_EQ(m.triangles.size(), 12u);
  // triangle count that does not match the size
  std::string lie = bytes;  // still starts with "solid": must be recognised as binary anyway
  const std::uint32_t n = 13;
  std::memcpy(&lie[80], &n, 4);
  write_bytes(dir / "lie.stl", lie);
  const std::string msg = error_message([&] { io::read_stl(dir / "lie.stl"); });
  EXPECT_TRUE(contains(msg, "lie.stl: STL triangle count mismatch: the header (byte offset 80) declares 13 triangles")) << msg;
  write_bytes(dir / "cut.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n");
  EXPECT_TRUE(contains(error_message([&] { io::read_stl(dir / "cut.stl"); }), "without 'endsolid'"));
  write_bytes(dir / "word.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 zero 0\n");
  EXPECT_TRUE(contains(error_message([&] { io::read_stl(dir / "word.stl"); }), "line 4: expected a number, got 'zero'"));
}

TEST(MeshIo, ObjIndexFormsNegativeIndicesAndPolygons) {
  const auto dir = test::scratch_dir("mesh_obj");
  write_bytes(dir / "a.obj",
              "# quad and triangle\nmtllib x.mtl\no thing\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 1\nvn 0 0 1\n"
              "usemtl m\ns off\nf 1/1/1 2/2/1 3/1/1 4/2/1\nf -4//1 -2//1 -1//1\nf 1/2 2/1 4\n");
  const TriangleMesh m = io::read_obj(dir / "a.obj");
  ASSERT_EQ(m.triangles.size(), 4u);
  EXPECT_EQ(m.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(m.triangles[2], (std::array<std::uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(m.triangles[3], (std::array<std::uint32_t, 3>{0, 1, 3}));
  ASSERT_TRUE(m.has_vertex_normals());
  EXPECT_EQ(m.vertex_normals[2], Vector3f(0, 0, 1));
  write_bytes(dir / "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  const std::string msg = error_message([&] { io::read_obj(dir / "range.obj"); });
  EXPECT_TRUE(contains(msg, "range.obj: line 4: vertex index 4 out of range (only 3 defined so far)")) << msg;
  write_bytes(dir / "neg.obj", "v 0 0 0\nf -2 -1 -1\n");
  EXPECT_TRUE(contains(error_message([&] { io::read_obj(dir / "neg.obj"); }), "line 2: vertex index -2 out of range"));
  write_bytes(dir / "kw.obj", "v 0 0 0\ncurv 1 2\n");
  EXPECT_TRUE(contains(error_message([&] { io::read_obj(dir / "kw.obj"); }), "line 2: unknown OBJ keyword"));
  EXPECT_THROW(io::read_mesh(dir / "missing.obj"), IoError);
  EXPECT_THROW(io::read_mesh(dir / "a.off"), InvalidArgument);
}

TEST(MeshIo, ReadsPclCubePly) {
  RPK_REQUIRE_SHARED_DATA(path, "pcl_test_data/cube.ply");
  const TriangleMesh m = io::read_mesh(path);
  EXPECT_EQ(m.vertices.size(), 24u);
  EXPECT_EQ(m.triangles.size(), 12u);  // VCGLIB cube; counts confirmed with Open3D
}
