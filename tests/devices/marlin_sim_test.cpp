// The Marlin streaming session against the virtual printer on a pty: the executed path
// equals the file line for line; corrupted bytes both ways, a lost ok, a stall, a
// disconnect, a reset and an emergency stop each end as they must.
#include <gtest/gtest.h>

#include <span>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <thread>

#include "devices/driver/marlin_driver.hpp"
#include "devices/transport/transport.hpp"
#include "simulators/marlin_sim.hpp"

using namespace coverit;
using namespace coverit::devices;
using namespace coverit::simulators;
using namespace std::chrono_literals;

namespace {

PrinterProfile printer(const char* id) {
  return find_printer_profile(std::filesystem::path(COVERIT_TEST_SOURCE_DIR) / "firmware_profiles" / "printers", id);
}

struct Expected {
  double x, y, z, e;
};

// Layers of short segments around a square, absolute E, PrusaSlicer layer marks.
struct TestPrint {
  std::string text;
  std::vector<Expected> moves;  // every G0/G1/G28 in order, position after it
};

std::string num(double v) {
  std::ostringstream o;
  o.imbue(std::locale::classic());
  o.precision(4);
  o << std::fixed << v;
  return o.str();
}

TestPrint make_print(int layers, int segments_per_layer) {
  TestPrint p;
  std::string& g = p.text;
  g += "; coverit test print\nM140 S60\nM104 S210\nM190 S60\nM109 S210\nG90\nM82\nG28\n";
  p.moves.push_back({0, 0, 0, 0});
  g += "G92 E0\n";
  double e = 0, x = 0, y = 0;
  for (int l = 0; l < layers; ++l) {
    const double z = 0.2 * (l + 1);
    g += ";LAYER_CHANGE\n;Z:" + num(z) + "\nG1 Z" + num(z) + " F600\n";
    p.moves.push_back({x, y, z, e});
    if (l == 1) g += "M106 S255\n";
    for (int s = 0; s < segments_per_layer; ++s) {
      const double a = 2 * M_PI * s / segments_per_layer;
      const double nx = std::round((100 + 30 * std::cos(a) + 0.01 * l) * 1000) / 1000;
      const double ny = std::round((100 + 30 * std::sin(a)) * 1000) / 1000;
      e = std::round((e + 0.05) * 10000) / 10000;
      g += "G1 X" + num(nx) + " Y" + num(ny) + " E" + num(e) + (s == 0 ? " F3000" : "") + "\n";
      p.moves.push_back({nx, ny, z, e});
      x = nx, y = ny;
    }
  }
  g += "M107\nM104 S0\nM140 S0\n";
  return p;
}

struct Bench {
  PrinterProfile profile;
  std::unique_ptr<MarlinSimServer> server;
  std::unique_ptr<Transport> link;

  Bench(const char* id, MarlinSimOptions so) : profile(printer(id)) {
    if (so.speed_factor == 1) so.speed_factor = 500;
    so.dtr_reset = profile.serial.dtr_reset;
    server = MarlinSimServer::on_pty(profile, so);
    LineSettings ls;
    ls.baud = 115200;
    link = make_termios_transport(server->path(), ls);
    EXPECT_TRUE(link->open(deadline_in(2s)).ok());
  }
  void wait_idle() {
    for (int i = 0; i < 2000 && !server->with([](const MarlinSim& s) { return s.idle(); }); ++i) std::this_thread::sleep_for(1ms);
    std::this_thread::sleep_for(5ms);  // the last block ends
  }
  // A new session on the link: connect, print the whole program, wait for the last move.
  // Fatal failures end the test (call it inside ASSERT_NO_FATAL_FAILURE).
  void connect_and_print(const GcodeProgram& prog, const MarlinOptions& o, PrintResult& r) {
    MarlinSession s(*link, profile, o);
    ASSERT_EQ(s.connect(deadline_in(10s)), "");
    PrintControl c;
    r = s.print(prog, 0, "", c);
    ASSERT_TRUE(r.ok()) << r.error;
    wait_idle();
  }
  std::vector<ExecutedMove> moves() { return server->with([](const MarlinSim& s) { return s.moves(); }); }
  std::vector<long> executed() { return server->with([](const MarlinSim& s) { return s.executed_lines(); }); }
  MarlinSimStats stats() { return server->with([](const MarlinSim& s) { return s.stats(); }); }
};

MarlinOptions fast_options() {
  MarlinOptions o;
  o.ok_timeout = 250ms;
  o.dead_timeout = 4s;
  o.start_timeout = 3s;
  o.deadline = deadline_in(120s);
  return o;
}

// The simulator's executed moves, from the first one of `first_line` on, equal `want`.
void expect_path(const std::vector<ExecutedMove>& got, const std::vector<Expected>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE("move " + std::to_string(i));
    ASSERT_NEAR(got[i].x, want[i].x, 1e-9);
    ASSERT_NEAR(got[i].y, want[i].y, 1e-9);
    ASSERT_NEAR(got[i].z, want[i].z, 1e-9);
    ASSERT_NEAR(got[i].e, want[i].e, 1e-9);
  }
}

