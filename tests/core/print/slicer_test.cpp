// slice(): PrusaSlicer as a subprocess. These tests need prusa-slicer (scripts/setup.sh
// installs it) and fail, not skip, without it. Fake engines (shell scripts) stand in
// for the engine's failures: a hang, a crash by signal, an error exit.
#include "core/print/slicer.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <thread>

#include "core/common/subprocess.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/print/offset.hpp"
#include "core/print/primitives.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A script that plays the engine.
fs::path fake_engine(const fs::path& dir, const std::string& body) {
  const fs::path p = dir / "fake-prusa-slicer";
  std::ofstream(p) << "#!/bin/sh\n" << body << "\n";
  ::chmod(p.c_str(), 0755);
  return p;
}

fs::path cube_file(const fs::path& dir, const std::string& name, Vec3 size) {
  const fs::path p = dir / name;
  save_mesh(box_mesh({0, 0, 0}, size, 2), p);
  return p;
}

// True while pid is a live (not zombie) process.
bool alive(long pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  if (!stat) return false;
  std::string s;
  std::getline(stat, s);
  const auto close = s.rfind(')');
  return close != std::string::npos && close + 2 < s.size() && s[close + 2] != 'Z';
}

SliceOptions with_engine(const fs::path& engine, double timeout_s = 300) {
  SliceOptions o;
  o.engine = engine;
  o.timeout_s = timeout_s;
  return o;
}

template <class F>
SliceError slice_error(F&& f) {
  try {
    f();
  } catch (const SliceError& e) {
    return e;
  }
  ADD_FAILURE() << "no SliceError thrown";
  return SliceError(SliceErrorKind::EngineFailed, "none");
}

// Z values of every G0/G1 move that sets Z.
std::set<long> z_moves_um(const std::string& gcode) {
  std::set<long> zs;
  std::istringstream in(gcode);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("G1 ", 0) != 0 && line.rfind("G0 ", 0) != 0) continue;
    const auto at = line.find(" Z");
    if (at == std::string::npos) continue;
    zs.insert(std::lround(std::strtod(line.c_str() + at + 2, nullptr) * 1000));
  }
  return zs;
}

}  // namespace

TEST(SlicerEngine, IsInstalledAndRunsHeadless) {
  const fs::path engine = find_on_path("prusa-slicer");
  ASSERT_FALSE(engine.empty()) << "prusa-slicer is not installed: run scripts/setup.sh "
                                  "(apt-get install --no-install-recommends prusa-slicer)";
  std::string out;
  SubprocessOptions o;
  o.timeout_s = 60;
  o.unset_env = {"DISPLAY", "WAYLAND_DISPLAY"};
  o.on_line = [&](std::string_view l, bool) { out += std::string(l) + "\n"; };
  const SubprocessResult r = run_subprocess({engine.string(), "--help"}, o);
  EXPECT_EQ(r.end, SubprocessEnd::Exited);
  EXPECT_EQ(r.exit_code, 0) << out;
  EXPECT_NE(out.find("--export-gcode"), std::string::npos) << out;
}

