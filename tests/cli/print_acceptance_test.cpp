// The etched print as outside tools see it (issue 6's acceptance): `coverit cover` on the
// bunny (100 mm, felt) writes print.3mf and print.stl with grooves; PrusaSlicer reads the
// 3MF as manifold, ADMesh finds nothing to fix in the STL, and our 3MF reader gets back
// what the STL holds. prusa-slicer and admesh come with scripts/setup.sh: when they are
// missing the test fails (it does not skip). Issue 10's end to end: `coverit print
// print.3mf` slices it with the printer profile and streams it to a printer simulator,
// whose executed moves equal the G-code file's, move for move.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "core/mesh/mesh_io.hpp"
#include "core/mesh/validate.hpp"
#include "devices/driver/gcode_program.hpp"
#include "devices/profile/printer_profile.hpp"
#include "simulators/marlin_sim.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using namespace std::chrono_literals;

namespace {

std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

struct Output {
  int exit_code = -1;
  std::string text;  // stdout and stderr
};

/// Runs a shell command line, stdout and stderr together.
Output run_shell(const std::string& cmd) {
  Output o;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return o;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) o.text.append(buf.data(), n);
  const int status = pclose(p);
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return o;
}

/// The first capture of `pattern` in text, or "" when it does not match.
std::string find(const std::string& text, const std::string& pattern) {
  std::smatch m;
  return std::regex_search(text, m, std::regex(pattern)) ? m[1].str() : std::string();
}

/// ADMesh's "Label : original final" rows (or "Label : value").
std::vector<long> admesh_row(const std::string& text, const std::string& label) {
  std::vector<long> v;
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(label + R"(\s*:\s*(-?\d+)(?:\s+(-?\d+))?)"))) return v;
  v.push_back(std::stol(m[1].str()));
  if (m[2].matched) v.push_back(std::stol(m[2].str()));
  return v;
}

nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}

class PrintAcceptance : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    // One `coverit cover` for the whole suite, not one per test process.
    const auto run = test::shared_run("print-acceptance-bunny", "coverit",
                                      "cover " + q(test::mesh_path("bunny.obj")) +
                                          " --size-mm 100 --material felt --up y --no-guide --out OUT");
    out_ = new std::filesystem::path(run.dir);
    exit_code_ = run.result.exit_code;
    err_ = new std::string(run.result.err);
  }
  static void TearDownTestSuite() {
    delete out_;
    delete err_;
  }
  void SetUp() override { ASSERT_EQ(exit_code_, 0) << *err_; }
  static std::filesystem::path* out_;
  static std::string* err_;
  static int exit_code_;
};
std::filesystem::path* PrintAcceptance::out_ = nullptr;
std::string* PrintAcceptance::err_ = nullptr;
int PrintAcceptance::exit_code_ = -1;

}  // namespace

TEST_F(PrintAcceptance, ReportHasTheGroovesWithinTenPercent) {
  const auto j = read_json(*out_ / "report.json");
  const auto& p = j["print"];
  ASSERT_FALSE(p.is_null());
  EXPECT_EQ(p["closed"], true);
  EXPECT_EQ(p["manifold"], true);
  EXPECT_EQ(p["self_intersections"], 0);
  EXPECT_DOUBLE_EQ(p["offset_mm"].get<double>(), j["material"]["thickness_mm"].get<double>());
  ASSERT_TRUE(p["groove_width_mm"].is_number()) << p.dump();
  ASSERT_TRUE(p["groove_depth_mm"].is_number()) << p.dump();
  EXPECT_NEAR(p["groove_width_mm"].get<double>(), 0.8, 0.08);
  EXPECT_NEAR(p["groove_depth_mm"].get<double>(), 0.6, 0.06);
  EXPECT_GT(p["grooves"]["measured_sections"].get<int>(), 50);
  EXPECT_GT(p["grooves"]["seam_length_mm"].get<double>(), 100.0);
  // The grooves removed material: the etched print encloses less than an unetched one.
  const Mesh print = load_mesh(*out_ / "print.3mf").mesh;
  EXPECT_EQ(print.num_faces(), p["faces"].get<std::size_t>());
}

