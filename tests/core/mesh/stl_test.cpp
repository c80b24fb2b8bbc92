#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;

namespace {

// The message of the UserError that `f` throws (fails the test if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const UserError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no UserError thrown";
  return {};
}

void put_u32(std::string& s, std::size_t at, std::uint32_t v) { std::memcpy(s.data() + at, &v, 4); }
void put_f32(std::string& s, std::size_t at, float v) { std::memcpy(s.data() + at, &v, 4); }

}  // namespace

TEST(Stl, BinaryRoundTripWeldsSharedCorners) {
  const Mesh cube = test::unit_cube();
  const std::string bytes = write_stl_binary(cube);
  EXPECT_EQ(bytes.size(), 84u + 50u * 12u);
  const MeshReadResult r = read_stl(bytes, "cube.stl");
  EXPECT_EQ(r.mesh.num_faces(), 12u);
  EXPECT_EQ(r.mesh.num_vertices(), 8u);  // 36 corners welded to 8 vertices
  EXPECT_EQ(r.welded_vertices, 28u);
  EXPECT_NEAR(signed_volume(r.mesh), 1.0, 1e-12);
}

TEST(Stl, AsciiRoundTripIsExact) {
  Mesh m = test::tetrahedron();
  m.vertices[1] = {0.1, 1.0 / 3.0, -2.5e-7};
  const MeshReadResult r = read_stl(write_stl_ascii(m), "t.stl");
  ASSERT_EQ(r.mesh.num_faces(), 4u);
  ASSERT_EQ(r.mesh.num_vertices(), 4u);
  // Welding keeps the first-seen order; compare as sets of positions.
  for (const Vec3& v : m.vertices) {
    bool found = false;
    for (const Vec3& w : r.mesh.vertices) found = found || (v == w);
    EXPECT_TRUE(found) << v.x << " " << v.y << " " << v.z;
  }
}

TEST(Stl, BinaryHeaderStartingWithSolidIsStillBinary) {
  std::string bytes = write_stl_binary(test::unit_cube());
  std::memcpy(bytes.data(), "solid cube", 10);
  EXPECT_EQ(read_stl(bytes, "solidheader.stl").mesh.num_faces(), 12u);
}

TEST(Stl, WeldToleranceMergesNearbyCorners) {
  Mesh m = test::tetrahedron();
  std::string bytes = write_stl_binary(m);
  // Nudge one corner of the first facet by 1e-5.
  float x;
  std::memcpy(&x, bytes.data() + 84 + 12, 4);
  put_f32(bytes, 84 + 12, x + 1e-5f);
  StlReadOptions exact;
  exact.weld_tolerance = 0;
  EXPECT_EQ(read_stl(bytes, "t.stl", exact).mesh.num_vertices(), 5u);
  StlReadOptions loose;
  loose.weld_tolerance = 1e-4;
  EXPECT_EQ(read_stl(bytes, "t.stl", loose).mesh.num_vertices(), 4u);
}

TEST(StlBroken, TruncatedBinary) {
  std::string bytes = write_stl_binary(test::unit_cube());
  bytes.resize(bytes.size() - 30);
  const std::string e = error_of([&] { read_stl(bytes, "trunc.stl"); });
  EXPECT_NE(e.find("trunc.stl"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  EXPECT_NE(e.find("12 facets"), std::string::npos) << e;
}

TEST(StlBroken, WrongTriangleCountInHeader) {
  std::string bytes = write_stl_binary(test::unit_cube());
  put_u32(bytes, 80, 5);  // says 5, has 12
  const std::string e = error_of([&] { read_stl(bytes, "count.stl"); });
  EXPECT_NE(e.find("count.stl"), std::string::npos) << e;
  EXPECT_NE(e.find("disagrees"), std::string::npos) << e;
  put_u32(bytes, 80, 0xFFFFFFFFu);  // absurd: must not allocate 200 GB
  const std::string e2 = error_of([&] { read_stl(bytes, "count.stl"); });
  EXPECT_NE(e2.find("truncated"), std::string::npos) << e2;
}

TEST(StlBroken, NanCoordinateBinary) {
  std::string bytes = write_stl_binary(test::unit_cube());
  put_f32(bytes, 84 + 50 * 3 + 12 + 4, std::numeric_limits<float>::quiet_NaN());
  const std::string e = error_of([&] { read_stl(bytes, "nan.stl"); });
  EXPECT_NE(e.find("nan.stl"), std::string::npos) << e;
  EXPECT_NE(e.find("facet 3"), std::string::npos) << e;
  EXPECT_NE(e.find("NaN"), std::string::npos) << e;
}

TEST(StlBroken, NanAndInfCoordinateAscii) {
  std::string text = write_stl_ascii(test::tetrahedron());
  const std::size_t at = text.find("vertex ", text.find("vertex ") + 1);
  std::string nan = text;
  nan.replace(at + 7, 1, "nan");
  const std::string e = error_of([&] { read_stl(nan, "nan.stl"); });
  EXPECT_NE(e.find("nan.stl:5"), std::string::npos) << e;
  EXPECT_NE(e.find("not a finite number"), std::string::npos) << e;
  std::string inf = text;
  inf.replace(at + 7, 1, "1e999");
  const std::string e2 = error_of([&] { read_stl(inf, "inf.stl"); });
  EXPECT_NE(e2.find("out of range"), std::string::npos) << e2;
}

TEST(StlBroken, AsciiStructureErrorsNameTheLine) {
  const std::string e = error_of([&] {
    read_stl("solid x\nfacet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0 0\nendloop\nendfacet\nendsolid x\n",
             "short.stl");
  });
  EXPECT_NE(e.find("short.stl:6"), std::string::npos) << e;
  EXPECT_NE(e.find("exactly 3 vertices"), std::string::npos) << e;
  const std::string e2 = error_of([&] {
    read_stl("solid x\nfacet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0 0\n vertex 0 1 0\n endloop\nendfacet\n",
             "noend.stl");
  });
  EXPECT_NE(e2.find("endsolid"), std::string::npos) << e2;
}

TEST(StlBroken, EmptyAndGarbage) {
  EXPECT_NE(error_of([] { read_stl("", "empty.stl"); }).find("empty file"), std::string::npos);
  std::string garbage(1000, '\0');
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = char((i * 7919 + 13) % 251);
  const std::string e = error_of([&] { read_stl(garbage, "garbage.stl"); });
  EXPECT_NE(e.find("garbage.stl"), std::string::npos) << e;
  EXPECT_NE(error_of([] { read_stl("solid x\nendsolid x\n", "faceless.stl"); }).find("no facets"), std::string::npos);
}