TEST(SlicerConfig, WritesEverySettingLocaleFree) {
  SlicerSettings s;
  s.bed_x_mm = 250;
  s.bed_y_mm = 210;
  s.max_height_mm = 205.5;
  s.origin_mm = std::pair{10.0, 5.0};
  s.layer_height_mm = 0.15;
  s.infill_percent = 12.5;
  s.infill_pattern = InfillPattern::Cubic;
  s.flavour = FirmwareFlavour::Marlin;
  s.start_gcode = "G28 ; home\nM117 a\\b\r\n";
  s.extra_engine_options = {{"gcode_label_objects", "1"}};
  const std::string ini = prusa_slicer_config(s);
  EXPECT_NE(ini.find("\nbed_shape = -10x-5,240x-5,240x205,-10x205\n"), std::string::npos) << ini;
  EXPECT_NE(ini.find("\nmax_print_height = 205.5\n"), std::string::npos);
  EXPECT_NE(ini.find("\nlayer_height = 0.15\n"), std::string::npos);
  EXPECT_NE(ini.find("\nfill_density = 12.5%\n"), std::string::npos);
  EXPECT_NE(ini.find("\nfill_pattern = cubic\n"), std::string::npos);
  EXPECT_NE(ini.find("\ngcode_flavor = marlin\n"), std::string::npos);
  EXPECT_NE(ini.find("\nstart_gcode = G28 ; home\\nM117 a\\\\b\\n\n"), std::string::npos) << ini;
  EXPECT_NE(ini.find("\ngcode_label_objects = 1\n"), std::string::npos);
  EXPECT_EQ(ini.find(','), ini.find("bed_shape = ") + 18) << "no decimal commas";

  SlicerSettings round;
  round.bed_shape = BedShape::Circle;
  round.bed_x_mm = 180;
  const std::string r = prusa_slicer_config(round);
  EXPECT_NE(r.find("\nbed_shape = 90x0,"), std::string::npos) << r;  // origin at the centre
}

TEST(SlicerConfig, BadSettingsNameTheField) {
  auto expect_field = [](const SlicerSettings& s, const std::string& field) {
    try {
      validate(s);
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const UserError& e) {
      EXPECT_NE(std::string(e.what()).find("SlicerSettings." + field), std::string::npos) << e.what();
    }
  };
  SlicerSettings s;
  s.layer_height_mm = 0;
  expect_field(s, "layer_height_mm");
  s = {};
  s.layer_height_mm = 0.6;  // thicker than the 0.4 mm nozzle
  expect_field(s, "layer_height_mm");
  s = {};
  s.bed_x_mm = std::nan("");
  expect_field(s, "bed_x_mm");
  s = {};
  s.infill_percent = 120;
  expect_field(s, "infill_percent");
  s = {};
  s.extra_engine_options = {{"bad key", "1"}};
  expect_field(s, "extra_engine_options");
  s = {};
  s.extra_engine_options = {{"notes", "two\nlines"}};
  expect_field(s, "extra_engine_options");
  EXPECT_NO_THROW(validate(SlicerSettings{}));
  EXPECT_EQ(parse_infill_pattern(to_string(InfillPattern::AdaptiveCubic)), InfillPattern::AdaptiveCubic);
  EXPECT_EQ(parse_firmware_flavour("marlin2"), FirmwareFlavour::Marlin2);
  EXPECT_FALSE(parse_firmware_flavour("klipper"));
}

TEST(SlicerGcode, ParsesTheEngineDurations) {
  EXPECT_EQ(parse_engine_duration("13m 45s"), 13 * 60 + 45);
  EXPECT_EQ(parse_engine_duration("1d 2h 3m 4s"), 86400 + 7200 + 180 + 4);
  EXPECT_EQ(parse_engine_duration("59s"), 59);
  EXPECT_FALSE(parse_engine_duration(""));
  EXPECT_FALSE(parse_engine_duration("13 minutes"));
  EXPECT_FALSE(parse_engine_duration("5x"));
}

TEST(SlicerGcode, ReadsStatisticsFromComments) {
  const auto dir = test::temp_dir();
  std::ofstream(dir / "a.gcode") << "; generated by PrusaSlicer 9.9.9 on 2030-01-01 at 00:00:00 UTC\n"
                                    ";LAYER_CHANGE\n;Z:0.3\nG1 Z.3\n;LAYER_CHANGE\n;Z:0.5\nG1 Z.5\n"
                                    "; filament used [mm] = 12.5\n; filament used [cm3] = 0.03\n"
                                    "; total filament used [g] = 0.04\n"
                                    "; estimated printing time (normal mode) = 1h 1s\n";
  const GcodeStats st = read_gcode_stats(dir / "a.gcode");
  EXPECT_EQ(st.engine_version, "PrusaSlicer 9.9.9");
  EXPECT_EQ(st.layer_count, 2u);
  ASSERT_EQ(st.layer_z_mm.size(), 2u);
  EXPECT_DOUBLE_EQ(st.layer_z_mm[1], 0.5);
  EXPECT_EQ(st.filament_mm, 12.5);
  EXPECT_EQ(st.filament_cm3, 0.03);
  EXPECT_EQ(st.filament_g, 0.04);
  EXPECT_EQ(st.estimated_time_s, 3601);
  EXPECT_FALSE(st.estimated_time_silent_s);
  EXPECT_EQ(st.lines, 11u);
  EXPECT_THROW(read_gcode_stats(dir / "missing.gcode"), UserError);
}

