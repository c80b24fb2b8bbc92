// PLY reading and writing: round trips, every scalar type in both byte orders, extra
// properties and elements, polygons, and a corpus of broken files built here.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "tests/support/test_support.hpp"

namespace coverit {
namespace {

// Binary data builder: appends values in the chosen byte order.
struct Bytes {
  bool big = false;
  std::string s;

  void raw(std::uint64_t bits, int n) {
    for (int k = 0; k < n; ++k) {
      const int shift = 8 * (big ? n - 1 - k : k);
      s.push_back(static_cast<char>((bits >> shift) & 0xff));
    }
  }
  Bytes& i8(std::int8_t v) { raw(static_cast<std::uint8_t>(v), 1); return *this; }
  Bytes& u8(std::uint8_t v) { raw(v, 1); return *this; }
  Bytes& i16(std::int16_t v) { raw(static_cast<std::uint16_t>(v), 2); return *this; }
  Bytes& u16(std::uint16_t v) { raw(v, 2); return *this; }
  Bytes& i32(std::int32_t v) { raw(static_cast<std::uint32_t>(v), 4); return *this; }
  Bytes& u32(std::uint32_t v) { raw(v, 4); return *this; }
  Bytes& f32(float v) { raw(std::bit_cast<std::uint32_t>(v), 4); return *this; }
  Bytes& f64(double v) { raw(std::bit_cast<std::uint64_t>(v), 8); return *this; }
};

// Expects read_ply to throw a UserError whose message names the file and contains `word`.
void expect_refused(const std::string& bytes, const std::string& word, const std::string& name = "broken.ply") {
  try {
    const MeshReadResult r = read_ply(bytes, name);
    ADD_FAILURE() << "accepted, " << r.mesh.num_faces() << " faces; expected an error with '" << word << "'";
  } catch (const UserError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(name), std::string::npos) << what;
    EXPECT_NE(what.find(word), std::string::npos) << "'" << word << "' not in: " << what;
  }
}

const std::string kCubeHeader =
    "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 12\nproperty list uchar int vertex_indices\nend_header\n";

Mesh awkward_mesh() {
  Mesh m;
  m.vertices = {{0.1, -0.2, 1e-300}, {123456.789, 3.141592653589793, -0.0}, {1.0 / 3.0, 2.0 / 3.0, -1e300},
                {5e-324, 1.7976931348623157e308, 42}};
  m.faces = {{0, 1, 2}, {0, 2, 3}, {1, 3, 2}};
  return m;
}

TEST(PlyWrite, AsciiRoundTripIsExact) {
  for (const Mesh& m : {test::unit_cube(), test::tetrahedron(), awkward_mesh()}) {
    const std::string text = write_ply_ascii(m);
    ASSERT_EQ(text.rfind("ply\nformat ascii 1.0\n", 0), 0u);
    const MeshReadResult r = read_ply(text, "round.ply");
    EXPECT_EQ(r.mesh, m);
    EXPECT_TRUE(r.warnings.empty());
    EXPECT_FALSE(r.declared_unit.has_value());
    // Bit for bit, including the sign of zero.
    for (std::size_t i = 0; i < m.num_vertices(); ++i)
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(std::bit_cast<std::uint64_t>(r.mesh.vertices[i][k]), std::bit_cast<std::uint64_t>(m.vertices[i][k]));
  }
}

TEST(PlyWrite, BinaryRoundTripWithinFloat32) {
  Mesh m = test::unit_cube();
  m.vertices[3] = {0.1, -123.456, 1e-3};
  const std::string bin = write_ply_binary(m);
  ASSERT_EQ(bin.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  const MeshReadResult r = read_ply(bin, "round.ply");
  EXPECT_EQ(r.mesh.faces, m.faces);
  ASSERT_EQ(r.mesh.num_vertices(), m.num_vertices());
  for (std::size_t i = 0; i < m.num_vertices(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r.mesh.vertices[i][k], static_cast<double>(static_cast<float>(m.vertices[i][k])));
  EXPECT_TRUE(r.warnings.empty());
}

TEST(PlyWrite, BinaryLayoutIsPackedLittleEndian) {
  const Mesh m = test::tetrahedron();
  const std::string bin = write_ply_binary(m);
  const std::size_t data = bin.find("end_header\n") + std::strlen("end_header\n");
  ASSERT_NE(bin.find("property float x\n"), std::string::npos);
  ASSERT_NE(bin.find("property list uchar int vertex_indices\n"), std::string::npos);
  ASSERT_EQ(bin.size(), data + 4 * 12 + 4 * 13);
  // Vertex 1 is (1,0,0): float 1.0 = 00 00 80 3f little-endian.
  EXPECT_EQ(bin.substr(data + 12, 4), std::string("\x00\x00\x80\x3f", 4));
  // Face 1 is (0,1,3): count byte 3, then three int32 little-endian.
  const std::size_t f1 = data + 4 * 12 + 13;
  EXPECT_EQ(bin.substr(f1, 13), std::string("\x03\x00\x00\x00\x00\x01\x00\x00\x00\x03\x00\x00\x00", 13));
}

TEST(PlyWrite, EmptyMeshHeaderOnly) {
  const std::string text = write_ply_ascii(Mesh{});
  EXPECT_NE(text.find("element vertex 0\n"), std::string::npos);
  EXPECT_NE(text.find("element face 0\n"), std::string::npos);
  // Reading it back refuses: a mesh file without faces is not a mesh.
  expect_refused(text, "no faces", "empty.ply");
}

TEST(PlyRead, AsciiCubeWithCommentsAndCrLf) {
  std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nobj_info some info\r\nelement vertex 4\r\n"
      "property float x\r\nproperty float y\r\nproperty float z\r\nelement face 4\r\n"
      "property list uchar int vertex_indices\r\nend_header\r\n"
      "0 0 0\r\n1 0 0\r\n0 1 0\r\n0 0 +1\r\n3 0 2 1\r\n3 0 1 3\r\n3 1 2 3\r\n3 0 3 2\r\n";
  const MeshReadResult r = read_ply(text, "tet.ply");
  EXPECT_EQ(r.mesh, test::tetrahedron());
  EXPECT_TRUE(r.warnings.empty());
}

TEST(PlyRead, EveryScalarTypeAsCoordinateInBothByteOrders) {
  struct Case {
    const char* names[2];
    void (*put)(Bytes&, double);
    double value;
  };
  const Case cases[] = {
      {{"char", "int8"}, [](Bytes& b, double v) { b.i8(static_cast<std::int8_t>(v)); }, -100},
      {{"uchar", "uint8"}, [](Bytes& b, double v) { b.u8(static_cast<std::uint8_t>(v)); }, 250},
      {{"short", "int16"}, [](Bytes& b, double v) { b.i16(static_cast<std::int16_t>(v)); }, -30000},
      {{"ushort", "uint16"}, [](Bytes& b, double v) { b.u16(static_cast<std::uint16_t>(v)); }, 60000},
      {{"int", "int32"}, [](Bytes& b, double v) { b.i32(static_cast<std::int32_t>(v)); }, -2000000000},
      {{"uint", "uint32"}, [](Bytes& b, double v) { b.u32(static_cast<std::uint32_t>(v)); }, 4000000000.0},
      {{"float", "float32"}, [](Bytes& b, double v) { b.f32(static_cast<float>(v)); }, -1.5},
      {{"double", "float64"}, [](Bytes& b, double v) { b.f64(v); }, 0.1},
  };
  for (const Case& c : cases) {
    for (const char* type : c.names) {
      for (const bool big : {false, true}) {
        for (const bool ascii : {false, true}) {
          SCOPED_TRACE(std::string(type) + (ascii ? " ascii" : big ? " big-endian" : " little-endian"));
          std::string h = std::string("ply\nformat ") + (ascii ? "ascii" : big ? "binary_big_endian" : "binary_little_endian") +
                          " 1.0\nelement vertex 3\nproperty " + type + " x\nproperty " + type +
                          " y\nproperty float z\nelement face 1\nproperty list " + type + " " + type +
                          " vertex_indices\nend_header\n";
          if (ascii) {
            char buf[64];
            std::snprintf(buf, sizeof buf, "%.17g", c.value);
            h += std::string(buf) + " 1 0\n2 " + buf + " 0\n0 0 7\n3 0 1 2\n";
          } else {
            Bytes b{big, {}};
            c.put(b, c.value); c.put(b, 1); b.f32(0);
            c.put(b, 2); c.put(b, c.value); b.f32(0);
            c.put(b, 0); c.put(b, 0); b.f32(7);
            c.put(b, 3); c.put(b, 0); c.put(b, 1); c.put(b, 2);
            h += b.s;
          }
          const MeshReadResult r = read_ply(h, "types.ply");
          ASSERT_EQ(r.mesh.num_vertices(), 3u);
          EXPECT_EQ(r.mesh.vertices[0], (Vec3{c.value, 1, 0}));
          EXPECT_EQ(r.mesh.vertices[1], (Vec3{2, c.value, 0}));
          EXPECT_EQ(r.mesh.vertices[2], (Vec3{0, 0, 7}));
          ASSERT_EQ(r.mesh.num_faces(), 1u);
          EXPECT_EQ(r.mesh.faces[0], (Triangle{0, 1, 2}));
        }
      }
    }
  }
}

TEST(PlyRead, BigEndianWithExtraPropertiesAndElements) {
  // vertex: double x, float y, short z, plus normals (float) and colours (uchar);
  // face: uint count, uint indices, then a uchar flag; plus an 'edge' element and a
  // 'material' element holding lists, before and after the mesh elements.
  std::string h =
      "ply\nformat binary_big_endian 1.0\n"
      "element material 2\nproperty list uchar float weights\nproperty uchar id\n"
      "element vertex 4\nproperty double x\nproperty float y\nproperty short z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "element face 4\nproperty list uint uint vertex_indices\nproperty uchar flag\n"
      "element edge 2\nproperty int vertex1\nproperty int vertex2\nproperty list ushort short extra\n"
      "end_header\n";
  Bytes b{true, {}};
  b.u8(2).f32(0.5f).f32(0.25f).u8(7);  // material 0
  b.u8(0).u8(8);                       // material 1: empty list
  const Mesh tet = test::tetrahedron();
  for (const Vec3& v : tet.vertices) {
    b.f64(v.x).f32(static_cast<float>(v.y)).i16(static_cast<std::int16_t>(v.z));
    b.f32(0.1f).f32(0.2f).f32(0.3f).u8(255).u8(128).u8(0);
  }
  for (const Triangle& t : tet.faces) {
    b.u32(3);
    for (VertexIndex i : t) b.u32(i);
    b.u8(1);
  }
  b.i32(0).i32(1).u16(3).i16(-1).i16(-2).i16(-3);
  b.i32(1).i32(2).u16(0);
  const MeshReadResult r = read_ply(h + b.s, "big.ply");
  EXPECT_EQ(r.mesh, tet);
  EXPECT_TRUE(r.warnings.empty());
}

TEST(PlyRead, AsciiWithExtraPropertiesAndVertexIndexName) {
  const std::string text =
      "ply\nformat ascii 1.0\n"
      "element vertex 4\nproperty float nx\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
      "element face 4\nproperty uchar flags\nproperty list uint8 int32 vertex_index\nproperty list uchar float texcoord\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
      "end_header\n"
      "nan 0 0 0 255 0 0 255\n0.5 1 0 0 0 255 0 255\n-1 0 1 0 0 0 255 255\n1e9 0 0 1 1 2 3 4\n"
      "0 3 0 2 1 6 0 0 1 0 0 1\n1 3 0 1 3 0\n2 3 1 2 3 2 0.5 0.5\n3 3 0 3 2 0\n"
      "0 1\n";
  const MeshReadResult r = read_ply(text, "extra.ply");
  // The NaN is a normal, which is skipped: only coordinates must be finite.
  EXPECT_EQ(r.mesh, test::tetrahedron());
}

TEST(PlyRead, PolygonsAreTriangulatedAsFansWithAWarning) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 3\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n-1 1 0\n-1 0 0\n"
      "4 0 1 2 3\n3 0 3 4\n5 0 1 2 3 4\n";
  const MeshReadResult r = read_ply(text, "quads.ply");
  const std::vector<Triangle> expected = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 1, 2}, {0, 2, 3}, {0, 3, 4}};
  EXPECT_EQ(r.mesh.faces, expected);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("2 polygons"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("triangulated"), std::string::npos) << r.warnings[0];
}