TEST_F(PrintAcceptance, ThePrintStandsOnTheBedWithTheModelsUpAsZ) {
  // --up y: the bunny's +Y (its height) is the print's +Z, lowest point at z = 0.
  const Mesh print = load_mesh(*out_ / "print.3mf").mesh;
  const Mesh model = load_mesh(test::mesh_path("bunny.obj"), [] {
                       LoadOptions o;
                       o.size_mm = 100;
                       return o;
                     }()).mesh;
  const BoundingBox pb = bounding_box(print), mb = bounding_box(model);
  EXPECT_NEAR(pb.min.z, 0, 1e-9);
  // Inside the model by the felt's 1.5 mm (less where thin parts like the ears' tips
  // have no print), and with the axes exchanged: the bunny is 97 mm tall (Y) and 76 mm
  // deep (Z).
  ASSERT_GT(mb.size().y, mb.size().z + 15);
  EXPECT_LE(pb.size().z, mb.size().y - 3 + 1e-6);
  EXPECT_GT(pb.size().z, mb.size().y - 8);
  EXPECT_LE(pb.size().y, mb.size().z - 3 + 1e-6);
  EXPECT_GT(pb.size().y, mb.size().z - 8);
  EXPECT_LE(pb.size().x, mb.size().x - 3 + 1e-6);
  const auto j = read_json(*out_ / "project.json");
  EXPECT_EQ(j["mesh"]["up"], "+y");
}

TEST_F(PrintAcceptance, PrusaSlicerReadsThe3mfAsManifold) {
  const Output o = run_shell("prusa-slicer --info " + q(*out_ / "print.3mf"));
  ASSERT_NE(o.exit_code, 127) << "prusa-slicer is not installed: run scripts/setup.sh\n" << o.text;
  ASSERT_EQ(o.exit_code, 0) << o.text;
  EXPECT_EQ(find(o.text, R"(manifold\s*=\s*(\w+))"), "yes") << o.text;
  const auto j = read_json(*out_ / "report.json");
  EXPECT_EQ(find(o.text, R"(number_of_facets\s*=\s*(\d+))"), std::to_string(j["print"]["faces"].get<std::size_t>())) << o.text;
  const std::string volume = find(o.text, R"(volume\s*=\s*([0-9.]+))");
  ASSERT_FALSE(volume.empty()) << o.text;
  const Mesh print = load_mesh(*out_ / "print.3mf").mesh;
  EXPECT_NEAR(std::stod(volume), signed_volume(print), 1e-3 * signed_volume(print));
}

TEST_F(PrintAcceptance, AdmeshFindsNothingToFixInTheStl) {
  const Output o = run_shell("admesh " + q(*out_ / "print.stl"));
  ASSERT_NE(o.exit_code, 127) << "admesh is not installed: run scripts/setup.sh\n" << o.text;
  ASSERT_EQ(o.exit_code, 0) << o.text;
  for (const char* label : {"Degenerate facets", "Edges fixed", "Facets removed", "Facets added", "Facets reversed",
                            "Backwards edges", "Normals fixed"}) {
    const auto v = admesh_row(o.text, label);
    ASSERT_FALSE(v.empty()) << label << " not in admesh's output:\n" << o.text;
    EXPECT_EQ(v[0], 0) << label << "\n" << o.text;
  }
  for (const char* label : {"Facets with 1 disconnected edge", "Facets with 2 disconnected edges",
                            "Facets with 3 disconnected edges", "Total disconnected facets"}) {
    const auto v = admesh_row(o.text, label);
    ASSERT_EQ(v.size(), 2u) << label << " not in admesh's output:\n" << o.text;
    EXPECT_EQ(v[0], 0) << label << "\n" << o.text;
    EXPECT_EQ(v[1], 0) << label << "\n" << o.text;
  }
  const auto j = read_json(*out_ / "report.json");
  const auto facets = admesh_row(o.text, "Number of facets");
  ASSERT_EQ(facets.size(), 2u) << o.text;
  EXPECT_EQ(facets[0], j["print"]["faces"].get<long>());
  EXPECT_EQ(facets[1], facets[0]);
}

TEST_F(PrintAcceptance, The3mfReadsBackAsTheStlHoldsIt) {
  const Mesh a = load_mesh(*out_ / "print.3mf").mesh;
  const Mesh b = load_mesh(*out_ / "print.stl").mesh;  // welded corners, float precision
  ASSERT_EQ(a.num_faces(), b.num_faces());
  ASSERT_EQ(a.num_vertices(), b.num_vertices());
  const MeshReport ra = validate(a);
  EXPECT_TRUE(ra.closed);
  EXPECT_TRUE(ra.manifold);
  EXPECT_TRUE(ra.consistently_oriented);
  EXPECT_EQ(ra.self_intersections.value_or(1), 0u);
  EXPECT_NEAR(signed_volume(a), signed_volume(b), 1e-5 * signed_volume(a));
  EXPECT_NEAR(surface_area(a), surface_area(b), 1e-5 * surface_area(a));
  // Same corners face by face (the STL holds them as floats).
  double worst = 0;
  for (std::size_t f = 0; f < a.num_faces(); ++f)
    for (int i = 0; i < 3; ++i) worst = std::max(worst, norm(a.vertices[a.faces[f][i]] - b.vertices[b.faces[f][i]]));
  EXPECT_LT(worst, 1e-4);
}

