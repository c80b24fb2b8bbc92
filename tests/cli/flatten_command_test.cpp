// coverit flatten as a user runs it: exit codes, the files written, report.json fields.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/mesh/mesh_io.hpp"
#include "core/print/primitives.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using test::run_bin;
namespace fs = std::filesystem;

namespace {
std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}

// A sphere of radius 20 mm and a chart file cutting it into four quarters by the signs of x, y.
fs::path sphere_with_charts(const fs::path& dir) {
  const Mesh m = icosphere(20, 3);
  save_mesh(m, dir / "s.off");
  std::string ids;
  for (const Triangle& t : m.faces) {
    const Vec3 c = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
    ids += std::to_string((c.x > 0 ? 1 : 0) + (c.y > 0 ? 2 : 0)) + "\n";
  }
  std::ofstream(dir / "charts.txt") << ids;
  return dir / "s.off";
}

void expect_files(const fs::path& out) {
  for (const char* f : {"patches.svg", "patches.dxf", "patches.pdf", "report.json"}) {
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
    EXPECT_GT(fs::file_size(out / f), 100u) << f;
  }
}
}  // namespace

TEST(FlattenCommand, WithChartsWritesPatchesAndAReport) {
  const auto dir = test::temp_dir();
  const fs::path mesh = sphere_with_charts(dir);
  const auto r = run_bin("coverit", "flatten " + q(mesh) + " --charts " + q(dir / "charts.txt") + " --out " +
                                        q(dir / "out") + " --material felt");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_files(dir / "out");
  const auto j = read_json(dir / "out" / "report.json");
  EXPECT_EQ(j["material"]["name"], "felt");
  EXPECT_DOUBLE_EQ(j["material"]["max_l2_stretch"].get<double>(), 1.02);
  EXPECT_DOUBLE_EQ(j["material"]["max_linf_stretch"].get<double>(), 1.25);
  EXPECT_EQ(j["material"]["mirror_allowed"], true);
  EXPECT_EQ(j["charts_source"], (dir / "charts.txt").string());
  EXPECT_TRUE(j["segmentation"].is_null());
  EXPECT_EQ(j["input"]["faces"], 1280);
  const auto& f = j["flatten"];
  EXPECT_GE(f["patches"].get<int>(), 4);
  EXPECT_EQ(f["flipped_triangles"], 0);
  EXPECT_EQ(f["self_overlapping"], 0);
  EXPECT_EQ(f["invalid_patches"], 0);
  EXPECT_EQ(j["charts"].size(), f["patches"].get<std::size_t>());
  std::size_t faces = 0;
  for (const auto& c : j["charts"]) {
    faces += c["faces"].get<std::size_t>();
    EXPECT_LE(c["l2_stretch"].get<double>(), 1.02);
    EXPECT_NEAR(c["flat_area_mm2"].get<double>() / c["area_mm2"].get<double>(), 1.0, 0.005);
    EXPECT_EQ(c["valid"], true);
  }
  EXPECT_EQ(faces, 1280u);
  EXPECT_LE(j["seams"]["max_length_mismatch"].get<double>(), 0.005);
  EXPECT_GE(j["seams"]["count"].get<int>(), 4);
  EXPECT_EQ(j["seams"]["list"].size(), j["seams"]["count"].get<std::size_t>());
  EXPECT_TRUE(j["splits"].is_array());
  EXPECT_GT(j["layout"]["width_mm"].get<double>(), 0);
  for (const char* t : {"load", "segment", "flatten", "export", "total"}) EXPECT_TRUE(j["timings_ms"].contains(t)) << t;
  // SVG in true mm
  std::ifstream svg(dir / "out" / "patches.svg");
  std::stringstream ss;
  ss << svg.rdbuf();
  EXPECT_NE(ss.str().find("mm\""), std::string::npos);
}

TEST(FlattenCommand, WithoutChartsSegmentsFirst) {
  const auto dir = test::temp_dir();
  const fs::path mesh = sphere_with_charts(dir);
  const auto r = run_bin("coverit", "flatten " + q(mesh) + " --out " + q(dir / "out") + " --material paper");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_files(dir / "out");
  const auto j = read_json(dir / "out" / "report.json");
  EXPECT_EQ(j["charts_source"], "segmentation");
  ASSERT_TRUE(j["segmentation"].is_object());
  EXPECT_GE(j["segmentation"]["charts"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(j["segmentation"]["dev_tolerance"].get<double>(), 0.002);
  EXPECT_EQ(j["material"]["name"], "paper");
  EXPECT_EQ(j["material"]["mirror_allowed"], false);
  EXPECT_EQ(j["material"]["grain_rotations_deg"], "0,180");
  EXPECT_DOUBLE_EQ(j["material"]["seam_allowance_mm"].get<double>(), 8.0);  // the preset's default
  EXPECT_EQ(j["flatten"]["flipped_triangles"], 0);
  for (const auto& c : j["charts"]) EXPECT_LE(c["linf_stretch"].get<double>(), 1.01);
}

TEST(FlattenCommand, BadInputsFailWithClearErrors) {
  const auto dir = test::temp_dir();
  const fs::path mesh = sphere_with_charts(dir);
  const std::string base = "flatten " + q(mesh) + " --charts " + q(dir / "charts.txt") + " --out " + q(dir / "o");
  const auto m = run_bin("coverit", base + " --material glass");
  EXPECT_EQ(m.exit_code, 1);
  EXPECT_NE(m.err.find("glass"), std::string::npos) << m.err;
  EXPECT_NE(m.err.find("felt"), std::string::npos) << m.err;  // lists the known names
  const auto a = run_bin("coverit", base + " --allowance-mm -1");
  EXPECT_EQ(a.exit_code, 1);
  EXPECT_NE(a.err.find("--allowance-mm"), std::string::npos) << a.err;
  std::ofstream(dir / "short.txt") << "0\n1\n";
  const auto c = run_bin("coverit", "flatten " + q(mesh) + " --charts " + q(dir / "short.txt") + " --out " + q(dir / "o"));
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.err.find("short.txt"), std::string::npos) << c.err;
  EXPECT_EQ(run_bin("coverit", "flatten " + q(mesh)).exit_code, 2);  // --out missing
  EXPECT_EQ(run_bin("coverit", "flatten " + q(dir / "nothing.off") + " --out " + q(dir / "o")).exit_code, 1);
  EXPECT_FALSE(fs::exists(dir / "o" / "report.json"));
}