TEST(PlyRead, TrailingDataIsIgnoredWithAWarning) {
  const std::string bin = write_ply_binary(test::tetrahedron()) + "junk";
  const MeshReadResult r = read_ply(bin, "trailing.ply");
  EXPECT_EQ(r.mesh.faces, test::tetrahedron().faces);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("4 bytes"), std::string::npos) << r.warnings[0];
}

TEST(PlyRead, ElementWithoutPropertiesTakesNoData) {
  // A huge count on an element without properties stores nothing and reads nothing.
  std::string text = write_ply_ascii(test::tetrahedron());
  text.insert(text.find("end_header"), "element nothing 18000000000000000000\n");
  EXPECT_EQ(read_ply(text, "noprops.ply").mesh, test::tetrahedron());
}

// ---- broken inputs ---------------------------------------------------------------------

TEST(PlyBroken, EmptyFile) { expect_refused("", "magic"); }

TEST(PlyBroken, GarbageBytes) {
  std::string garbage;
  std::mt19937 rng(7);
  for (int i = 0; i < 4096; ++i) garbage.push_back(static_cast<char>(rng() & 0xff));
  expect_refused(garbage, "magic");
  expect_refused("plyx\nformat ascii 1.0\n", "magic");
  expect_refused("solid cube\nfacet normal 0 0 1\n", "magic");
}