// Every numbered line ran exactly once, in order, from `first` to `last`.
void expect_each_line_once(const std::vector<long>& lines, long first, long last) {
  std::vector<long> job;
  for (long n : lines)
    if (n >= first) job.push_back(n);
  ASSERT_EQ(job.size(), static_cast<std::size_t>(last - first + 1));
  for (std::size_t i = 0; i < job.size(); ++i) ASSERT_EQ(job[i], first + static_cast<long>(i));
}

}  // namespace

TEST(MarlinStreaming, PingPongExecutesTheFileLineForLine) {
  Bench b("prusa-mk3s", {});
  const TestPrint tp = make_print(6, 60);
  const GcodeProgram prog = parse_gcode(tp.text, "square.gcode");
  MarlinSession s(*b.link, b.profile, fast_options());
  ASSERT_EQ(s.connect(deadline_in(10s)), "");
  EXPECT_TRUE(s.info().saw_start);
  EXPECT_FALSE(s.info().advanced_ok);
  EXPECT_NE(s.info().firmware.find("Prusa-Firmware"), std::string::npos);
  EXPECT_TRUE(s.info().missing.empty());
  PrintControl c;
  const PrintResult r = s.print(prog, 0, "", c);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.progress.lines_acked, prog.lines.size());
  EXPECT_EQ(r.progress.layer, 6u);
  b.wait_idle();
  expect_path(b.moves(), tp.moves);
  EXPECT_LE(b.stats().max_queue, 1u);  // ping-pong: never more than one line waiting
}

TEST(MarlinStreaming, AdvancedOkWindowsAndExecutesTheFileLineForLine) {
  Bench b("generic-marlin2", {});
  const TestPrint tp = make_print(6, 60);
  const GcodeProgram prog = parse_gcode(tp.text, "square.gcode");
  MarlinSession s(*b.link, b.profile, fast_options());
  ASSERT_EQ(s.connect(deadline_in(10s)), "");
  EXPECT_TRUE(s.info().advanced_ok);
  PrintControl c;
  const PrintResult r = s.print(prog, 0, "", c);
  ASSERT_TRUE(r.ok()) << r.error;
  b.wait_idle();
  expect_path(b.moves(), tp.moves);
  const auto st = b.stats();
  EXPECT_GT(st.max_queue, 1u);           // lines were in flight together
  EXPECT_EQ(st.overflows, 0u);           // ... never more than the RX ring holds
  EXPECT_LE(st.max_rx_fill, 128u);
}

class Corruption : public ::testing::TestWithParam<const char*> {};