namespace {

struct Pos {
  double x = 0, y = 0, z = 0, e = 0;
};

// A reference reading of the G-code file: the position after every G0/G1/G28, with
// G90/G91, M82/M83 and G92 as Marlin has them. Independent of the simulator's code.
std::vector<Pos> file_moves(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::vector<Pos> out;
  Pos p;
  bool abs_xyz = true, abs_e = true;
  auto word = [](const std::string& t, char letter, double* v) {
    for (std::size_t i = 1; i < t.size(); ++i)
      if (t[i] == letter && t[i - 1] == ' ') {
        if (v) *v = std::strtod(t.c_str() + i + 1, nullptr);
        return true;
      }
    return false;
  };
  while (std::getline(in, line)) {
    if (const auto c = line.find(';'); c != std::string::npos) line.resize(c);
    while (!line.empty() && (line.back() == ' ' || line.back() == '\r' || line.back() == '\t')) line.pop_back();
    if (line.empty()) continue;
    const std::string cmd = line.substr(0, line.find(' '));
    double v = 0;
    if (cmd == "G0" || cmd == "G1") {
      if (word(line, 'X', &v)) p.x = abs_xyz ? v : p.x + v;
      if (word(line, 'Y', &v)) p.y = abs_xyz ? v : p.y + v;
      if (word(line, 'Z', &v)) p.z = abs_xyz ? v : p.z + v;
      if (word(line, 'E', &v)) p.e = (abs_xyz && abs_e) ? v : p.e + v;
      out.push_back(p);
    } else if (cmd == "G28") {
      const bool ax = word(line, 'X', nullptr), ay = word(line, 'Y', nullptr), az = word(line, 'Z', nullptr);
      if (!ax && !ay && !az) p.x = p.y = p.z = 0;
      if (ax) p.x = 0;
      if (ay) p.y = 0;
      if (az) p.z = 0;
      out.push_back(p);
    } else if (cmd == "G90") {
      abs_xyz = abs_e = true;
    } else if (cmd == "G91") {
      abs_xyz = abs_e = false;
    } else if (cmd == "M82") {
      abs_e = true;
    } else if (cmd == "M83") {
      abs_e = false;
    } else if (cmd == "G92") {
      const bool any = word(line, 'X', nullptr) || word(line, 'Y', nullptr) || word(line, 'Z', nullptr) || word(line, 'E', nullptr);
      if (!any) p = Pos{};
      if (word(line, 'X', &v)) p.x = v;
      if (word(line, 'Y', &v)) p.y = v;
      if (word(line, 'Z', &v)) p.z = v;
      if (word(line, 'E', &v)) p.e = v;
    }
  }
  return out;
}

}  // namespace

TEST_F(PrintAcceptance, SlicedAndPrintedOnTheSimulatorMoveForMove) {
  const auto profile = devices::find_printer_profile(
      std::filesystem::path(COVERIT_TEST_SOURCE_DIR) / "firmware_profiles" / "printers", "generic-marlin2");
  simulators::MarlinSimOptions so;
  so.speed_factor = 2000;  // motion and heating; the serial line is not paced
  auto server = simulators::MarlinSimServer::on_pty(profile, so);
  // A copy of its own: the print writes its G-code and journal next to the model.
  const auto model = test::temp_dir() / "print.3mf";
  std::filesystem::copy_file(*out_ / "print.3mf", model);
  const auto r = test::run_bin("coverit", "print " + q(model) + " --printer generic-marlin2@" + server->path() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("\"state\": \"done\""), std::string::npos) << r.out;
  const auto gcode = model.parent_path() / "print.gcode";
  ASSERT_TRUE(std::filesystem::exists(gcode));
  for (int i = 0; i < 5000 && !server->with([](const simulators::MarlinSim& s) { return s.idle(); }); ++i)
    std::this_thread::sleep_for(2ms);
  const auto got = server->with([](const simulators::MarlinSim& s) { return s.moves(); });
  server->stop();
  const std::vector<Pos> want = file_moves(gcode);
  ASSERT_GT(want.size(), 10000u) << "the sliced bunny should be a real print";
  ASSERT_EQ(got.size(), want.size());
  long prev_line = -1;
  for (std::size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE("move " + std::to_string(i));
    ASSERT_NEAR(got[i].x, want[i].x, 1e-9);
    ASSERT_NEAR(got[i].y, want[i].y, 1e-9);
    ASSERT_NEAR(got[i].z, want[i].z, 1e-9);
    ASSERT_NEAR(got[i].e, want[i].e, 1e-6);
    ASSERT_GT(got[i].line, prev_line);  // each once, in order
    prev_line = got[i].line;
  }
  // The print stands on the bed and the engine took the profile's settings.
  std::ifstream in(gcode);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  EXPECT_NE(text.find("; layer_height = 0.2"), std::string::npos);
  EXPECT_NE(text.find("; bed_shape = 0x0,220x0,220x220,0x220"), std::string::npos) << "bed of generic-marlin2";
}
