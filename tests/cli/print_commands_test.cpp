// coverit offset and coverit simplify as a user runs them.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/mesh/mesh_io.hpp"
#include "core/mesh/validate.hpp"
#include "core/print/primitives.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using test::run_bin;

namespace {
std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }
}  // namespace

TEST(PrintCommands, OffsetWritesAClosedSmallerMeshAndReportsJson) {
  const auto dir = test::temp_dir();
  save_mesh(icosphere(20, 3), dir / "s.off");
  const auto r = run_bin("coverit", "offset " + q(dir / "s.off") + " --mm 2 --out " + q(dir / "p.stl") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["closed"], true);
  EXPECT_EQ(j["self_intersections"], 0);
  EXPECT_EQ(j["offset_mm"], 2.0);
  const Mesh out = load_mesh(dir / "p.stl").mesh;
  EXPECT_EQ(out.faces.size(), j["faces"].get<std::size_t>());
  EXPECT_NEAR(bounding_box(out).size().x, 36, 0.3);
}

TEST(PrintCommands, OffsetRefusesOpenMeshesAndBadOptions) {
  const auto dir = test::temp_dir();
  Mesh open = icosphere(20, 2);
  open.faces.pop_back();
  save_mesh(open, dir / "open.off");
  const auto o = run_bin("coverit", "offset " + q(dir / "open.off") + " --mm 2 --out " + q(dir / "p.stl"));
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_NE(o.err.find("open.off"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("open"), std::string::npos) << o.err;
  save_mesh(icosphere(20, 2), dir / "s.off");
  const auto b = run_bin("coverit", "offset " + q(dir / "s.off") + " --mm -1 --out " + q(dir / "p.stl"));
  EXPECT_EQ(b.exit_code, 1);
  EXPECT_NE(b.err.find("--mm"), std::string::npos) << b.err;
  const auto v = run_bin("coverit", "offset " + q(dir / "s.off") + " --mm 1 --voxel-mm -2 --out " + q(dir / "p.stl"));
  EXPECT_EQ(v.exit_code, 1);
  EXPECT_NE(v.err.find("--voxel-mm"), std::string::npos) << v.err;
  EXPECT_EQ(run_bin("coverit", "offset " + q(dir / "s.off") + " --out x.stl").exit_code, 2);  // --mm missing
}

TEST(PrintCommands, SimplifyReachesTheFaceCount) {
  const auto dir = test::temp_dir();
  const auto r = run_bin("coverit", "simplify " + q(test::mesh_path("bunny.obj")) + " --size-mm 100 --faces 1200 --out " +
                                        q(dir / "b.3mf") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_LE(j["faces"].get<int>(), 1200);
  EXPECT_EQ(j["closed"], true);
  EXPECT_GT(j["hausdorff_mm"]["max"].get<double>(), 0);
  const Mesh out = load_mesh(dir / "b.3mf").mesh;
  EXPECT_EQ(out.faces.size(), j["faces"].get<std::size_t>());
  const auto c = run_bin("coverit", "simplify " + q(test::mesh_path("bunny.obj")) + " --faces 1200 --method cgal --out " +
                                        q(dir / "c.stl"));
  EXPECT_EQ(c.exit_code, 0) << c.err;
}

TEST(PrintCommands, SimplifyBadOptionsNameTheOption) {
  const auto dir = test::temp_dir();
  save_mesh(icosphere(20, 2), dir / "s.off");
  const auto f = run_bin("coverit", "simplify " + q(dir / "s.off") + " --out " + q(dir / "x.stl"));
  EXPECT_EQ(f.exit_code, 1);
  EXPECT_NE(f.err.find("--faces"), std::string::npos) << f.err;
  const auto h = run_bin("coverit", "simplify " + q(dir / "s.off") + " --faces 10 --hausdorff-mm -1 --out " + q(dir / "x.stl"));
  EXPECT_EQ(h.exit_code, 1);
  EXPECT_NE(h.err.find("--hausdorff-mm"), std::string::npos) << h.err;
  const auto m = run_bin("coverit", "simplify " + q(dir / "s.off") + " --faces 10 --method magic --out " + q(dir / "x.stl"));
  EXPECT_EQ(m.exit_code, 1);
  EXPECT_NE(m.err.find("--method"), std::string::npos) << m.err;
}
