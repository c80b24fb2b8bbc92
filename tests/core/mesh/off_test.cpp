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

TEST(Off, RoundTripIsExact) {
  Mesh m = test::unit_cube();
  m.vertices[0] = {-0.1, 1e-300, 123456789.125};
  EXPECT_EQ(read_off(write_off(m), "c.off").mesh, m);
}

TEST(Off, VariantsCommentsColoursAndPolygons) {
  const char* text =
      "# a comment\nCOFF\n# another\n4 1 0\n0 0 0 255 0 0 255\n1 0 0 255 0 0 255\n1 1 0 0 0 0 255\n"
      "0 1 0 0 0 0 255\n4 0 1 2 3 0.5 0.5 0.5\n";
  const MeshReadResult r = read_off(text, "c.off");
  EXPECT_EQ(r.mesh.num_vertices(), 4u);
  EXPECT_EQ(r.mesh.num_faces(), 2u);
  ASSERT_EQ(r.warnings.size(), 1u);
  // Counts on the header line.
  EXPECT_EQ(read_off("OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "h.off").mesh.num_faces(), 1u);
}

TEST(OffBroken, Truncated) {
  std::string text = write_off(test::unit_cube());
  text.resize(text.size() - 20);
  const std::string e = error_of([&] { read_off(text, "trunc.off"); });
  EXPECT_NE(e.find("trunc.off"), std::string::npos) << e;
  EXPECT_TRUE(e.find("truncated") != std::string::npos || e.find("expected") != std::string::npos) << e;
  const std::string e2 = error_of([&] { read_off("OFF\n8 12 0\n0 0 0\n1 0 0\n# " + std::string(200, 'x') + "\n", "few.off"); });
  EXPECT_NE(e2.find("file ends at vertex 2"), std::string::npos) << e2;
}

TEST(OffBroken, BadCountsIndicesAndNumbers) {
  EXPECT_NE(error_of([] { read_off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "idx.off"); }).find("out of range"),
            std::string::npos);
  EXPECT_NE(error_of([] { read_off("OFF\n3 1 0\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n", "inf.off"); }).find("inf.off:4"),
            std::string::npos);
  EXPECT_NE(error_of([] { read_off("OFF\n999999999 1 0\n0 0 0\n", "huge.off"); }).find("larger than the file"),
            std::string::npos);
  EXPECT_NE(error_of([] { read_off("OFF\n-3 1 0\n", "neg.off"); }).find("vertex count"), std::string::npos);
  EXPECT_NE(error_of([] { read_off("PLY\n3 1 0\n", "magic.off"); }).find("not an OFF file"), std::string::npos);
  EXPECT_NE(error_of([] { read_off("OFF BINARY\n", "bin.off"); }).find("binary OFF"), std::string::npos);
  EXPECT_NE(error_of([] { read_off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "two.off"); }).find("needs at least 3"),
            std::string::npos);
  EXPECT_NE(error_of([] { read_off("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "nofaces.off"); }).find("no faces"),
            std::string::npos);
}
