// coverit slice MODEL --out FILE.gcode as a user runs it (needs prusa-slicer installed).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/mesh/mesh_io.hpp"
#include "core/print/primitives.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using test::run_bin;

namespace {
std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }
std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST(SliceCommand, SlicesWithTheGivenSettingsAndReportsJson) {
  const auto dir = test::temp_dir();
  save_mesh(box_mesh({0, 0, 0}, {15, 15, 9}), dir / "cube.3mf");
  const auto r = run_bin("coverit", "slice " + q(dir / "cube.3mf") + " --out " + q(dir / "cube.gcode") +
                                        " --layer-height 0.3 --nozzle-temp 222 --bed-temp 66 --bed 200,200,180 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["out"], (dir / "cube.gcode").string());
  EXPECT_EQ(j["layer_height_mm"], 0.3);
  EXPECT_NEAR(j["top_z_mm"].get<double>(), 9, 0.3);
  EXPECT_GT(j["layers"].get<int>(), 25);
  EXPECT_GT(j["estimated_time_s"].get<double>(), 0);
  EXPECT_GT(j["filament_mm"].get<double>(), 0);
  EXPECT_GT(j["filament_g"].get<double>(), 0);
  const std::string g = slurp(dir / "cube.gcode");
  EXPECT_NE(g.find("M109 S222"), std::string::npos);
  EXPECT_NE(g.find("M190 S66"), std::string::npos);
  EXPECT_NE(g.find("bed_shape = 0x0,200x0,200x200,0x200"), std::string::npos);
  EXPECT_NE(g.find("max_print_height = 180"), std::string::npos);
  EXPECT_NE(g.find("layer_height = 0.3"), std::string::npos);

  const auto text = run_bin("coverit", "slice " + q(dir / "cube.3mf") + " --out " + q(dir / "b.gcode"));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("estimated time"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("filament"), std::string::npos) << text.out;
}

TEST(SliceCommand, ClearErrorsAndExitCodes) {
  const auto dir = test::temp_dir();
  save_mesh(box_mesh({0, 0, 0}, {15, 15, 9}), dir / "cube.stl");
  const std::string base = "slice " + q(dir / "cube.stl") + " --out " + q(dir / "c.gcode");

  const auto missing = run_bin("coverit", base + " --engine /nonexistent/prusa-slicer");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("apt-get install --no-install-recommends prusa-slicer"), std::string::npos) << missing.err;

  const auto big = run_bin("coverit", base + " --bed 10,10");
  EXPECT_EQ(big.exit_code, 1);
  EXPECT_NE(big.err.find("larger than the printer"), std::string::npos) << big.err;

  const auto bed = run_bin("coverit", base + " --bed 10,x");
  EXPECT_EQ(bed.exit_code, 1);
  EXPECT_NE(bed.err.find("--bed"), std::string::npos) << bed.err;

  const auto layer = run_bin("coverit", base + " --layer-height 0.9");
  EXPECT_EQ(layer.exit_code, 1);
  EXPECT_NE(layer.err.find("layer_height_mm"), std::string::npos) << layer.err;

  const auto script = dir / "crash.sh";
  std::ofstream(script) << "#!/bin/sh\nkill -SEGV $$\n";
  ::chmod(script.c_str(), 0755);
  const auto crash = run_bin("coverit", base + " --engine " + q(script) + " --json");
  EXPECT_EQ(crash.exit_code, 3);
  EXPECT_NE(crash.err.find("SIGSEGV"), std::string::npos) << crash.err;
  EXPECT_EQ(nlohmann::json::parse(crash.out)["error"], "crashed");
  EXPECT_FALSE(std::filesystem::exists(dir / "c.gcode"));

  EXPECT_EQ(run_bin("coverit", "slice " + q(dir / "cube.stl")).exit_code, 2);  // --out missing
}
