// Pause, resume and cancel for every driver family (HP-GL, GP-GL, GRBL) against the pty
// simulators: a paused job sends nothing until resumed and then finishes exactly; a
// cancelled job stops promptly, reports Cancelled and leaves the rest uncut.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "tests/devices/sim_fixture.hpp"

using namespace coverit;
using namespace coverit::devices;
using namespace coverit::test;

namespace {

struct Family {
  const char* name;
  const char* profile;
};

class Control : public ::testing::TestWithParam<Family> {};

double unit_mm(const CutterProfile& p) { return 1.0 / p.units_per_mm + 1e-9; }

simulators::SimOptions options_for(const CutterProfile& p, double speed_factor) {
  simulators::SimOptions so;
  so.speed_factor = speed_factor;
  so.backpressure = p.buffer.fill == FlowControl::Enq || p.buffer.fill == FlowControl::None;
  return so;
}

std::unique_ptr<Transport> open_pty(const CutterProfile& p, simulators::SimServer& server) {
  LineSettings ls;
  ls.baud = p.serial ? p.serial->baud : 115200;
  auto t = make_termios_transport(server.path(), ls);
  const auto st = t->open(deadline_in(std::chrono::seconds(2)));
  EXPECT_TRUE(st.ok()) << st.message;
  return t;
}

}  // namespace

TEST_P(Control, PauseHoldsTheJobAndResumeFinishesItExactly) {
  auto p = shipped(GetParam().profile);
  p.buffer.bytes = 256;
  if (p.buffer.fill == FlowControl::XonXoff) {
    p.buffer.xoff_at = 128;
    p.buffer.xon_at = 64;
  }
  auto server = simulators::SimServer::on_pty(p, options_for(p, 20));
  auto t = open_pty(p, *server);
  ToolPath path;
  path.polylines = patches(8);
  JobControl control;
  std::atomic<std::size_t> sent_at_pause{0};
  std::atomic<bool> paused_once{false};
  std::thread resumer;
  RunOptions o;
  o.deadline = deadline_in(std::chrono::seconds(20));
  o.stall_timeout = std::chrono::seconds(3);
  o.on_progress = [&](const JobProgress& pr) {
    if (!paused_once && pr.paths_sent >= 2) {
      paused_once = true;
      control.pause();
      sent_at_pause = pr.bytes_sent;
      resumer = std::thread([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(400));
        control.resume();
      });
    }
  };
  const auto t0 = Clock::now();
  const JobResult r = make_driver(p)->run(path, *t, control, o);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (resumer.joinable()) resumer.join();
  const bool idle = server->idle();
  t->close(deadline_in(std::chrono::seconds(1)));
  server->stop();
  ASSERT_TRUE(paused_once.load());
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_GE(seconds, 0.4) << "the pause did not hold the job";
  EXPECT_GT(r.progress.bytes_sent, sent_at_pause.load());
  EXPECT_TRUE(idle);
  EXPECT_TRUE(same_cuts(path.polylines, server->recording().cuts, unit_mm(p)));
  EXPECT_EQ(server->stats().overflows, 0u);
}

TEST_P(Control, CancelStopsPromptlyAndLeavesTheRestUncut) {
  auto p = shipped(GetParam().profile);
  p.buffer.bytes = 256;
  if (p.buffer.fill == FlowControl::XonXoff) {
    p.buffer.xoff_at = 128;
    p.buffer.xon_at = 64;
  }
  auto server = simulators::SimServer::on_pty(p, options_for(p, 1));
  auto t = open_pty(p, *server);
  ToolPath path;
  path.polylines = patches(12);
  JobControl control;
  RunOptions o;
  o.deadline = deadline_in(std::chrono::seconds(20));
  o.stall_timeout = std::chrono::seconds(3);
  o.on_progress = [&](const JobProgress& pr) {
    if (pr.paths_sent >= 2) control.cancel();
  };
  const auto t0 = Clock::now();
  const JobResult r = make_driver(p)->run(path, *t, control, o);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  t->close(deadline_in(std::chrono::seconds(1)));
  server->stop();
  EXPECT_EQ(r.state, JobState::Cancelled) << r.error;
  EXPECT_LT(r.progress.paths_sent, 12u);
  EXPECT_LT(seconds, 5.0);
  EXPECT_LT(server->recording().cuts.size(), 12u);
}

INSTANTIATE_TEST_SUITE_P(AllDrivers, Control,
                         ::testing::Values(Family{"hpgl", "generic-hpgl-serial"}, Family{"gpgl", "silhouette-cameo-4"},
                                           Family{"grbl", "grbl-drag-knife"}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

// Profile quirks: the driver writes the device's axes (swapped, y inverted), the simulator
// maps them back, so the recording in sheet millimetres matches what was sent.
TEST(Quirks, AxisMappingRoundTrips) {
  CutterProfile p;
  p.length_mm = 500;
  p.quirks.swap_axes = true;
  p.quirks.invert_y = true;
  const PointMm d = to_device_axes(p, {10, 20});
  EXPECT_EQ(d, (PointMm{480, 10}));
  EXPECT_EQ(from_device_axes(p, d), (PointMm{10, 20}));
}

TEST_P(Control, SwappedAndInvertedAxesAreCutWhereSent) {
  auto p = shipped(GetParam().profile);
  p.quirks.swap_axes = true;
  p.quirks.invert_y = true;
  p.length_mm = 400;
  simulators::SimOptions so = options_for(p, 50);
  ToolPath path;
  path.polylines = patches(5);
  const SimRun r = run_on_sim(p, so, path, false, 0, std::chrono::seconds(20), std::chrono::seconds(2));
  ASSERT_TRUE(r.result.ok()) << r.result.error;
  EXPECT_TRUE(same_cuts(path.polylines, r.rec.cuts, unit_mm(p)));
}