TEST(Slicer, SlicesACubeAtTheRequestedLayersAndTemperatures) {
  const auto dir = test::temp_dir();
  const fs::path model = cube_file(dir, "cube.3mf", {20, 20, 15.05});
  SlicerSettings s;
  s.layer_height_mm = 0.15;
  s.first_layer_height_mm = 0.2;
  s.first_layer_nozzle_temp_c = 217;
  s.nozzle_temp_c = 206;
  s.first_layer_bed_temp_c = 63;
  s.bed_temp_c = 57;
  SliceOptions o;
  o.output = dir / "out" / "cube.gcode";
  std::vector<double> fractions;
  o.progress = [&](std::string_view, double f) {
    fractions.push_back(f);
    return true;
  };
  const SliceResult r = slice(model, s, o);
  ASSERT_TRUE(fs::is_regular_file(o.output));
  EXPECT_EQ(r.gcode, o.output);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "out"), fs::directory_iterator{}), 1) << "only the G-code";
  EXPECT_EQ(r.engine_version.rfind("PrusaSlicer", 0), 0u) << r.engine_version;

  // Layers: the first at its height, then every layer height, up to the top.
  ASSERT_EQ(r.layer_count, r.layer_z_mm.size());
  ASSERT_GT(r.layer_count, 90u);
  EXPECT_NEAR(r.layer_z_mm.front(), 0.2, 1e-6);
  for (std::size_t i = 1; i < r.layer_z_mm.size(); ++i) EXPECT_NEAR(r.layer_z_mm[i] - r.layer_z_mm[i - 1], 0.15, 1e-4) << "layer " << i;
  EXPECT_NEAR(r.layer_z_mm.back(), 15.05, 0.15);
  const std::string g = slurp(o.output);
  const std::set<long> zs = z_moves_um(g);
  for (double z : r.layer_z_mm) EXPECT_TRUE(zs.count(std::lround(z * 1000))) << "no move to layer Z " << z;

  // Temperatures: first layer values before the first layer, the others after it.
  const auto first_layer = g.find(";LAYER_CHANGE");
  const auto second_layer = g.find(";LAYER_CHANGE", first_layer + 1);
  ASSERT_NE(second_layer, std::string::npos);
  const std::string head = g.substr(0, first_layer);
  EXPECT_NE(head.find("M109 S217"), std::string::npos) << head;
  EXPECT_NE(head.find("M190 S63"), std::string::npos) << head;
  const std::string rest = g.substr(second_layer);
  EXPECT_NE(rest.find("M104 S206"), std::string::npos);
  EXPECT_NE(rest.find("M140 S57"), std::string::npos);

  // What the engine estimated, consistent with itself.
  EXPECT_GT(r.estimated_time_s, 0);
  EXPECT_GT(r.filament_mm, 0);
  EXPECT_GT(r.filament_cm3, 0);
  EXPECT_GT(r.filament_g, 0);
  const double area_mm2 = std::numbers::pi * 1.75 * 1.75 / 4;
  EXPECT_NEAR(r.filament_cm3, r.filament_mm * area_mm2 / 1000, 0.01);
  EXPECT_NEAR(r.filament_g, r.filament_cm3 * s.filament_density_g_cm3, 0.02);
  EXPECT_GT(r.gcode_lines, 1000u);

  // Progress: engine stages, never backwards, ending at 1.
  ASSERT_GE(fractions.size(), 4u);
  for (std::size_t i = 1; i < fractions.size(); ++i) EXPECT_GE(fractions[i], fractions[i - 1]);
  EXPECT_EQ(fractions.back(), 1.0);
}

