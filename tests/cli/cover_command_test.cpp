// coverit cover as a user runs it: every file of the design's contract, report.json's
// fields and the invariants they carry.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "core/mesh/mesh_io.hpp"
#include "core/mesh/validate.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;

namespace {
std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }
nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}
}  // namespace

TEST(CoverCommand, BunnyFeltWritesEveryFileAndAConsistentReport) {
  const auto out = test::temp_dir() / "bunny";
  const auto r = test::run_bin("coverit", "cover " + q(test::mesh_path("bunny.obj")) +
                                              " --size-mm 100 --material felt --out " + q(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"project.json", "report.json", "layout.svg", "layout.pdf", "layout.dxf", "print.3mf",
                        "print.stl", "face_charts.txt", "segments.ply", "guide.glb", "assembly.pdf"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  const auto j = read_json(out / "report.json");
  EXPECT_EQ(j["input"]["faces"], 3674);
  const auto& size = j["input"]["size_mm"];
  EXPECT_NEAR(std::max({size[0].get<double>(), size[1].get<double>(), size[2].get<double>()}), 100.0, 1e-6);
  ASSERT_GT(j["charts"].size(), 0u);
  std::size_t faces = 0;
  double area = 0;
  for (const auto& c : j["charts"]) {
    faces += c["faces"].get<std::size_t>();
    area += c["area_mm2"].get<double>();
    EXPECT_EQ(c["flipped_triangles"], 0) << c.dump();
    EXPECT_EQ(c["self_overlap"], false) << c.dump();
    EXPECT_EQ(c["boundary_loops"], 1) << c.dump();
    EXPECT_NEAR(c["flat_area_mm2"].get<double>() / c["area_mm2"].get<double>(), 1.0, 0.005) << c.dump();
  }
  EXPECT_EQ(faces, 3674u);  // every face in exactly one patch
  const Mesh m = load_mesh(test::mesh_path("bunny.obj"), [] {
                   LoadOptions o;
                   o.size_mm = 100;
                   return o;
                 }()).mesh;
  EXPECT_NEAR(area, surface_area(m), 1e-6 * surface_area(m));
  EXPECT_GT(j["seams"]["count"].get<int>(), 0);
  const auto& sheet = j["layout"]["sheets"][0];
  EXPECT_GT(sheet["utilization"].get<double>(), 0.0);
  EXPECT_LE(sheet["utilization"].get<double>(), 1.0);
  EXPECT_EQ(j["layout"]["overlaps"], 0);
  // The print: closed, manifold, no self-intersections, offset by the felt's thickness.
  ASSERT_FALSE(j["print"].is_null());
  EXPECT_EQ(j["print"]["closed"], true);
  EXPECT_EQ(j["print"]["self_intersections"], 0);
  EXPECT_DOUBLE_EQ(j["print"]["offset_mm"].get<double>(), j["material"]["thickness_mm"].get<double>());
  const Mesh print = load_mesh(out / "print.3mf").mesh;
  EXPECT_EQ(print.num_faces(), j["print"]["faces"].get<std::size_t>());
  EXPECT_GT(signed_volume(print), 0);
  EXPECT_LT(signed_volume(print), signed_volume(m));  // inside the model
  // Guides: one colour per patch, neighbours clearly different (issue 7's 20 units).
  EXPECT_EQ(j["guide"]["patches"].get<std::size_t>(), j["charts"].size());
  EXPECT_GE(j["guide"]["min_adjacent_delta_e"].get<double>(), 20.0);
  // The project file re-runs.
  const auto again = test::run_bin("coverit", "cover " + q(out / "project.json") + " --no-print --no-guide --out " + q(out / "again"));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(read_json(out / "again" / "report.json")["segmentation"]["charts"], j["segmentation"]["charts"]);
}

TEST(CoverCommand, GrainMaterialsLayPatchesOnlyAtTheirAllowedRotations) {
  // Fur has a nap (0° only), leather a lengthwise grain (0° or 180°): the report lists
  // the rotations the nested patches were laid at, each one the material allows.
  for (const std::string material : {"fur", "leather"}) {
    const auto out = test::temp_dir() / ("grain_" + material);
    const auto r = test::run_bin("coverit", "cover " + q(test::mesh_path("bunny.obj")) + " --size-mm 100 --material " +
                                                material + " --allowance-mm 5 --nest-seconds 2 --no-print --no-guide --out " +
                                                q(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto lay = read_json(out / "report.json")["layout"];
    EXPECT_EQ(lay["method"], "nest") << material;
    EXPECT_EQ(lay["valid"], true) << material;
    EXPECT_EQ(lay["overlaps"], 0) << material;
    EXPECT_EQ(lay["grain_honoured"], true) << material;
    const auto allowed = lay["allowed_rotations_deg"];
    ASSERT_TRUE(allowed.is_array()) << material;
    ASSERT_FALSE(lay["rotations_deg"].empty()) << material;
    for (const auto& rot : lay["rotations_deg"]) {
      bool ok = false;
      for (const auto& a : allowed) ok = ok || std::abs(a.get<double>() - rot.get<double>()) < 1e-6;
      EXPECT_TRUE(ok) << material << ": rotation " << rot << " not in " << allowed;
    }
    EXPECT_GT(lay["sheets"][0]["utilization"].get<double>(), 0.2) << material;
  }
}

TEST(CoverCommand, OpenMeshGetsPatchesButNoPrint) {
  const auto dir = test::temp_dir();
  Mesh m = test::unit_cube();
  m.faces.pop_back();
  m.faces.pop_back();  // an open box
  save_mesh(m, dir / "box.off");
  const auto r = test::run_bin("coverit", "cover " + q(dir / "box.off") + " --size-mm 50 --out " + q(dir / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("no print"), std::string::npos) << r.err;
  const auto j = read_json(dir / "out" / "report.json");
  EXPECT_TRUE(j["print"].is_null());
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "print.3mf"));
}

TEST(CoverCommand, BadInputsExitOne) {
  const auto dir = test::temp_dir();
  save_mesh(test::unit_cube(), dir / "c.off");
  const auto mat = test::run_bin("coverit", "cover " + q(dir / "c.off") + " --material unobtainium --out " + q(dir / "o"));
  EXPECT_EQ(mat.exit_code, 1);
  EXPECT_NE(mat.err.find("unobtainium"), std::string::npos) << mat.err;
  const auto w = test::run_bin("coverit", "cover " + q(dir / "c.off") + " --sheet-width-mm -1 --out " + q(dir / "o"));
  EXPECT_EQ(w.exit_code, 1);
  EXPECT_NE(w.err.find("sheet_width_mm"), std::string::npos) << w.err;
  EXPECT_EQ(test::run_bin("coverit", "cover " + q(dir / "missing.stl") + " --out " + q(dir / "o")).exit_code, 1);
  EXPECT_EQ(test::run_bin("coverit", "cover " + q(dir / "c.off")).exit_code, 2);  // --out is required
}