TEST(PlyBroken, BadHeader) {
  expect_refused("ply\nformat foo 1.0\nend_header\n", "unknown format");
  expect_refused("ply\nformat ascii 2.0\nend_header\n", "version");
  expect_refused("ply\nelement vertex 3\nend_header\n", "format");
  expect_refused("ply\nformat ascii 1.0\nelement vertex 3\nproperty flot x\nend_header\n", "unknown type 'flot'");
  expect_refused("ply\nformat ascii 1.0\nelement vertex 3\nproperty list uchar integer vertex_indices\nend_header\n",
                 "unknown type 'integer'");
  expect_refused("ply\nformat ascii 1.0\nproperty float x\nend_header\n", "before any element");
  expect_refused("ply\nformat ascii 1.0\nelement vertex 3\nbanana\nend_header\n", "unknown header line");
  expect_refused("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                 "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0\n0 0\n0 0\n3 0 1 2\n",
                 "'z'");
  expect_refused("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                 "element face 1\nproperty int vertex_indices\nend_header\n0 0 0\n0\n",
                 "vertex_indices");
}

TEST(PlyBroken, HeaderErrorsNameTheLine) {
  try {
    read_ply("ply\nformat ascii 1.0\ncomment fine\nelement vertex 3\nproperty flot x\nend_header\n", "line.ply");
    FAIL() << "accepted";
  } catch (const UserError& e) {
    EXPECT_EQ(e.file(), "line.ply");
    EXPECT_EQ(e.line(), 5u);
    EXPECT_NE(std::string(e.what()).find("line.ply:5:"), std::string::npos) << e.what();
  }
}

