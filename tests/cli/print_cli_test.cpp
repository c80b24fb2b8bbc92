// `coverit print FILE.gcode`: on the in-process simulator (sim:PROFILE), and killed with
// SIGKILL mid-print then resumed from its journal on a printer simulator that kept running:
// the executed path from the resumed layer on equals the file's.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "devices/driver/print_journal.hpp"
#include "simulators/marlin_sim.hpp"
#include "tests/support/test_support.hpp"

extern char** environ;

using namespace coverit;
using namespace coverit::devices;
using namespace std::chrono_literals;

namespace {

std::filesystem::path tmp_dir() {
  auto d = std::filesystem::temp_directory_path() / ("coverit_print_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

struct Move {
  double x, y, z, e;
};

// Layers of short segments; returns the text and the position after every G1/G28.
std::string make_gcode(int layers, int segs, std::vector<Move>& moves) {
  std::string g = "M140 S60\nM104 S210\nM190 S60\nM109 S210\nG90\nM82\nG28\nG92 E0\n";
  moves.push_back({0, 0, 0, 0});
  double e = 0, x = 0, y = 0;
  char buf[128];
  for (int l = 0; l < layers; ++l) {
    const double z = 0.2 * (l + 1);
    std::snprintf(buf, sizeof buf, ";LAYER_CHANGE\nG1 Z%.1f F600\n", z);
    g += buf;
    moves.push_back({x, y, z, e});
    for (int s = 0; s < segs; ++s) {
      const double a = 2 * M_PI * s / segs;
      x = std::round((100 + 25 * std::cos(a)) * 1000) / 1000;
      y = std::round((100 + 25 * std::sin(a)) * 1000) / 1000;
      e = std::round((e + 0.04) * 10000) / 10000;
      std::snprintf(buf, sizeof buf, "G1 X%.3f Y%.3f E%.4f F3000\n", x, y, e);
      g += buf;
      moves.push_back({x, y, z, e});
    }
  }
  g += "M104 S0\nM140 S0\n";
  return g;
}

}  // namespace

TEST(PrintCli, StreamsAGcodeFileOnTheSimulator) {
  const auto dir = tmp_dir();
  std::vector<Move> moves;
  const auto file = dir / "small.gcode";
  std::ofstream(file) << make_gcode(3, 40, moves);
  const auto r = test::run_bin("coverit", "print " + file.string() + " --printer sim:generic-marlin2 --sim-speed 200 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"state\": \"done\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"moves\": " + std::to_string(moves.size())), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"advanced_ok\": true"), std::string::npos) << r.out;
  const auto bad = test::run_bin("coverit", "print " + file.string() + " --printer sim:no-such-printer");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("prusa-mk3s"), std::string::npos) << bad.err;
  std::filesystem::remove_all(dir);
}

TEST(PrintCli, KilledMidPrintResumesFromTheJournal) {
  const auto dir = tmp_dir();
  std::vector<Move> moves;
  const auto file = dir / "job.gcode";
  std::ofstream(file) << make_gcode(12, 120, moves);
  const auto journal = dir / "job.journal.json";
  const auto profile =
      find_printer_profile(std::filesystem::path(COVERIT_TEST_SOURCE_DIR) / "firmware_profiles" / "printers", "prusa-mk3s");
  simulators::MarlinSimOptions so;
  so.speed_factor = 10;
  so.dtr_reset = true;
  auto server = simulators::MarlinSimServer::on_pty(profile, so);
  const std::string printer = "prusa-mk3s@" + server->path();

  const std::string exe = (test::bin_dir() / "coverit").string();
  std::vector<std::string> args = {exe, "print", file.string(), "--printer", printer, "--journal", journal.string(), "--json"};
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  // Kill it once layer 4 has started.
  bool reached = false;
  for (int i = 0; i < 3000 && !reached; ++i) {
    std::this_thread::sleep_for(10ms);
    try {
      reached = read_journal(journal).layer >= 4;
    } catch (const std::exception&) {
    }
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(reached) << "the job never reached layer 4";
  ASSERT_TRUE(WIFSIGNALED(status));
  const PrintJournal j = read_journal(journal);
  EXPECT_EQ(j.status, JournalStatus::Printing);  // what a crash leaves: the job counts as interrupted
  ASSERT_LT(j.layer, 12u);

  // Resume (the printer resets on connect: the preamble heats, homes X/Y, restores E and Z).
  const auto r = test::run_bin("coverit", "print " + file.string() + " --printer " + printer + " --resume " + journal.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.err.find("interrupted"), std::string::npos) << r.err;
  for (int i = 0; i < 3000 && !server->with([](const simulators::MarlinSim& s) { return s.idle(); }); ++i)
    std::this_thread::sleep_for(2ms);
  std::this_thread::sleep_for(20ms);
  const auto got = server->with([](const simulators::MarlinSim& s) { return s.moves(); });
  server->stop();
  EXPECT_EQ(read_journal(journal).status, JournalStatus::Done);

  // The file's moves from the journal's line on.
  const GcodeProgram prog = load_gcode(file);
  std::size_t first = 0;
  for (std::size_t i = 0; i < j.line; ++i) {
    const std::string& c = prog.lines[i].command;
    if (c.rfind("G1 ", 0) == 0 || c.rfind("G28", 0) == 0) ++first;
  }
  const std::size_t tail = moves.size() - first;
  ASSERT_GE(got.size(), tail);
  const std::size_t off = got.size() - tail;
  for (std::size_t i = 0; i < tail; ++i) {
    SCOPED_TRACE("file move " + std::to_string(first + i));
    ASSERT_NEAR(got[off + i].x, moves[first + i].x, 1e-9);
    ASSERT_NEAR(got[off + i].y, moves[first + i].y, 1e-9);
    ASSERT_NEAR(got[off + i].z, moves[first + i].z, 1e-9);
    ASSERT_NEAR(got[off + i].e, moves[first + i].e, 1e-9);
  }
  // Just before the resumed layer: the preamble put the nozzle at the layer's Z with its E.
  ASSERT_GT(off, 0u);
  EXPECT_NEAR(got[off - 1].z, j.state.z, 1e-9);
  EXPECT_NEAR(got[off - 1].e, j.state.e, 1e-9);
  EXPECT_NEAR(got.back().z, 2.4, 1e-9);
  std::filesystem::remove_all(dir);
}