TEST_P(Corruption, OnePercentBothWaysLosesNothingAndRunsNothingTwice) {
  MarlinSimOptions so;
  so.faults.seed = 7;
  so.faults.corrupt_to_printer = 0.01;
  so.faults.corrupt_to_host = 0.01;
  so.speed_factor = 2000;
  Bench b(GetParam(), so);
  const TestPrint tp = make_print(20, 500);  // ~10k lines
  const GcodeProgram prog = parse_gcode(tp.text, "square.gcode");
  MarlinOptions o = fast_options();
  o.ok_timeout = 25ms;  // the simulator runs 2000x: nothing legitimate takes this long without busy:
  MarlinSession s(*b.link, b.profile, o);
  ASSERT_EQ(s.connect(deadline_in(10s)), "");
  PrintControl c;
  const PrintResult r = s.print(prog, 0, "", c);
  ASSERT_TRUE(r.ok()) << r.error;
  b.wait_idle();
  const auto st = b.stats();
  std::printf("%s: %zu lines in %.1f s; bytes corrupted to the printer %zu of %zu, to the host %zu; %zu line errors, %zu resends, %zu nudges, %zu probes\n",
              GetParam(), prog.lines.size(), r.seconds, st.corrupted_in, st.received + st.overflows, st.corrupted_out, st.line_errors,
              r.progress.resends, r.progress.nudges, r.progress.probes);
  EXPECT_GT(st.corrupted_in, 500u);
  EXPECT_GT(st.corrupted_out, 100u);
  EXPECT_GT(r.progress.resends, 100u);
  expect_path(b.moves(), tp.moves);
  const auto ex = b.executed();
  ASSERT_FALSE(ex.empty());
  const long first = 2;  // connect() numbers M110 (0) and M115 (1); the job follows
  const long last = first + static_cast<long>(prog.lines.size()) - 1;
  EXPECT_EQ(ex.back(), last);
  expect_each_line_once(ex, first, last);
}

INSTANTIATE_TEST_SUITE_P(Profiles, Corruption, ::testing::Values("prusa-mk3s", "generic-marlin2"));

// The printer refuses a line and its "Error:"/"Resend:" answer arrives garbled, so all the
// host sees is an unreadable reply (and, on firmware that sends one, an "ok"). At the end
// of a job nothing comes after to expose the gap: the host must make the printer confirm
// its last line instead of taking that "ok" (or the answer to M105) for it.
class GarbledEnd : public ::testing::TestWithParam<const char*> {};

TEST_P(GarbledEnd, LastLinesRefusedWithGarbledAnswersStillRunOnce) {
  const TestPrint tp = make_print(2, 20);
  const GcodeProgram prog = parse_gcode(tp.text, "square.gcode");
  const long first = 2;  // connect() numbers M110 (0) and M115 (1); the job follows
  const long last = first + static_cast<long>(prog.lines.size()) - 1;
  MarlinSimOptions so;
  so.faults.garble_with_reply = {first + 5, last - 1, last};
  Bench b(GetParam(), so);
  PrintResult r;
  ASSERT_NO_FATAL_FAILURE(b.connect_and_print(prog, fast_options(), r));
  EXPECT_GE(r.progress.probes, 1u);
  expect_path(b.moves(), tp.moves);
  const auto ex = b.executed();
  ASSERT_FALSE(ex.empty());
  EXPECT_EQ(ex.back(), last);
  expect_each_line_once(ex, first, last);
  EXPECT_GE(b.stats().line_errors, 3u);
}

INSTANTIATE_TEST_SUITE_P(Profiles, GarbledEnd, ::testing::Values("prusa-mk3s", "generic-marlin2"));

namespace {
// Passes bytes through, but garbles the 'N' of the first line that starts "N1 M115" (the
// connect handshake's second line), so the printer takes it unnumbered and acknowledges it.
class GarbleHandshake : public Transport {
public:
  explicit GarbleHandshake(Transport& t) : t_(t) {}
  IoStatus open(Deadline d) override { return t_.open(d); }
  IoStatus close(Deadline d) override { return t_.close(d); }
  IoStatus write(std::span<const std::uint8_t> data, Deadline d) override {
    std::string s(reinterpret_cast<const char*>(data.data()), data.size());
    if (!done_ && s.rfind("N1 M115", 0) == 0) {
      s[0] = 'x';
      done_ = true;
    }
    return t_.write(std::string_view(s), d);
  }
  IoStatus read(std::span<std::uint8_t> out, Deadline d) override { return t_.read(out, d); }
  IoStatus drain(Deadline d) override { return t_.drain(d); }
  IoStatus flush() override { return t_.flush(); }
  bool is_open() const override { return t_.is_open(); }
  std::string describe() const override { return t_.describe(); }
  bool garbled() const { return done_; }

private:
  Transport& t_;
  bool done_ = false;
};
}  // namespace