TEST(PlyBroken, MissingEndHeader) {
  expect_refused("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", "end_header");
  expect_refused("ply\nformat binary_little_endian 1.0\n", "end_header");
}

TEST(PlyBroken, TruncatedAscii) {
  std::string text = write_ply_ascii(test::unit_cube());
  // Cut after the 7th face line (faces 0..6 complete).
  std::size_t pos = text.find("end_header\n");
  for (int lines = 0; lines < 1 + 8 + 7; ++lines) pos = text.find('\n', pos) + 1;
  expect_refused(text.substr(0, pos), "truncated: expected 12 faces, file ends in face 7");
  // Cut in the middle of the vertices.
  pos = text.find("end_header\n");
  for (int lines = 0; lines < 1 + 3; ++lines) pos = text.find('\n', pos) + 1;
  expect_refused(text.substr(0, pos + 2), "truncated");
  // Cut inside a face line: fewer values than the header declares.
  expect_refused(kCubeHeader + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n3 0 2", "truncated");
}

TEST(PlyBroken, TruncatedBinary) {
  const std::string bin = write_ply_binary(test::unit_cube());
  const std::size_t data = bin.find("end_header\n") + std::strlen("end_header\n");
  expect_refused(bin.substr(0, data + 5 * 12 + 2), "truncated: expected 8 vertices, file ends in vertex 5");
  expect_refused(bin.substr(0, data + 8 * 12 + 7 * 13 + 5), "truncated");
  expect_refused(bin.substr(0, data + 8 * 12 + 7 * 13 + 5), "12 faces");
  expect_refused(bin.substr(0, data + 8 * 12 + 7 * 13 + 5), "byte offset");
  expect_refused(bin.substr(0, data), "truncated");
}

TEST(PlyBroken, EveryPrefixOfABinaryFileIsRefused) {
  const std::string bin = write_ply_binary(test::tetrahedron());
  for (std::size_t n = 0; n < bin.size(); ++n) {
    SCOPED_TRACE(n);
    EXPECT_THROW(read_ply(bin.substr(0, n), "prefix.ply"), UserError);
  }
}

TEST(PlyBroken, EveryPrefixOfAnAsciiFileIsRefusedOrComplete) {
  const std::string text = write_ply_ascii(test::tetrahedron());
  const std::string last = "3 0 3 2\n";
  for (std::size_t n = 0; n < text.size(); ++n) {
    SCOPED_TRACE(n);
    if (n >= text.size() - 1) {
      // Only the final newline missing: the file is complete.
      EXPECT_EQ(read_ply(text.substr(0, n), "prefix.ply").mesh, test::tetrahedron());
    } else {
      EXPECT_THROW(read_ply(text.substr(0, n), "prefix.ply"), UserError);
    }
  }
}

TEST(PlyBroken, NanAndInfCoordinates) {
  std::string text = kCubeHeader + "0 0 0\n1 0 0\n1 nan 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n";
  for (int f = 0; f < 12; ++f) text += "3 0 1 2\n";
  expect_refused(text, "NaN");
  try {
    read_ply(text, "nan.ply");
  } catch (const UserError& e) {
    EXPECT_EQ(e.line(), 12u);  // the third vertex line
    EXPECT_NE(std::string(e.what()).find("vertex 2"), std::string::npos) << e.what();
  }
  std::string inf = text;
  inf.replace(inf.find("nan"), 3, "-inf");
  expect_refused(inf, "infinite");
  std::string huge = text;
  huge.replace(huge.find("nan"), 3, "1e999");
  expect_refused(huge, "bad number");

  // Binary: a float NaN in z of vertex 1.
  std::string bin = write_ply_binary(test::tetrahedron());
  const std::size_t data = bin.find("end_header\n") + std::strlen("end_header\n");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&bin[data + 12 + 8], &nan, 4);
  expect_refused(bin, "NaN");
  const float inf32 = std::numeric_limits<float>::infinity();
  std::memcpy(&bin[data + 12 + 8], &inf32, 4);
  expect_refused(bin, "infinite");
  expect_refused(bin, "byte offset " + std::to_string(data + 12));
}

