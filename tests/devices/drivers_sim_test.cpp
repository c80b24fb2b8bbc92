// The "Done when" lines of the cutter issue, against the simulators: 20 patches recorded
// exactly through each protocol; a 256-byte buffer never overflows in any flow-control
// mode; faults fail clearly before the deadline.
#include <gtest/gtest.h>

#include "tests/devices/sim_fixture.hpp"

using namespace coverit;
using namespace coverit::devices;
using namespace coverit::test;

namespace {

ToolPath job(int n) {
  ToolPath p;
  p.polylines = patches(n);
  return p;
}

double unit_mm(const CutterProfile& p) { return 1.0 / p.units_per_mm + 1e-9; }

}  // namespace

TEST(DoneWhen, HpglOverPtyXonXoff9600RecordsTwentyPatchesExactly) {
  const auto p = shipped("generic-hpgl-serial");
  simulators::SimOptions so;
  so.line_baud = 9600;
  so.speed_factor = 50;
  const ToolPath path = job(20);
  const SimRun r = run_on_sim(p, so, path);
  ASSERT_TRUE(r.result.ok()) << r.result.error;
  EXPECT_TRUE(r.idle_at_done);
  EXPECT_EQ(r.stats.overflows, 0u);
  EXPECT_EQ(r.stats.command_errors, 0u);
  EXPECT_TRUE(same_cuts(path.polylines, r.rec.cuts, unit_mm(p)));
  EXPECT_EQ(r.result.progress.paths_acked, 20u);
  EXPECT_EQ(r.result.progress.bytes_acked, r.result.progress.bytes_sent);
}

TEST(DoneWhen, GrblOverPty115200RecordsTwentyPatchesExactly) {
  const auto p = shipped("grbl-drag-knife");
  simulators::SimOptions so;
  so.speed_factor = 50;
  const ToolPath path = job(20);
  const SimRun r = run_on_sim(p, so, path);
  ASSERT_TRUE(r.result.ok()) << r.result.error;
  EXPECT_TRUE(r.idle_at_done);
  EXPECT_EQ(r.stats.overflows, 0u);
  EXPECT_LE(r.stats.max_fill, 128u);
  EXPECT_TRUE(same_cuts(path.polylines, r.rec.cuts, unit_mm(p)));
  EXPECT_EQ(r.result.progress.paths_acked, 20u);
  EXPECT_FALSE(r.rec.tip.empty());  // the drag knife's trailing tip is simulated
}

TEST(DoneWhen, GpglSilhouetteRecordsTwentyPatchesExactly) {
  // The same driver over a pty, the simulator pushing back like a USB bulk pipe (the run
  // through the real libusb transport is in usb_sim_test.cpp, under umockdev).
  const auto p = shipped("silhouette-cameo-4");
  simulators::SimOptions so;
  so.speed_factor = 50;
  so.backpressure = true;
  const ToolPath path = job(20);
  const SimRun r = run_on_sim(p, so, path, false, 115200);
  ASSERT_TRUE(r.result.ok()) << r.result.error;
  EXPECT_TRUE(r.idle_at_done);
  EXPECT_EQ(r.stats.overflows, 0u);
  EXPECT_TRUE(same_cuts(path.polylines, r.rec.cuts, unit_mm(p)));
}

TEST(DoneWhen, HpglOverTcpRecordsExactly) {
  auto p = shipped("roland-gs-24");
  simulators::SimOptions so;
  so.speed_factor = 50;
  so.backpressure = true;
  const ToolPath path = job(5);
  const SimRun r = run_on_sim(p, so, path, true);
  ASSERT_TRUE(r.result.ok()) << r.result.error;
  EXPECT_TRUE(same_cuts(path.polylines, r.rec.cuts, unit_mm(p)));
}

// 256-byte buffers: the device drains slower than the line, so flow control must hold.
struct Mode {
  const char* name;
  const char* profile;
  FlowControl fill;
  bool backpressure;
  bool tcp;
};

class SmallBuffer : public ::testing::TestWithParam<Mode> {};