// Found by the soak test: the printer took the handshake's "N1 M115" garbled (unnumbered)
// and acknowledged it, so it expected N1 again and refused every line of the print, each
// with an error, "Resend: 1" and an "ok". Those oks were counted as acknowledgements: the
// job ended "done" with nothing executed. Now the print stops at once, interrupted, with
// nothing run; a new session (the resume: reconnect, fresh handshake) prints every move once.
TEST(MarlinStreaming, HandshakeLineTakenUnnumberedInterruptsBeforeAnythingRuns) {
  for (const char* id : {"prusa-mk3s", "generic-marlin2"}) {
    SCOPED_TRACE(id);
    Bench b(id, {});
    GarbleHandshake g(*b.link);
    const TestPrint tp = make_print(3, 20);
    const GcodeProgram prog = parse_gcode(tp.text, "square.gcode");
    {
      MarlinSession s(g, b.profile, fast_options());
      ASSERT_EQ(s.connect(deadline_in(10s)), "");
      ASSERT_TRUE(g.garbled());
      PrintControl c;
      const PrintResult r = s.print(prog, 0, "", c);
      EXPECT_EQ(r.state, PrintState::Interrupted);
      EXPECT_NE(r.error.find("line numbering"), std::string::npos) << r.error;
      EXPECT_LT(r.progress.lines_acked, prog.lines.size());
    }
    b.wait_idle();
    EXPECT_TRUE(b.moves().empty());  // nothing of the print ran
    // The resume: a new session on the same link, a fresh handshake, the whole file.
    PrintResult r;
    ASSERT_NO_FATAL_FAILURE(b.connect_and_print(prog, fast_options(), r));
    expect_path(b.moves(), tp.moves);
    const auto ex = b.executed();
    ASSERT_FALSE(ex.empty());
    expect_each_line_once(ex, ex.back() - static_cast<long>(prog.lines.size()) + 1, ex.back());
  }
}

TEST(MarlinStreaming, LostOkIsRecoveredByTheM105Nudge) {
  for (const char* id : {"prusa-mk3s", "generic-marlin2"}) {
    SCOPED_TRACE(id);
    MarlinSimOptions so;
    so.faults.lose_ok_for = {30, 200, 201};
    Bench b(id, so);
    const TestPrint tp = make_print(3, 100);
    const GcodeProgram prog = parse_gcode(tp.text, "square.gcode");
    MarlinSession s(*b.link, b.profile, fast_options());
    ASSERT_EQ(s.connect(deadline_in(10s)), "");
    PrintControl c;
    const PrintResult r = s.print(prog, 0, "", c);
    ASSERT_TRUE(r.ok()) << r.error;
    EXPECT_EQ(b.stats().oks_lost, 3u);
    b.wait_idle();
    expect_path(b.moves(), tp.moves);
  }
}

TEST(MarlinStreaming, SilentStallIsRecovered) {
  MarlinSimOptions so;
  so.faults.stall_at_line = 150;
  so.faults.stall_s = 1.0;
  Bench b("prusa-mk3s", so);
  const TestPrint tp = make_print(3, 100);
  const GcodeProgram prog = parse_gcode(tp.text, "square.gcode");
  MarlinSession s(*b.link, b.profile, fast_options());
  ASSERT_EQ(s.connect(deadline_in(10s)), "");
  PrintControl c;
  const PrintResult r = s.print(prog, 0, "", c);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_GE(r.progress.nudges, 1u);
  b.wait_idle();
  expect_path(b.moves(), tp.moves);
}

