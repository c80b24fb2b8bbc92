// coverit nest as a user runs it: the JSON report, the layout file, bad input.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "tests/support/test_support.hpp"

using coverit::test::run_bin;

namespace {
void write(const std::filesystem::path& p, const std::string& s) { std::ofstream(p) << s; }
std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }
const char* kInstance = R"({"name":"tiny","strip_height":10.0,"items":[
  {"id":0,"demand":3,"allowed_orientations":[0.0,90.0],"shape":{"type":"simple_polygon","data":[[0,0],[4,0],[4,2],[0,2],[0,0]]}},
  {"id":1,"demand":2,"allowed_orientations":[0.0,180.0],"shape":{"type":"simple_polygon","data":[[0,0],[3,0],[0,3],[0,0]]}}]})";
}  // namespace

TEST(NestCli, JsonReportAndLayout) {
  const auto dir = coverit::test::temp_dir();
  write(dir / "tiny.json", kInstance);
  const auto r = run_bin("coverit", "nest " + q(dir / "tiny.json") + " --seconds 1 --threads 2 --seed 3 --json --layout " +
                                        q(dir / "layout.json") + " --svg " + q(dir / "layout.svg"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"density", "strip_length", "overlaps", "valid", "placed", "demanded"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["valid"], true);
  EXPECT_EQ(j["overlaps"], 0);
  EXPECT_EQ(j["placed"], 5);
  EXPECT_EQ(j["demanded"], 5);
  EXPECT_GT(j["density"].get<double>(), 0.5);
  const auto l = nlohmann::json::parse(read(dir / "layout.json"));
  EXPECT_DOUBLE_EQ(l["strip_height"].get<double>(), 10.0);
  EXPECT_NEAR(l["strip_length"].get<double>(), j["strip_length"].get<double>(), 1e-9);
  ASSERT_EQ(l["placements"].size(), 5u);
  for (const auto& p : l["placements"]) {
    EXPECT_TRUE(p["item"] == 0 || p["item"] == 1);
    EXPECT_TRUE(p.contains("rotation_deg"));
    EXPECT_EQ(p["translation"].size(), 2u);
  }
  EXPECT_NE(read(dir / "layout.svg").find("<svg"), std::string::npos);
}

TEST(NestCli, BadInputExitsOneNamingFileAndField) {
  const auto dir = coverit::test::temp_dir();
  write(dir / "bad.json", R"({"strip_height":10,"items":[{"demand":1,"shape":{"data":[[0,0],[1],[1,1]]}}]})");
  const auto r = run_bin("coverit", "nest " + q(dir / "bad.json") + " --seconds 1 --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("items[0].shape.data[1]"), std::string::npos) << r.err;
  write(dir / "broken.json", "{\"strip_height\": ");
  EXPECT_EQ(run_bin("coverit", "nest " + q(dir / "broken.json") + " --json").exit_code, 1);
  EXPECT_EQ(run_bin("coverit", "nest " + q(dir / "missing.json") + " --json").exit_code, 1);
  EXPECT_EQ(run_bin("coverit", "nest " + q(dir / "bad.json") + " --seconds -1").exit_code, 2);
}
