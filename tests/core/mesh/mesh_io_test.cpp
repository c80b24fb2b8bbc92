#include <gtest/gtest.h>

#include <fstream>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;

namespace {
void write_text(const std::filesystem::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}
}  // namespace

TEST(MeshIo, EveryFormatRoundTripsThroughFiles) {
  const auto dir = test::temp_dir();
  const Mesh cube = test::unit_cube();
  for (const char* ext : {"stl", "obj", "off", "ply", "3mf"}) {
    for (bool binary : {true, false}) {
      const auto p = dir / (std::string("cube_") + (binary ? "b." : "a.") + ext);
      SaveOptions so;
      so.binary = binary;
      save_mesh(cube, p, so);
      const LoadResult r = load_mesh(p);
      EXPECT_EQ(to_string(r.format), ext);
      EXPECT_EQ(r.mesh.num_faces(), 12u) << p;
      EXPECT_EQ(r.mesh.num_vertices(), 8u) << p;
      EXPECT_NEAR(signed_volume(r.mesh), 1.0, 1e-6) << p;
    }
  }
}

TEST(MeshIo, UnitsAndSizeScale) {
  const auto dir = test::temp_dir();
  const auto p = dir / "cube.obj";
  save_mesh(test::unit_cube(), p);
  LoadOptions cm;
  cm.unit = LengthUnit::Centimetre;
  EXPECT_NEAR(bounding_box(load_mesh(p, cm).mesh).size().x, 10.0, 1e-12);
  LoadOptions inch;
  inch.unit = LengthUnit::Inch;
  const LoadResult ri = load_mesh(p, inch);
  EXPECT_NEAR(bounding_box(ri.mesh).size().z, 25.4, 1e-12);
  EXPECT_DOUBLE_EQ(ri.scale_applied, 25.4);
  LoadOptions sized;
  sized.size_mm = 120;
  sized.unit = LengthUnit::Metre;  // size wins over unit
  EXPECT_NEAR(bounding_box(load_mesh(p, sized).mesh).size().y, 120.0, 1e-9);
  LoadOptions bad;
  bad.size_mm = -3;
  EXPECT_THROW(load_mesh(p, bad), UserError);
}

TEST(MeshIo, FormatSniffedWhenExtensionUnknown) {
  const auto dir = test::temp_dir();
  write_text(dir / "a.mesh", write_off(test::tetrahedron()));
  EXPECT_EQ(load_mesh(dir / "a.mesh").format, MeshFormat::Off);
  write_text(dir / "b.dat", write_stl_binary(test::tetrahedron()));
  EXPECT_EQ(load_mesh(dir / "b.dat").format, MeshFormat::Stl);
  write_text(dir / "c.txt", write_obj(test::tetrahedron()));
  EXPECT_EQ(load_mesh(dir / "c.txt").format, MeshFormat::Obj);
  // An explicit format wins over the extension.
  write_text(dir / "d.stl", write_off(test::tetrahedron()));
  LoadOptions o;
  o.format = MeshFormat::Off;
  EXPECT_EQ(load_mesh(dir / "d.stl", o).mesh.num_faces(), 4u);
}

TEST(MeshIo, MissingFileAndFolderNameThePath) {
  const auto dir = test::temp_dir();
  try {
    load_mesh(dir / "nope.stl");
    FAIL();
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.stl: cannot open"), std::string::npos) << e.what();
  }
  try {
    load_mesh(dir);
    FAIL();
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("is a folder"), std::string::npos) << e.what();
  }
}

TEST(MeshIo, AtomicWriteLeavesNoTemporaryAndReplaces) {
  const auto dir = test::temp_dir();
  const auto p = dir / "x.off";
  write_text(p, "old");
  save_mesh(test::tetrahedron(), p);
  EXPECT_EQ(load_mesh(p).mesh.num_faces(), 4u);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
  EXPECT_THROW(save_mesh(test::tetrahedron(), dir / "x.unknown"), UserError);
  EXPECT_THROW(save_mesh(test::tetrahedron(), dir / "no" / "such" / "dir.off"), UserError);
}
