// coverit offset and coverit simplify as a user runs them.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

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

namespace {
nlohmann::json read_report(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}
}  // namespace

TEST(PrintCommands, CoverEtchesGroovesAndDepthZeroTurnsThemOff) {
  const auto dir = test::temp_dir();
  save_mesh(icosphere(25, 4), dir / "s.off");
  const auto r = run_bin("coverit", "cover " + q(dir / "s.off") + " --no-guide --out " + q(dir / "a"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = read_report(dir / "a" / "report.json");
  ASSERT_FALSE(j["print"].is_null());
  const Mesh etched = load_mesh(dir / "a" / "print.stl").mesh;
  EXPECT_EQ(etched.num_faces(), j["print"]["faces"].get<std::size_t>());
  EXPECT_EQ(j["print"]["self_intersections"], 0);
  const bool seams = j["charts"].size() > 1;
  if (seams) {
    ASSERT_TRUE(j["print"]["groove_width_mm"].is_number()) << j["print"].dump();
    EXPECT_NEAR(j["print"]["groove_width_mm"].get<double>(), 0.8, 0.08);
    EXPECT_NEAR(j["print"]["groove_depth_mm"].get<double>(), 0.6, 0.06);
  }
  const auto off = run_bin("coverit", "cover " + q(dir / "s.off") + " --no-guide --groove-depth-mm 0 --out " + q(dir / "b"));
  ASSERT_EQ(off.exit_code, 0) << off.err;
  const auto k = read_report(dir / "b" / "report.json");
  EXPECT_TRUE(k["print"]["groove_width_mm"].is_null());
  EXPECT_TRUE(k["print"]["grooves"].is_null());
  const Mesh plain = load_mesh(dir / "b" / "print.stl").mesh;
  if (seams) {
    EXPECT_LT(signed_volume(etched), signed_volume(plain));  // the grooves took material away
  }
  const auto bad = run_bin("coverit", "cover " + q(dir / "s.off") + " --groove-width-mm -1 --out " + q(dir / "c"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--groove-width-mm"), std::string::npos) << bad.err;
}

TEST(PrintCommands, EtchMakesAValidGroovedPrintFromMeshAndCharts) {
  const auto dir = test::temp_dir();
  const Mesh s = icosphere(20, 4);
  save_mesh(s, dir / "s.off");
  std::string charts;
  for (const Triangle& t : s.faces) charts += (s.vertices[t[0]].z + s.vertices[t[1]].z + s.vertices[t[2]].z > 0 ? "1\n" : "0\n");
  {
    std::ofstream(dir / "charts.txt") << charts;
  }
  const auto r = run_bin("coverit", "etch " + q(dir / "s.off") + " --charts " + q(dir / "charts.txt") +
                                        " --offset-mm 1.5 --out " + q(dir / "p.3mf") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["closed"], true);
  EXPECT_EQ(j["manifold"], true);
  EXPECT_EQ(j["self_intersections"], 0);
  EXPECT_EQ(j["seams"], 1);
  EXPECT_NEAR(j["groove_width_mm"].get<double>(), 0.8, 0.08);
  EXPECT_NEAR(j["groove_depth_mm"].get<double>(), 0.6, 0.06);
  const Mesh out = load_mesh(dir / "p.3mf").mesh;
  EXPECT_EQ(out.num_faces(), j["faces"].get<std::size_t>());
  // Wrong chart count: a user error naming the charts file.
  {
    std::ofstream(dir / "short.txt") << "0\n1\n";
  }
  const auto bad = run_bin("coverit", "etch " + q(dir / "s.off") + " --charts " + q(dir / "short.txt") + " --out " + q(dir / "x.stl"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("short.txt"), std::string::npos) << bad.err;
  const auto w = run_bin("coverit", "etch " + q(dir / "s.off") + " --charts " + q(dir / "charts.txt") +
                                        " --groove-depth-mm 0 --out " + q(dir / "x.stl"));
  EXPECT_EQ(w.exit_code, 1);
  EXPECT_NE(w.err.find("--groove-depth-mm"), std::string::npos) << w.err;
}