TEST(PlyBroken, FaceIndexOutOfRange) {
  std::string text = write_ply_ascii(test::tetrahedron());
  text.replace(text.find("3 1 2 3\n"), 8, "3 1 2 4\n");
  expect_refused(text, "vertex index 4 out of range (4 vertices)");
  std::string negative = write_ply_ascii(test::tetrahedron());
  negative.replace(negative.find("3 1 2 3\n"), 8, "3 1 -2 3\n");
  expect_refused(negative, "out of range");
  std::string fractional = write_ply_ascii(test::tetrahedron());
  fractional.replace(fractional.find("3 1 2 3\n"), 8, "3 1 2.5 3\n");
  expect_refused(fractional, "out of range");

  // Binary: index int32 -1 in face 2.
  std::string bin = write_ply_binary(test::tetrahedron());
  const std::size_t data = bin.find("end_header\n") + std::strlen("end_header\n");
  const std::size_t face2 = data + 4 * 12 + 2 * 13;
  std::memset(&bin[face2 + 5], 0xff, 4);
  expect_refused(bin, "face 2: vertex index -1 out of range");
  expect_refused(bin, "byte offset " + std::to_string(face2));
}

TEST(PlyBroken, FaceWithFewerThanThreeVertices) {
  std::string text = write_ply_ascii(test::tetrahedron());
  text.replace(text.find("3 1 2 3\n"), 8, "2 1 2\n");
  expect_refused(text, "face 2 has 2 vertices (at least 3 needed)");
  std::string zero = write_ply_ascii(test::tetrahedron());
  zero.replace(zero.find("3 1 2 3\n"), 8, "0\n");
  expect_refused(zero, "at least 3");
}

