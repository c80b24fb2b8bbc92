// The readers on real files: every mesh that Debian's CGAL demo data ships, and the
// stl-models collection (npm) including its broken files.
#include <gtest/gtest.h>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;

TEST(RealMeshes, BunnyObjFromNpm) {
  const LoadResult r = load_mesh(test::mesh_path("bunny.obj"));
  EXPECT_EQ(r.mesh.num_faces(), 3674u);
  EXPECT_EQ(r.mesh.num_vertices(), 1839u);
}

TEST(RealMeshes, Bunny00Off) {
  const LoadResult r = load_mesh(test::mesh_path("cgal/bunny00.off"));
  EXPECT_EQ(r.mesh.num_faces(), 75408u);
  EXPECT_EQ(r.mesh.num_vertices(), 37706u);
}

TEST(RealMeshes, EveryCgalMeshLoadsOrIsRefusedCleanly) {
  std::size_t loaded = 0, refused = 0;
  for (const auto& e : std::filesystem::directory_iterator(test::data_dir() / "meshes" / "cgal")) {
    const std::string ext = e.path().extension().string();
    if (ext != ".off" && ext != ".ply" && ext != ".stl" && ext != ".obj") continue;
    try {
      const LoadResult r = load_mesh(e.path());
      EXPECT_GT(r.mesh.num_faces(), 0u) << e.path();
      for (const Triangle& t : r.mesh.faces)
        for (VertexIndex v : t) ASSERT_LT(v, r.mesh.num_vertices()) << e.path();
      ++loaded;
    } catch (const UserError& err) {
      EXPECT_NE(std::string(err.what()).find(e.path().filename().string()), std::string::npos) << err.what();
      ++refused;
    }
  }
  EXPECT_GT(loaded, 130u) << "refused " << refused;
}

TEST(RealMeshes, StlModelsGoodFilesLoad) {
  const auto root = test::data_dir() / "meshes" / "stl-models";
  struct Case {
    const char* file;
    std::size_t faces;
  };
  for (const Case c : {Case{"objects/bunny.bin.stl", 0}, Case{"objects/bunny.ascii.stl", 0},
                       Case{"polytopes/cube.ascii.stl", 12}, Case{"polytopes/cube.bin.stl", 12},
                       Case{"polytopes/tetrahedron.bin.stl", 4}, Case{"polytopes/tetrahedron.min.ascii.stl", 4},
                       Case{"misc/multiWordName.bin.stl", 0}, Case{"misc/multiWordName.ascii.stl", 0},
                       Case{"misc/namelessSolid.ascii.stl", 0}}) {
    const LoadResult r = load_mesh(root / c.file);
    if (c.faces) {
      EXPECT_EQ(r.mesh.num_faces(), c.faces) << c.file;
    }
    EXPECT_GT(r.mesh.num_faces(), 0u) << c.file;
  }
  // A binary STL whose header starts with "solid" (the package counts it as broken; the
  // size test reads it as the binary file it is).
  EXPECT_EQ(load_mesh(root / "broken/wrongHeader.bin.stl").mesh.num_faces(), 12u);
  // A tetrahedron missing a face is a valid STL of an open mesh (validate() says so).
  EXPECT_EQ(load_mesh(root / "broken/missingFace.ascii.stl").mesh.num_faces(), 3u);
  // The ASCII and binary bunny are the same mesh.
  EXPECT_EQ(load_mesh(root / "objects/bunny.bin.stl").mesh.num_faces(),
            load_mesh(root / "objects/bunny.ascii.stl").mesh.num_faces());
}

TEST(RealMeshes, StlModelsBrokenFilesAreRefusedWithTheirName) {
  const auto root = test::data_dir() / "meshes" / "stl-models";
  for (const char* f : {"broken/empty.stl", "broken/incorrectFaceCounter.bin.stl", "broken/missingEndsolid.ascii.stl",
                        "broken/notANumberNormal.ascii.stl",
                        "broken/fourVertices.ascii.stl", "broken/twoVertices.ascii.stl",
                        "misc/faceless.ascii.stl"}) {
    try {
      const LoadResult r = load_mesh(root / f);
      ADD_FAILURE() << f << " loaded with " << r.mesh.num_faces() << " faces";
    } catch (const UserError& e) {
      EXPECT_NE(std::string(e.what()).find(std::filesystem::path(f).filename().string()), std::string::npos)
          << e.what();
    }
  }
}
