#include <gtest/gtest.h>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;

namespace {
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
}  // namespace

TEST(Obj, RoundTripIsExact) {
  Mesh m = test::unit_cube();
  m.vertices[3] = {1.0 / 3.0, 2e-9, -1e12};
  const MeshReadResult r = read_obj(write_obj(m), "cube.obj");
  EXPECT_EQ(r.mesh, m);
  EXPECT_TRUE(r.warnings.empty());
}

TEST(Obj, PolygonsTriangulatedGroupsIgnoredWithWarning) {
  const char* text =
      "# quad and pentagon\n"
      "mtllib x.mtl\no thing\ng part1\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0 \r\n"
      "vt 0 0\nvn 0 0 1\nusemtl red\ns off\n"
      "f 1/1/1 2/1/1 3/1/1 4/1/1\ng part2\nf 1//1 4//1 5//1\n";
  const MeshReadResult r = read_obj(text, "quad.obj");
  EXPECT_EQ(r.mesh.num_vertices(), 5u);
  ASSERT_EQ(r.mesh.num_faces(), 3u);
  EXPECT_EQ(r.mesh.faces[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(r.mesh.faces[1], (Triangle{0, 2, 3}));
  ASSERT_EQ(r.warnings.size(), 2u);
  EXPECT_NE(r.warnings[0].find("1 polygons"), std::string::npos);
  EXPECT_NE(r.warnings[1].find("3 groups"), std::string::npos);
}

TEST(Obj, NegativeAndForwardIndices) {
  const MeshReadResult r = read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nf 1 2 4\nv 0 0 1\n", "rel.obj");
  ASSERT_EQ(r.mesh.num_faces(), 2u);
  EXPECT_EQ(r.mesh.faces[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(r.mesh.faces[1], (Triangle{0, 1, 3}));
}

TEST(Obj, HomogeneousCoordinateDivides) {
  const MeshReadResult r = read_obj("v 2 4 6 2\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "w.obj");
  EXPECT_EQ(r.mesh.vertices[0], (Vec3{1, 2, 3}));
}

TEST(ObjBroken, IndexZero) {
  const std::string e = error_of([] { read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "zero.obj"); });
  EXPECT_NE(e.find("zero.obj:4"), std::string::npos) << e;
  EXPECT_NE(e.find("index 0"), std::string::npos) << e;
}

TEST(ObjBroken, IndexOutOfRange) {
  const std::string e = error_of([] { read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "range.obj"); });
  EXPECT_NE(e.find("range.obj:4"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  const std::string e2 = error_of([] { read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", "neg.obj"); });
  EXPECT_NE(e2.find("neg.obj:4"), std::string::npos) << e2;
}

TEST(ObjBroken, NanCoordinate) {
  const std::string e = error_of([] { read_obj("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "nan.obj"); });
  EXPECT_NE(e.find("nan.obj:2"), std::string::npos) << e;
  EXPECT_NE(e.find("vertex x"), std::string::npos) << e;
}

TEST(ObjBroken, ShortFacesMissingCoordinatesAndJunk) {
  EXPECT_NE(error_of([] { read_obj("v 0 0 0\nv 1 0 0\nf 1 2\n", "two.obj"); }).find("needs at least 3"),
            std::string::npos);
  EXPECT_NE(error_of([] { read_obj("v 0 0\n", "vy.obj"); }).find("vertex z"), std::string::npos);
  EXPECT_NE(error_of([] { read_obj("v 0 0 0\n", "noface.obj"); }).find("no faces"), std::string::npos);
  EXPECT_NE(error_of([] { read_obj("", "empty.obj"); }).find("empty"), std::string::npos);
  EXPECT_NE(error_of([] { read_obj("\x01\x02garbage\xff\n", "bin.obj"); }).find("unknown OBJ statement"),
            std::string::npos);
  EXPECT_NE(error_of([] { read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/2/3 2/x 3\n", "bad.obj"); }).find("bad face"),
            std::string::npos);
}