TEST(Slicer, StlAndOtherFormatsSliceTheSameLayers) {
  const auto dir = test::temp_dir();
  SlicerSettings s;
  s.layer_height_mm = 0.3;
  const SliceResult a = slice(cube_file(dir, "c.stl", {12, 12, 6}), s);
  EXPECT_EQ(a.gcode, dir / "c.gcode");  // default output: next to the model
  const SliceResult b = slice(cube_file(dir, "c.off", {12, 12, 6}), s, [&] {
    SliceOptions o;
    o.output = dir / "off.gcode";
    return o;
  }());
  EXPECT_EQ(a.layer_count, b.layer_count);
  EXPECT_NEAR(a.layer_z_mm.back(), 6, 0.3);
  EXPECT_FALSE(b.diagnostics.empty());  // says it converted the OFF file
}

TEST(Slicer, SlicesTheBunnyPrint) {
  // The print of the main job: the bunny at 100 mm, offset inward by 1.5 mm of felt,
  // standing on its base (the file is Y-up).
  LoadOptions lo;
  lo.size_mm = 100;
  const Mesh bunny = load_mesh(test::mesh_path("bunny.obj"), lo).mesh;
  OffsetOptions oo;
  oo.thickness_mm = 1.5;
  oo.voxel_mm = 1.0;
  oo.check_self_intersections = false;
  const OffsetResult print = inward_offset(bunny, oo);
  ASSERT_FALSE(print.mesh.faces.empty());
  const auto dir = test::temp_dir();
  save_mesh(print.mesh, dir / "bunny-print.3mf");
  SlicerSettings s;
  s.layer_height_mm = 0.3;
  s.first_layer_height_mm = 0.3;
  SliceOptions o;
  o.up = UpAxis::Y;
  const SliceResult r = slice(dir / "bunny-print.3mf", s, o);
  const double height = bounding_box(print.mesh).size().y;  // Y is up in the file
  EXPECT_NEAR(r.model_bbox.size().z, height, 1e-9);
  // Layers every 0.3 mm from the first to the last; the last within the ear tips, whose
  // last millimetre is thinner than a line and prints nothing.
  ASSERT_EQ(r.layer_count, r.layer_z_mm.size());
  for (std::size_t i = 1; i < r.layer_z_mm.size(); ++i) EXPECT_NEAR(r.layer_z_mm[i] - r.layer_z_mm[i - 1], 0.3, 1e-4) << i;
  EXPECT_LE(r.layer_z_mm.back(), height + 0.3);
  EXPECT_GE(r.layer_z_mm.back(), height - 2.0);
  EXPECT_GT(r.estimated_time_s, 600);
  EXPECT_GT(r.filament_g, 5);
}

