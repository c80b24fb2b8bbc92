// Material presets and the project file: strict parsing, round trips.
#include <gtest/gtest.h>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/project/project.hpp"
#include "tests/support/test_support.hpp"

namespace coverit {
namespace {

TEST(Material, EveryShippedPresetLoads) {
  const std::vector<std::string> names = material_names();
  for (const char* want : {"paper", "vinyl", "felt", "fabric", "leather", "fur"})
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  for (const std::string& n : names) {
    const Material m = find_material(n);
    EXPECT_EQ(m.name, n);
    EXPECT_GT(m.dev_tolerance, 0);
    EXPECT_GE(m.stretch_limit, 1.0);
  }
}

TEST(Material, UnknownElementIsAnErrorWithFileAndLine) {
  const std::string xml =
      "<material name=\"x\">\n"
      "  <developability_tolerance>0.01</developability_tolerance>\n"
      "  <stretchiness>2</stretchiness>\n"
      "</material>\n";
  try {
    parse_material_xml(xml, "x.xml");
    FAIL() << "no error";
  } catch (const UserError& e) {
    EXPECT_EQ(e.file(), "x.xml");
    EXPECT_EQ(e.line(), 3u);
    EXPECT_NE(std::string(e.what()).find("stretchiness"), std::string::npos) << e.what();
  }
}

TEST(Material, BadValuesAndMissingFieldsAreErrors) {
  const std::string head = "<material name=\"x\">\n";
  const std::string ok_rest =
      "<stretch_limit>1.02</stretch_limit><max_linf_stretch>1.2</max_linf_stretch><thickness_mm>1</thickness_mm>"
      "<grain>none</grain><one_sided>false</one_sided><seam_allowance_mm>0</seam_allowance_mm>"
      "<grain_rotations_deg>any</grain_rotations_deg></material>";
  EXPECT_NO_THROW(parse_material_xml(head + "<developability_tolerance>0.01</developability_tolerance>" + ok_rest, "a"));
  EXPECT_THROW(parse_material_xml(head + "<developability_tolerance>abc</developability_tolerance>" + ok_rest, "a"),
               UserError);
  EXPECT_THROW(parse_material_xml(head + ok_rest, "a"), UserError);  // tolerance missing
  EXPECT_THROW(parse_material_xml(head + "<developability_tolerance>0.01</developability_tolerance>"
                                  "<stretch_limit>1.02</stretch_limit><max_linf_stretch>1.2</max_linf_stretch>"
                                  "<thickness_mm>1</thickness_mm><grain>diagonal</grain><one_sided>false</one_sided>"
                                  "<seam_allowance_mm>0</seam_allowance_mm><grain_rotations_deg>any</grain_rotations_deg>"
                                  "</material>", "a"),
               UserError);
  EXPECT_THROW(parse_material_xml("<materials/>", "a"), UserError);
  EXPECT_THROW(find_material("unobtainium"), UserError);
}

TEST(Material, OverridesApplyAndAreChecked) {
  Material m = find_material("felt");
  MaterialOverrides o;
  o.dev_tolerance = 0.005;
  o.grain = Grain::Nap;
  m = apply_overrides(m, o, "--material");
  EXPECT_DOUBLE_EQ(m.dev_tolerance, 0.005);
  EXPECT_EQ(m.grain, Grain::Nap);
  o.stretch_limit = 0.5;
  EXPECT_THROW(apply_overrides(m, o, "--material"), UserError);
}

TEST(Project, SaveLoadKeepsSeedsSeamsAndEverything) {
  Project p;
  p.mesh_file = "bunny.obj";
  p.size_mm = 100;
  p.up = "+y";
  p.material = "leather";
  p.material_overrides.dev_tolerance = 0.003;
  p.constraints.seeds = {{{1, 2, 3}}, {{-4.5, 0.125, 7}}};
  p.constraints.seams = {SeamPolyline{{{0, 0, 0}, {1, 1, 1}, {2, 0, 1}}}};
  p.constraints.smoothing = {{{3, 3, 3}, 5}};
  p.constraints.planes = {{{0, 0, -1}}};
  p.segment.weight_visibility = 2.5;
  p.segment.feature_angle_deg = 70;
  const std::filesystem::path file = test::temp_dir() / "project.json";
  save_project(p, file);
  const Project q = load_project(file);
  EXPECT_EQ(q.mesh_file, p.mesh_file);
  EXPECT_EQ(q.size_mm, p.size_mm);
  EXPECT_EQ(q.up, "+y");
  EXPECT_EQ(q.material, "leather");
  EXPECT_EQ(q.material_overrides.dev_tolerance, 0.003);
  ASSERT_EQ(q.constraints.seeds.size(), 2u);
  EXPECT_EQ(q.constraints.seeds[1].point_mm, (Vec3{-4.5, 0.125, 7}));
  ASSERT_EQ(q.constraints.seams.size(), 1u);
  EXPECT_EQ(q.constraints.seams[0].points_mm.size(), 3u);
  EXPECT_EQ(q.constraints.seams[0].points_mm[2], (Vec3{2, 0, 1}));
  ASSERT_EQ(q.constraints.smoothing.size(), 1u);
  EXPECT_EQ(q.constraints.smoothing[0].radius_mm, 5);
  ASSERT_EQ(q.constraints.planes.size(), 1u);
  EXPECT_EQ(q.segment.weight_visibility, 2.5);
  EXPECT_EQ(q.segment.feature_angle_deg, 70);
  EXPECT_EQ(project_to_json(q), project_to_json(p));
}

TEST(Project, BadFilesNameFileAndField) {
  auto expect_error = [](const std::string& json, const std::string& field) {
    try {
      project_from_json(json, "p.json");
      FAIL() << "no error for " << json;
    } catch (const UserError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("p.json"), std::string::npos) << what;
      EXPECT_NE(what.find(field), std::string::npos) << what;
    }
  };
  expect_error(R"({"mesh":{"file":"a.obj"},"segment":{"seeds":[[1,2]]}})", "segment.seeds[0]");
  expect_error(R"({"mesh":{"file":"a.obj"},"segment":{"weights":{"dev":"x"}}})", "segment.weights.dev");
  expect_error(R"({"mesh":{"file":"a.obj"},"segment":{"colour":1}})", "segment.colour");
  expect_error(R"({"mesh":{"file":"a.obj"},"segment":{"seams":[[[0,0,0]]]}})", "segment.seams[0]");
  expect_error(R"({"segment":{}})", "mesh");
  expect_error(R"({"mesh":{"file":"a.obj"},"segment":{"options":{"refit_growth_factor":0.5}}})",
               "refit_growth_factor");
  expect_error("{\n\"mesh\": [\n", "malformed");
  expect_error(R"({"mesh":{"file":"a.obj","up":"sideways"}})", "mesh.up");
}

TEST(SegmentCli, WritesChartsReportAndPreview) {
  const std::filesystem::path out = test::temp_dir();
  const test::RunResult r = test::run_bin(
      "coverit", "segment " + test::mesh_path("bunny.obj").string() + " --size-mm 100 --material felt --out " +
                     out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string report = read_file_bytes(out / "report.json");
  EXPECT_NE(report.find("\"boundary_loops\""), std::string::npos);
  EXPECT_NE(report.find("\"area_mm2\""), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out / "segments.ply"));
  EXPECT_TRUE(std::filesystem::exists(out / "face_charts.txt"));
  // Re-run from the written project file.
  const test::RunResult r2 = test::run_bin("coverit", "segment " + (out / "project.json").string() + " --out " +
                                                          (out / "again").string());
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_EQ(read_file_bytes(out / "again" / "face_charts.txt"), read_file_bytes(out / "face_charts.txt"));
  const test::RunResult bad = test::run_bin("coverit", "segment " + test::mesh_path("bunny.obj").string() +
                                                           " --material unobtainium --out " + out.string());
  EXPECT_EQ(bad.exit_code, 1);
}


TEST(SegmentCli, InteractiveEditsReSegmentAtOnceAndAreSaved) {
  const std::filesystem::path out = test::temp_dir();
  const std::filesystem::path cmds = out / "edits.txt";
  {
    std::ofstream f(cmds);
    f << "seed 0,50,0\n"
         "bogus 1 2\n"
         "# a comment\n"
         "move-seed 0 1,50,0\n"
         "seam -20,30,10 0,40,15 20,30,10\n"
         "move-seed 3 1,1,1\n"
         "plane 0,-2,0\n"
         "quit\n"
         "seed 5,5,5\n";  // after quit: never read
  }
  const test::RunResult r = test::run_bin("coverit", "segment " + test::mesh_path("bunny.obj").string() +
                                                         " --size-mm 100 --material felt --out " + out.string() +
                                                         " --commands " + cmds.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<nlohmann::json> lines;
  std::istringstream in(r.out);
  for (std::string l; std::getline(in, l);) lines.push_back(nlohmann::json::parse(l));
  ASSERT_EQ(lines.size(), 6u) << r.out;
  EXPECT_EQ(lines[0]["line"], 1);
  EXPECT_GT(lines[0]["charts"].get<int>(), 1);
  EXPECT_TRUE(lines[0]["warm"].get<bool>());  // the session's second run
  EXPECT_EQ(lines[1]["line"], 2);
  EXPECT_NE(lines[1]["error"].get<std::string>().find("bogus"), std::string::npos);
  EXPECT_EQ(lines[2]["line"], 4);
  EXPECT_EQ(lines[2]["user_seed_faces"].size(), 1u);
  EXPECT_GT(lines[3]["hard_edges"].get<int>(), 0);  // the seam
  EXPECT_NE(lines[4]["error"].get<std::string>().find("index"), std::string::npos);
  EXPECT_EQ(lines[5]["line"], 7);
  // What the session ended with is in the saved project: one seed, one seam, one plane.
  const Project p = load_project(out / "project.json");
  ASSERT_EQ(p.constraints.seeds.size(), 1u);
  EXPECT_DOUBLE_EQ(p.constraints.seeds[0].point_mm.x, 1);
  EXPECT_EQ(p.constraints.seams.size(), 1u);
  ASSERT_EQ(p.constraints.planes.size(), 1u);
  EXPECT_NEAR(p.constraints.planes[0].normal.y, -1, 1e-12);
  // The charts written are the last run's: the seeded face belongs to a chart, and the
  // report counts as many charts as the last answer.
  const nlohmann::json report = nlohmann::json::parse(read_file_bytes(out / "report.json"));
  EXPECT_EQ(report["segment"]["charts"], lines[5]["charts"]);
}

}  // namespace
}  // namespace coverit