TEST(PlyBroken, ValuesThatDoNotMatchTheHeader) {
  std::string extra = write_ply_ascii(test::tetrahedron());
  extra.replace(extra.find("3 1 2 3\n"), 8, "3 1 2 3 0\n");
  expect_refused(extra, "more values");
  std::string fewer = write_ply_ascii(test::tetrahedron());
  fewer.replace(fewer.find("\n1 0 0\n"), 7, "\n1 0\n");
  expect_refused(fewer, "fewer values");
  std::string word = write_ply_ascii(test::tetrahedron());
  word.replace(word.find("\n1 0 0\n"), 7, "\n1 zero 0\n");
  expect_refused(word, "bad number 'zero'");
  std::string count = write_ply_ascii(test::tetrahedron());
  count.replace(count.find("3 1 2 3\n"), 8, "-3 1 2 3\n");
  expect_refused(count, "bad list count");
}

TEST(PlyBroken, NegativeAndAbsurdCounts) {
  expect_refused("ply\nformat ascii 1.0\nelement vertex -3\nproperty float x\nend_header\n", "negative count");
  expect_refused("ply\nformat ascii 1.0\nelement vertex 99999999999999999999999\nproperty float x\nend_header\n",
                 "absurd count");
  expect_refused("ply\nformat ascii 1.0\nelement vertex 3x\nproperty float x\nend_header\n", "bad count");
  expect_refused("ply\nformat binary_little_endian 1.0\nelement vertex 5000000000\nproperty float x\n"
                 "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                 "end_header\n",
                 "absurd vertex count");
}

TEST(PlyBroken, HugeCountsWithATinyFileAreRefusedBeforeAllocating) {
  const std::string header_tail =
      "property float x\nproperty float y\nproperty float z\nelement face 1000000000\n"
      "property list uchar int vertex_indices\nend_header\n";
  // A billion faces would need at least 13 GB; the file has a few bytes.
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n" + header_tail;
  bin += std::string(36, '\0') + std::string("\x03\x00\x00\x00\x00\x01\x00\x00\x00\x02\x00\x00\x00", 13);
  expect_refused(bin, "truncated: expected 1000000000 faces");
  std::string text = "ply\nformat ascii 1.0\nelement vertex 3\n" + header_tail + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  expect_refused(text, "truncated: expected 1000000000 faces");
  // Four billion vertices in a tiny file.
  expect_refused("ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n" + header_tail + "abc",
                 "truncated: expected 4000000000 vertices");
  // A list count of 4 billion indices in a tiny file.
  std::string list = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                     "property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n";
  list += std::string(36, '\0') + std::string("\xff\xff\xff\xff\x00\x00\x00\x00\x01\x00\x00\x00\x02\x00\x00\x00", 16);
  expect_refused(list, "list of 4294967295 items");
  // And in an element that is only skipped.
  std::string skipped = "ply\nformat binary_little_endian 1.0\nelement junk 1\nproperty list uint double stuff\n"
                        "element vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
                        "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  skipped += std::string("\xff\xff\xff\x7f", 4) + std::string(13, '\0');
  expect_refused(skipped, "truncated");
}

TEST(PlyBroken, NoFaces) {
  expect_refused("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                 "end_header\n0 0 0\n",
                 "no faces");
  expect_refused("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                 "element face 0\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n",
                 "no faces");
  expect_refused("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n3 0 1 2\n",
                 "no 'vertex' element");
}

TEST(PlyBroken, RandomCorruptionNeverCrashes) {
  // Flipped bytes anywhere (header or data): either a mesh or a UserError, never
  // anything else (the sanitizer build checks memory on top).
  const std::string files[] = {write_ply_binary(test::unit_cube()), write_ply_ascii(test::unit_cube())};
  std::mt19937 rng(12345);
  int refused = 0;
  int accepted = 0;
  for (const std::string& original : files) {
    for (int iteration = 0; iteration < 1500; ++iteration) {
      std::string s = original;
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < flips; ++k) s[rng() % s.size()] = static_cast<char>(rng() & 0xff);
      try {
        const MeshReadResult r = read_ply(s, "fuzz.ply");
        for (const Triangle& t : r.mesh.faces)
          for (VertexIndex i : t) ASSERT_LT(i, r.mesh.num_vertices());
        for (const Vec3& v : r.mesh.vertices) ASSERT_TRUE(is_finite(v));
        ++accepted;
      } catch (const UserError& e) {
        ASSERT_NE(std::string(e.what()).find("fuzz.ply"), std::string::npos);
        ++refused;
      }
    }
  }
  EXPECT_GT(refused, 0);
  EXPECT_GT(accepted, 0);
}

}  // namespace
}  // namespace coverit