TEST_P(SmallBuffer, NeverOverflows) {
  const Mode m = GetParam();
  auto p = shipped(m.profile);
  p.buffer.bytes = 256;
  p.buffer.fill = m.fill;
  p.buffer.xoff_at = 128;
  p.buffer.xon_at = 64;
  if (p.serial) p.serial->baud = 9600;
  simulators::SimOptions so;
  so.backpressure = m.backpressure;
  so.speed_factor = 0.7;  // motion slower than the line: the buffer fills
  so.line_baud = m.fill == FlowControl::XonXoff ? 9600 : 0;
  const ToolPath path = job(6);
  const SimRun r = run_on_sim(p, so, path, m.tcp, 9600, std::chrono::seconds(30), std::chrono::seconds(5));
  ASSERT_TRUE(r.result.ok()) << r.result.error;
  EXPECT_EQ(r.stats.overflows, 0u);
  EXPECT_LE(r.stats.max_fill, 256u);
  EXPECT_GT(r.stats.max_fill, 64u) << "the buffer never filled: the test does not exercise flow control";
  EXPECT_TRUE(same_cuts(path.polylines, r.rec.cuts, unit_mm(p)));
  EXPECT_TRUE(r.idle_at_done);
}

INSTANTIATE_TEST_SUITE_P(Modes, SmallBuffer,
                         ::testing::Values(Mode{"hpgl_xonxoff", "generic-hpgl-serial", FlowControl::XonXoff, false, false},
                                           Mode{"hpgl_escb", "generic-hpgl-serial", FlowControl::EscB, false, true},
                                           Mode{"hpgl_usb_pushback", "roland-gs-24", FlowControl::None, true, true},
                                           Mode{"gpgl_enq_pushback", "silhouette-cameo-3", FlowControl::Enq, true, false},
                                           Mode{"gpgl_xonxoff", "graphtec-ce6000-gpgl", FlowControl::XonXoff, false, false},
                                           Mode{"grbl_count", "grbl-drag-knife", FlowControl::GrblCount, false, false}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

// Faults: the job fails with a clear error, before its deadline, never "done" on a lost byte.
struct Fault {
  const char* name;
  const char* profile;
  int kind;  // 0 drop, 1 ignore flow control, 2 stall, 3 disconnect, 4 no media, 5 corrupted replies, 6 lost replies
};

class Faults : public ::testing::TestWithParam<Fault> {};

TEST_P(Faults, FailClearlyBeforeTheDeadline) {
  const Fault f = GetParam();
  auto p = shipped(f.profile);
  p.buffer.bytes = 256;
  if (p.buffer.fill == FlowControl::XonXoff) {
    p.buffer.xoff_at = 128;
    p.buffer.xon_at = 64;
  }
  simulators::SimOptions so;
  so.speed_factor = f.kind == 1 ? 0.5 : 20;
  so.backpressure = p.buffer.fill == FlowControl::Enq || p.buffer.fill == FlowControl::None;
  so.line_baud = p.buffer.fill == FlowControl::XonXoff ? 9600 : 0;
  switch (f.kind) {
    case 0: so.faults.drop_probability = 0.004; so.faults.seed = 7; break;
    case 1: so.faults.ignore_flow_control = true; break;
    case 2: so.faults.stall_after_bytes = 300; break;
    case 3: so.faults.disconnect_after_bytes = 300; break;
    case 4: so.media_loaded = false; break;
    case 5: so.faults.corrupt_reply_probability = 0.05; so.faults.seed = 3; break;
    case 6: so.faults.lose_reply_probability = 0.3; so.faults.seed = 3; break;
  }
  std::size_t faults_seen = 0;
  so.faults.on_fault = [&](std::string_view) { ++faults_seen; };
  const ToolPath path = job(f.kind == 1 ? 12 : 8);
  const auto deadline = std::chrono::seconds(8);
  const SimRun r = run_on_sim(p, so, path, false, 9600, deadline, std::chrono::milliseconds(700));
  EXPECT_LT(r.seconds, 8.0);
  if (r.result.ok()) {
    // Only acceptable if nothing was in fact lost.
    EXPECT_TRUE(same_cuts(path.polylines, r.rec.cuts, unit_mm(p))) << "reported done but the recording differs";
    EXPECT_EQ(r.stats.overflows, 0u);
    EXPECT_EQ(r.stats.dropped, 0u) << "reported done although bytes were lost";
  } else {
    EXPECT_FALSE(r.result.error.empty());
    std::cerr << "    " << f.name << ": " << r.result.error << " (" << r.seconds << " s)\n";
  }
  if (f.kind == 5) {
    EXPECT_EQ(faults_seen, r.stats.replies_corrupted);
  }
  if (f.kind == 6) {
    EXPECT_EQ(faults_seen, r.stats.replies_lost);
  }
  if (f.kind >= 5) {
    EXPECT_GT(faults_seen, 0u) << "the fault never fired";
  }
}

INSTANTIATE_TEST_SUITE_P(
    All, Faults,
    ::testing::Values(Fault{"hpgl_drop", "generic-hpgl-serial", 0}, Fault{"hpgl_overflow", "generic-hpgl-serial", 1},
                      Fault{"hpgl_stall", "generic-hpgl-serial", 2}, Fault{"hpgl_disconnect", "generic-hpgl-serial", 3},
                      Fault{"gpgl_stall", "silhouette-cameo-4", 2}, Fault{"gpgl_disconnect", "silhouette-cameo-4", 3},
                      Fault{"gpgl_no_media", "silhouette-cameo-4", 4}, Fault{"grbl_drop", "grbl-drag-knife", 0},
                      Fault{"grbl_overflow", "grbl-drag-knife", 1}, Fault{"grbl_stall", "grbl-drag-knife", 2},
                      Fault{"grbl_disconnect", "grbl-drag-knife", 3}, Fault{"hpgl_corrupt_reply", "generic-hpgl-serial", 5},
                      Fault{"hpgl_lose_reply", "generic-hpgl-serial", 6}, Fault{"gpgl_corrupt_reply", "silhouette-cameo-4", 5},
                      Fault{"gpgl_lose_reply", "silhouette-cameo-4", 6}, Fault{"grbl_corrupt_reply", "grbl-drag-knife", 5},
                      Fault{"grbl_lose_reply", "grbl-drag-knife", 6}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

// A stall shorter than the driver's stall timeout: the device freezes, then goes on where
// it stopped, and the job ends done with every polyline cut exactly.
TEST(TimedStall, EndsAndTheJobFinishesExactly) {
  for (const char* name : {"generic-hpgl-serial", "grbl-drag-knife"}) {
    const auto p = shipped(name);
    simulators::SimOptions so;
    so.speed_factor = 20;
    so.line_baud = p.buffer.fill == FlowControl::XonXoff ? 9600 : 0;
    so.faults.stall_after_bytes = 200;
    so.faults.stall_s = 0.3;
    std::vector<std::string> kinds;
    so.faults.on_fault = [&](std::string_view k) { kinds.emplace_back(k); };
    const ToolPath path = job(6);
    const SimRun r = run_on_sim(p, so, path, false, 9600, std::chrono::seconds(8), std::chrono::milliseconds(2000));
    ASSERT_TRUE(r.result.ok()) << name << ": " << r.result.error;
    EXPECT_TRUE(same_cuts(path.polylines, r.rec.cuts, unit_mm(p))) << name;
    EXPECT_EQ(r.stats.stalls, 1u) << name;
    EXPECT_EQ(kinds, std::vector<std::string>{"stall"}) << name;
    EXPECT_GT(r.seconds, 0.3) << name;
  }
}

TEST(Driver, RejectsBadToolPathsClearly) {
  const auto p = shipped("generic-hpgl-serial");
  ToolPath path = job(1);
  path.speed = 500;
  EXPECT_NE(check_tool_path(p, path).find("speed 500"), std::string::npos);
  path.speed.reset();
  path.tool = "laser";
  EXPECT_NE(check_tool_path(p, path).find("no tool 'laser'"), std::string::npos);
  path.tool = "knife";
  path.polylines[0][0].x = -5;
  EXPECT_NE(check_tool_path(p, path).find("leaves the cut area"), std::string::npos);
  EXPECT_EQ(driver_names(), (std::vector<std::string>{"hpgl", "gpgl", "grbl"}));
}

TEST(Driver, CancelStopsTheJob) {
  const auto p = shipped("grbl-drag-knife");
  simulators::SimOptions so;
  so.speed_factor = 1;
  auto server = simulators::SimServer::on_pty(p, so);
  LineSettings ls;
  ls.baud = 115200;
  auto t = make_termios_transport(server->path(), ls);
  ASSERT_TRUE(t->open(deadline_in(std::chrono::seconds(1))).ok());
  JobControl control;
  RunOptions o;
  o.deadline = deadline_in(std::chrono::seconds(10));
  o.on_progress = [&](const JobProgress& pr) {
    if (pr.paths_acked >= 1) control.cancel();
  };
  const auto r = make_driver(p)->run(job(10), *t, control, o);
  EXPECT_EQ(r.state, JobState::Cancelled);
  EXPECT_LT(r.progress.paths_acked, 10u);
}