TEST(MarlinStreaming, DisconnectInterruptsWithItsJournal) {
  MarlinSimOptions so;
  so.faults.disconnect_at_line = 250;
  Bench b("generic-marlin2", so);
  const TestPrint tp = make_print(5, 80);
  const GcodeProgram prog = parse_gcode(tp.text, "square.gcode");
  const auto journal = std::filesystem::temp_directory_path() / ("coverit_disc_" + std::to_string(::getpid()) + ".json");
  MarlinOptions o = fast_options();
  o.journal = journal;
  MarlinSession s(*b.link, b.profile, o);
  ASSERT_EQ(s.connect(deadline_in(10s)), "");
  PrintControl c;
  const PrintResult r = s.print(prog, 0, "", c);
  EXPECT_EQ(r.state, PrintState::Interrupted) << r.error;
  const PrintJournal j = read_journal(journal);
  EXPECT_EQ(j.status, JournalStatus::Interrupted);
  EXPECT_GE(j.layer, 1u);  // layers 0..2 started before line 250 (82 lines a layer)
  EXPECT_EQ(j.line, prog.layers[j.layer].line);
  EXPECT_EQ(j.byte_offset, prog.lines[j.line].offset);
  EXPECT_DOUBLE_EQ(j.state.z, prog.layers[j.layer].before.z);
  EXPECT_EQ(j.file_hash, prog.hash);
  std::filesystem::remove(journal);
}

TEST(MarlinStreaming, StartMidPrintIsAResetAndFailsTheJob) {
  MarlinSimOptions so;
  so.faults.reset_at_line = 120;
  Bench b("creality-ender3", so);
  const GcodeProgram prog = parse_gcode(make_print(3, 100).text, "square.gcode");
  MarlinSession s(*b.link, b.profile, fast_options());
  ASSERT_EQ(s.connect(deadline_in(10s)), "");
  PrintControl c;
  const PrintResult r = s.print(prog, 0, "", c);
  EXPECT_EQ(r.state, PrintState::Failed);
  EXPECT_NE(r.error.find("start"), std::string::npos) << r.error;
}

TEST(MarlinStreaming, EmergencyStopSendsM112AtOnce) {
  for (const char* id : {"generic-marlin2", "prusa-mk3s"}) {  // emergency parser on, off
    SCOPED_TRACE(id);
    MarlinSimOptions so;
    so.speed_factor = 20;  // slow enough to be mid-print
    Bench b(id, so);
    const GcodeProgram prog = parse_gcode(make_print(10, 200).text, "square.gcode");
    MarlinSession s(*b.link, b.profile, fast_options());
    ASSERT_EQ(s.connect(deadline_in(10s)), "");
    PrintControl c;
    std::thread stopper([&] {
      std::this_thread::sleep_for(300ms);
      c.emergency_stop();
    });
    const PrintResult r = s.print(prog, 0, "", c);
    stopper.join();
    EXPECT_EQ(r.state, PrintState::Cancelled);
    EXPECT_LT(r.progress.lines_acked, prog.lines.size());
    bool killed = false;
    for (int i = 0; i < 500 && !killed; ++i) {
      killed = b.server->with([](const MarlinSim& m) { return m.killed(); });
      std::this_thread::sleep_for(1ms);
    }
    EXPECT_TRUE(killed);
  }
}

TEST(MarlinStreaming, PauseHoldsNewLinesAndResumeFinishes) {
  Bench b("generic-marlin2", {});
  const TestPrint tp = make_print(4, 100);
  const GcodeProgram prog = parse_gcode(tp.text, "square.gcode");
  MarlinSession s(*b.link, b.profile, fast_options());
  ASSERT_EQ(s.connect(deadline_in(10s)), "");
  PrintControl c;
  c.pause();
  std::size_t executed_while_paused = 0;
  std::thread t([&] {
    std::this_thread::sleep_for(300ms);
    executed_while_paused = b.executed().size();
    c.resume();
  });
  const PrintResult r = s.print(prog, 0, "", c);
  t.join();
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_LE(executed_while_paused, 2u);  // M110 and M115 only
  b.wait_idle();
  expect_path(b.moves(), tp.moves);
}