TEST(Slicer, MissingEngineSaysHowToInstallIt) {
  const auto dir = test::temp_dir();
  const fs::path model = cube_file(dir, "c.stl", {10, 10, 10});
  const std::string hint = "apt-get install --no-install-recommends prusa-slicer";
  {
    const SliceError e = slice_error([&] { slice(model, {}, with_engine("/nonexistent/prusa-slicer")); });
    EXPECT_EQ(e.kind(), SliceErrorKind::EngineMissing);
    EXPECT_NE(std::string(e.what()).find(hint), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/nonexistent/prusa-slicer"), std::string::npos) << e.what();
  }
  const std::string old_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("COVERIT_PRUSA_SLICER", (dir / "nothing-here").c_str(), 1);
  const SliceError env = slice_error([&] { slice(model, {}); });
  ::unsetenv("COVERIT_PRUSA_SLICER");
  EXPECT_EQ(env.kind(), SliceErrorKind::EngineMissing);
  EXPECT_NE(std::string(env.what()).find("COVERIT_PRUSA_SLICER"), std::string::npos) << env.what();
  ::setenv("PATH", dir.c_str(), 1);
  const SliceError path = slice_error([&] { slice(model, {}); });
  ::setenv("PATH", old_path.c_str(), 1);
  EXPECT_EQ(path.kind(), SliceErrorKind::EngineMissing);
  EXPECT_NE(std::string(path.what()).find(hint), std::string::npos) << path.what();
  EXPECT_FALSE(fs::exists(dir / "c.gcode"));
}

TEST(Slicer, ModelLargerThanTheBedIsRefused) {
  const auto dir = test::temp_dir();
  SlicerSettings s;
  s.bed_x_mm = 120;
  s.bed_y_mm = 100;
  s.max_height_mm = 50;
  const SliceError wide = slice_error([&] { slice(cube_file(dir, "wide.stl", {130, 20, 10}), s); });
  EXPECT_EQ(wide.kind(), SliceErrorKind::TooLarge);
  EXPECT_NE(std::string(wide.what()).find("wide.stl"), std::string::npos) << wide.what();
  EXPECT_NE(std::string(wide.what()).find("130.0 x 20.0 x 10.0 mm"), std::string::npos) << wide.what();
  EXPECT_NE(std::string(wide.what()).find("larger than the printer"), std::string::npos) << wide.what();
  const SliceError tall = slice_error([&] { slice(cube_file(dir, "tall.stl", {20, 20, 60}), s); });
  EXPECT_EQ(tall.kind(), SliceErrorKind::TooLarge);
  // Without our check the engine's own verdict is recognised.
  const SliceError engine = slice_error([&] { SliceOptions o;
    o.check_fit = false;
    slice(dir / "wide.stl", s, o);; });
  EXPECT_EQ(engine.kind(), SliceErrorKind::TooLarge) << engine.what();
  EXPECT_NE(std::string(engine.what()).find("could not fit on the bed"), std::string::npos) << engine.what();
  EXPECT_FALSE(fs::exists(dir / "wide.gcode"));
}

TEST(Slicer, BadModelsAreNamed) {
  const auto dir = test::temp_dir();
  const SliceError missing = slice_error([&] { slice(dir / "none.stl", {}); });
  EXPECT_EQ(missing.kind(), SliceErrorKind::BadModel);
  EXPECT_NE(std::string(missing.what()).find("none.stl"), std::string::npos);
  std::ofstream(dir / "junk.stl") << "this is not a mesh";
  const SliceError junk = slice_error([&] { slice(dir / "junk.stl", {}); });
  EXPECT_EQ(junk.kind(), SliceErrorKind::BadModel);
  EXPECT_NE(std::string(junk.what()).find("junk.stl"), std::string::npos) << junk.what();
  // An octahedron on its tip: nothing to print on the first layer (the engine refuses).
  Mesh tip;
  tip.vertices = {{0, 0, 0}, {10, 0, 10}, {0, 10, 10}, {-10, 0, 10}, {0, -10, 10}, {0, 0, 20}};
  tip.faces = {{0, 2, 1}, {0, 3, 2}, {0, 4, 3}, {0, 1, 4}, {5, 1, 2}, {5, 2, 3}, {5, 3, 4}, {5, 4, 1}};
  save_mesh(tip, dir / "tip.stl");
  const SliceError first = slice_error([&] { slice(dir / "tip.stl", {}); });
  EXPECT_EQ(first.kind(), SliceErrorKind::BadModel) << first.what();
  EXPECT_NE(std::string(first.what()).find("first layer"), std::string::npos) << first.what();
}

TEST(Slicer, HangingEngineTimesOutAndLeavesNoProcess) {
  const auto dir = test::temp_dir();
  const fs::path model = cube_file(dir, "c.stl", {10, 10, 10});
  // The engine and a child of its own, both recorded, both hanging.
  const fs::path engine = fake_engine(dir, "echo $$ > '" + (dir / "pids").string() + "'\nsleep 60 &\necho $! >> '" +
                                               (dir / "pids").string() + "'\necho '10 => Processing triangulated mesh'\nwait");
  const auto t0 = std::chrono::steady_clock::now();
  const SliceError e = slice_error([&] { slice(model, {}, with_engine(engine, 1)); });
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(e.kind(), SliceErrorKind::Timeout);
  EXPECT_NE(std::string(e.what()).find("timeout of 1 s"), std::string::npos) << e.what();
  EXPECT_GE(took, 1.0);
  EXPECT_LT(took, 30.0) << "the deadline was not kept (the fake engine sleeps 60 s)";
  std::ifstream pids(dir / "pids");
  long pid = 0;
  int n = 0;
  while (pids >> pid) {
    ++n;
    EXPECT_FALSE(alive(pid)) << "process " << pid << " left behind";
  }
  EXPECT_EQ(n, 2);
  EXPECT_FALSE(fs::exists(dir / "c.gcode"));
}

TEST(Slicer, EngineKilledBySignalIsACrash) {
  const auto dir = test::temp_dir();
  const fs::path model = cube_file(dir, "c.stl", {10, 10, 10});
  const fs::path engine = fake_engine(dir, "echo '20 => Generating perimeters'\necho 'about to fail' >&2\nkill -SEGV $$");
  const SliceError e = slice_error([&] { slice(model, {}, with_engine(engine)); });
  EXPECT_EQ(e.kind(), SliceErrorKind::Crashed);
  EXPECT_NE(std::string(e.what()).find("SIGSEGV"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("about to fail"), std::string::npos) << e.what();
  EXPECT_FALSE(fs::exists(dir / "c.gcode"));
}

TEST(Slicer, EngineErrorExitCarriesItsLastLines) {
  const auto dir = test::temp_dir();
  const fs::path model = cube_file(dir, "c.stl", {10, 10, 10});
  const fs::path engine = fake_engine(dir, "for i in 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15; do echo \"line $i\" >&2; done\n"
                                           "echo 'Invalid option: fill_pattern = nonsense' >&2\nexit 3");
  const SliceError e = slice_error([&] { slice(model, {}, with_engine(engine)); });
  EXPECT_EQ(e.kind(), SliceErrorKind::EngineFailed);
  const std::string w = e.what();
  EXPECT_NE(w.find("exit status 3"), std::string::npos) << w;
  EXPECT_NE(w.find("Invalid option: fill_pattern = nonsense"), std::string::npos) << w;
  EXPECT_EQ(w.find("line 1\n"), std::string::npos) << "only the last lines";
  ASSERT_FALSE(e.engine_tail().empty());
  EXPECT_EQ(e.engine_tail().back(), "Invalid option: fill_pattern = nonsense");
  // Exit 0 without a G-code file is a failure too.
  const fs::path quiet = fake_engine(dir, "exit 0");
  EXPECT_EQ(slice_error([&] { slice(model, {}, with_engine(quiet)); }).kind(), SliceErrorKind::EngineFailed);
}

TEST(Slicer, CancelStopsTheEngine) {
  const auto dir = test::temp_dir();
  const fs::path model = cube_file(dir, "c.stl", {10, 10, 10});
  const fs::path engine = fake_engine(dir, "echo $$ > '" + (dir / "pid").string() + "'\necho '10 => Processing'\nexec sleep 60");
  SliceOptions o;
  o.engine = engine;
  o.timeout_s = 120;
  o.progress = [](std::string_view stage, double) { return stage != "Processing"; };
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(slice(model, {}, o), Cancelled);
  std::atomic<bool> stop{false};
  std::thread setter([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    stop = true;
  });
  SliceOptions by_flag = with_engine(engine, 120);
  by_flag.cancel = &stop;
  EXPECT_THROW(slice(model, {}, by_flag), Cancelled);
  setter.join();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 60.0);
  long pid = 0;
  std::ifstream(dir / "pid") >> pid;
  EXPECT_GT(pid, 0);
  EXPECT_FALSE(alive(pid));
}
