// The coverit program as a user runs it: exit codes, messages, the info report.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstring>
#include <fstream>

#include "core/mesh/mesh_io.hpp"
#include "tests/support/broken_corpus.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using test::run_bin;

namespace {
void write_bytes(const std::filesystem::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }
std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }
}  // namespace

TEST(CoveritCli, VersionAndHelp) {
  const auto v = run_bin("coverit", "--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.out.find("coverit 0."), std::string::npos) << v.out;
  const auto h = run_bin("coverit", "info --help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("--size-mm"), std::string::npos);
  EXPECT_NE(h.out.find("--unit"), std::string::npos);
  for (const char* prog : {"coveritd", "coverit-sim"}) {
    EXPECT_EQ(run_bin(prog, "--version").exit_code, 0) << prog;
    EXPECT_EQ(run_bin(prog, "--help").exit_code, 0) << prog;
  }
}

TEST(CoveritCli, UsageErrorsExitTwo) {
  EXPECT_EQ(run_bin("coverit", "").exit_code, 2);
  EXPECT_EQ(run_bin("coverit", "frobnicate").exit_code, 2);
  EXPECT_EQ(run_bin("coverit", "info").exit_code, 2);
  EXPECT_EQ(run_bin("coverit", "info a.stl --no-such-flag").exit_code, 2);
  EXPECT_EQ(run_bin("coverit", "info a.stl --size-mm abc").exit_code, 2);
}

TEST(CoveritCli, BadOptionValuesExitOneNamingTheOption) {
  const auto dir = test::temp_dir();
  save_mesh(test::unit_cube(), dir / "c.off");
  const auto u = run_bin("coverit", "info " + q(dir / "c.off") + " --unit furlong");
  EXPECT_EQ(u.exit_code, 1);
  EXPECT_NE(u.err.find("--unit"), std::string::npos) << u.err;
  const auto s = run_bin("coverit", "info " + q(dir / "c.off") + " --size-mm -4");
  EXPECT_EQ(s.exit_code, 1);
  EXPECT_NE(s.err.find("--size-mm"), std::string::npos) << s.err;
}

TEST(CoveritCli, InfoJsonOnTheBunny) {
  const auto r = run_bin("coverit", "info " + q(test::mesh_path("bunny.obj")) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["faces"], 3674);
  EXPECT_EQ(j["vertices"], 1839);
  EXPECT_EQ(j["closed"], true);
  EXPECT_EQ(j["non_manifold_edges"], 0);
  EXPECT_EQ(j["components"], 1);
  EXPECT_EQ(j["boundary_loops"], 0);
  EXPECT_EQ(j["self_intersections"], 0);
  EXPECT_EQ(j["degenerate_faces"], 0);
  for (const char* k : {"faces", "vertices", "components", "boundary_loops", "non_manifold_edges",
                        "degenerate_faces", "self_intersections", "closed", "bbox_mm"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["bbox_mm"]["size"].size(), 3u);
}

TEST(CoveritCli, SizeMmScalesTheReport) {
  const auto r = run_bin("coverit", "info " + q(test::mesh_path("bunny.obj")) + " --json --size-mm 150");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& s = j["bbox_mm"]["size"];
  const double largest = std::max({s[0].get<double>(), s[1].get<double>(), s[2].get<double>()});
  EXPECT_NEAR(largest, 150.0, 1e-9);
}

TEST(CoveritCli, VerbosePrintsLoadTime) {
  const auto r = run_bin("coverit", "--verbose info " + q(test::mesh_path("cgal/bunny00.off")) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("75408 faces"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" ms"), std::string::npos) << r.err;
}

// The broken-file corpus: each gives exit code 1 and a message naming the file and the
// fault, quickly, without a crash (the ASan build runs this too).
TEST(CoveritCli, BrokenCorpusExitsOneWithClearMessage) {
  const auto dir = test::temp_dir();
  for (const test::BrokenCase& c : test::broken_corpus()) {
    const auto p = dir / c.file;
    write_bytes(p, c.bytes);
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = run_bin("coverit", "info " + q(p) + " --json");
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.exit_code, 1) << c.file << ": " << r.err;
    EXPECT_NE(r.err.find(c.file), std::string::npos) << c.file << ": " << r.err;
    std::string lower = r.err;
    for (char& ch : lower) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    // The fault word must be in the message itself, not only in the file name.
    const std::string message = lower.substr(lower.find(c.file) + c.file.size());
    EXPECT_NE(message.find(c.fault), std::string::npos) << c.file << ": " << r.err;
    EXPECT_LT(s, 10.0) << c.file;  // a hang shows here; the 1 s figure is bench/broken_corpus's
  }
}

TEST(CoveritCli, NonManifoldFanIsReportedNotRefused) {
  const auto dir = test::temp_dir();
  // Three triangles on one edge (0-1): a non-manifold fan.
  write_bytes(dir / "fan.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
  const auto r = run_bin("coverit", "info " + q(dir / "fan.obj") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["non_manifold_edges"], 1);
  EXPECT_EQ(j["closed"], false);
}

TEST(CoveritCli, ConvertRepairsAndWritesEveryFormat) {
  const auto dir = test::temp_dir();
  Mesh m = test::unit_cube();
  std::swap(m.faces[3][1], m.faces[3][2]);  // one flipped face
  save_mesh(m, dir / "flipped.off");
  for (const char* ext : {"stl", "obj", "off", "ply", "3mf"}) {
    const auto out = dir / (std::string("fixed.") + ext);
    const auto r = run_bin("coverit", "convert " + q(dir / "flipped.off") + " " + q(out) + " --repair");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto info = run_bin("coverit", "info " + q(out) + " --json");
    ASSERT_EQ(info.exit_code, 0) << info.err;
    const auto j = nlohmann::json::parse(info.out);
    EXPECT_EQ(j["orientation_conflicts"], 0) << ext;
    EXPECT_EQ(j["closed"], true) << ext;
    EXPECT_NEAR(j["volume_mm3"].get<double>(), 1.0, 1e-6) << ext;
  }
}
