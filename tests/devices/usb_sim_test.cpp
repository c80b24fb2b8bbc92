// GP-GL through the real libusb transport against the umockdev-attached virtual Silhouette:
// the Done-when line of the cutter issue for USB, a 256-byte buffer that must never
// overflow, and the faults (disconnect mid-job, unplug, no media) failing clearly before
// their deadline. Runs under umockdev-wrapper (see CMakeLists.txt); run by hand without it,
// the tests skip with the reason.
#include <gtest/gtest.h>

#include <cstdlib>

#include "devices/transport/enumerate.hpp"
#include "simulators/usb_sim.hpp"
#include "tests/devices/sim_fixture.hpp"

using namespace coverit;
using namespace coverit::devices;
using namespace coverit::test;

namespace {

double unit_mm(const CutterProfile& p) { return 1.0 / p.units_per_mm + 1e-9; }

struct UsbRun {
  JobResult result;
  simulators::SimStats stats;
  simulators::Recording rec;
  simulators::UsbSimHarness::UrbStats urbs;
  bool idle_at_done = false;
  double seconds = 0;
  std::string transport;
};

std::unique_ptr<simulators::UsbSimHarness> harness(const CutterProfile& p, simulators::SimOptions so, std::string* why) {
  return simulators::UsbSimHarness::create(p, so, why);
}

// A missing harness is a failure, never a skip: CTest runs this file under umockdev
// (tests/devices/CMakeLists.txt); run by hand, start it with umockdev-wrapper.
#define USB_HARNESS_OR_FAIL(var, profile, options)                                                  \
  std::string why_##var;                                                                            \
  auto var = harness(profile, options, &why_##var);                                                 \
  if (!var) FAIL() << why_##var << " (run under umockdev-wrapper)"

/// Runs the job through the profile's USB transport (libusb) on the harness's device.
UsbRun run_usb(simulators::UsbSimHarness& h, const CutterProfile& p, const ToolPath& path, std::chrono::milliseconds deadline,
               std::chrono::milliseconds stall, const std::function<void(const JobProgress&)>& on_progress = {},
               JobControl* control_in = nullptr) {
  UsbRun r;
  std::string err;
  auto t = make_transport_for(p, "usb:" + std::to_string(h.bus()) + ":" + std::to_string(h.address()), &err);
  EXPECT_TRUE(t) << err;
  if (!t) return r;
  r.transport = t->describe();
  const auto open = t->open(deadline_in(std::chrono::seconds(2)));
  EXPECT_TRUE(open.ok()) << open.message;
  if (!open.ok()) return r;
  JobControl own;
  JobControl& control = control_in ? *control_in : own;
  RunOptions o;
  o.deadline = Clock::now() + deadline;
  o.stall_timeout = stall;
  o.on_progress = on_progress;
  const auto t0 = Clock::now();
  r.result = make_driver(p)->run(path, *t, control, o);
  r.idle_at_done = h.idle();
  t->close(deadline_in(std::chrono::seconds(1)));
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.stats = h.stats();
  r.rec = h.recording();
  r.urbs = h.urb_stats();
  return r;
}

ToolPath job(int n) {
  ToolPath p;
  p.polylines = patches(n);
  return p;
}

}  // namespace

TEST(UsbSim, GpglThroughLibusbRecordsTwentyPatchesExactly) {
  const auto p = shipped("silhouette-cameo-4");
  simulators::SimOptions so;
  so.speed_factor = 50;
  so.backpressure = true;
  USB_HARNESS_OR_FAIL(h, p, so);
  const ToolPath path = job(20);
  const UsbRun r = run_usb(*h, p, path, std::chrono::seconds(30), std::chrono::milliseconds(1500));
  ASSERT_TRUE(r.result.ok()) << r.result.error;
  EXPECT_EQ(r.transport, "usb:0b4d:1137");
  EXPECT_TRUE(r.idle_at_done) << "done reported before the device buffer was empty";
  EXPECT_EQ(r.stats.overflows, 0u);
  EXPECT_EQ(r.stats.command_errors, 0u);
  EXPECT_EQ(r.stats.received, r.result.progress.bytes_sent);
  EXPECT_TRUE(same_cuts(path.polylines, r.rec.cuts, unit_mm(p)));
  EXPECT_EQ(r.result.progress.paths_acked, 20u);
  EXPECT_GT(r.urbs.submitted, 10u);
  std::cerr << "    usb: " << r.stats.received << " bytes, " << r.urbs.submitted << " URBs, " << r.urbs.discarded << " discarded, "
            << r.seconds << " s\n";
}

TEST(UsbSim, TwoHundredFiftySixByteBufferNeverOverflows) {
  auto p = shipped("silhouette-cameo-3");
  p.buffer.bytes = 256;
  simulators::SimOptions so;
  so.speed_factor = 2;  // motion slower than the pipe: the buffer fills and the pipe pushes back
  so.backpressure = true;
  USB_HARNESS_OR_FAIL(h, p, so);
  const ToolPath path = job(6);
  const UsbRun r = run_usb(*h, p, path, std::chrono::seconds(30), std::chrono::seconds(5));
  ASSERT_TRUE(r.result.ok()) << r.result.error;
  EXPECT_EQ(r.stats.overflows, 0u);
  EXPECT_LE(r.stats.max_fill, 256u);
  EXPECT_GT(r.stats.max_fill, 192u) << "the buffer never filled: the test does not exercise the backpressure";
  EXPECT_TRUE(same_cuts(path.polylines, r.rec.cuts, unit_mm(p)));
  EXPECT_TRUE(r.idle_at_done);
  std::cerr << "    max fill " << r.stats.max_fill << " of 256, " << r.urbs.discarded << " URBs timed out and discarded, " << r.seconds
            << " s\n";
}

TEST(UsbSim, DisconnectMidJobFailsClearlyBeforeTheDeadline) {
  auto p = shipped("silhouette-cameo-4");
  p.buffer.bytes = 256;
  simulators::SimOptions so;
  so.speed_factor = 20;
  so.backpressure = true;
  so.faults.disconnect_after_bytes = 300;
  USB_HARNESS_OR_FAIL(h, p, so);
  const UsbRun r = run_usb(*h, p, job(8), std::chrono::seconds(8), std::chrono::milliseconds(700));
  EXPECT_EQ(r.result.state, JobState::Failed);
  EXPECT_NE(r.result.error.find("usb:0b4d:1137"), std::string::npos) << r.result.error;
  EXPECT_LT(r.seconds, 8.0);
  EXPECT_TRUE(h->disconnected());
  std::cerr << "    disconnect: " << r.result.error << " (" << r.seconds << " s)\n";
}

TEST(UsbSim, UnplugWhileCuttingFailsClearly) {
  const auto p = shipped("silhouette-portrait-3");
  simulators::SimOptions so;
  so.speed_factor = 5;
  so.backpressure = true;
  USB_HARNESS_OR_FAIL(h, p, so);
  simulators::UsbSimHarness* raw = h.get();
  const UsbRun r = run_usb(*h, p, job(10), std::chrono::seconds(8), std::chrono::milliseconds(700), [raw](const JobProgress& pr) {
    if (pr.paths_sent >= 3) raw->unplug();
  });
  EXPECT_EQ(r.result.state, JobState::Failed);
  EXPECT_FALSE(r.result.error.empty());
  EXPECT_LT(r.seconds, 8.0);
  EXPECT_LT(r.rec.cuts.size(), 10u);
  std::cerr << "    unplug: " << r.result.error << " (" << r.seconds << " s)\n";
}

TEST(UsbSim, NoMediaFailsAtOnce) {
  const auto p = shipped("silhouette-cameo-4");
  simulators::SimOptions so;
  so.backpressure = true;
  so.media_loaded = false;
  USB_HARNESS_OR_FAIL(h, p, so);
  const UsbRun r = run_usb(*h, p, job(2), std::chrono::seconds(5), std::chrono::milliseconds(700));
  EXPECT_EQ(r.result.state, JobState::Failed);
  EXPECT_NE(r.result.error.find("no media"), std::string::npos) << r.result.error;
  EXPECT_TRUE(r.rec.cuts.empty());
}

TEST(UsbSim, ListsTheVirtualDevice) {
  const auto p = shipped("silhouette-cameo-4");
  USB_HARNESS_OR_FAIL(h, p, simulators::SimOptions{});
  std::string err;
  const auto list = list_usb_devices(&err);
  ASSERT_TRUE(err.empty()) << err;
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].vendor_id, 0x0b4d);
  EXPECT_EQ(list[0].product_id, 0x1137);
  EXPECT_EQ(list[0].bus, h->bus());
  EXPECT_EQ(list[0].address, h->address());
}

TEST(UsbSim, StallFailsBeforeTheDeadline) {
  auto p = shipped("silhouette-cameo-4");
  p.buffer.bytes = 256;
  simulators::SimOptions so;
  so.speed_factor = 20;
  so.backpressure = true;
  so.faults.stall_after_bytes = 300;
  USB_HARNESS_OR_FAIL(h, p, so);
  const UsbRun r = run_usb(*h, p, job(8), std::chrono::seconds(8), std::chrono::milliseconds(700));
  EXPECT_EQ(r.result.state, JobState::Failed);
  EXPECT_NE(r.result.error.find("stall"), std::string::npos) << r.result.error;
  EXPECT_LT(r.seconds, 8.0);
  std::cerr << "    stall: " << r.result.error << " (" << r.seconds << " s)\n";
}

TEST(UsbSim, CancelStopsTheJob) {
  const auto p = shipped("silhouette-cameo-4");
  simulators::SimOptions so;
  so.speed_factor = 1;
  so.backpressure = true;
  USB_HARNESS_OR_FAIL(h, p, so);
  JobControl control;
  const UsbRun r = run_usb(
      *h, p, job(12), std::chrono::seconds(10), std::chrono::seconds(3),
      [&control](const JobProgress& pr) {
        if (pr.paths_sent >= 2) control.cancel();
      },
      &control);
  EXPECT_EQ(r.result.state, JobState::Cancelled) << r.result.error;
  EXPECT_LT(r.result.progress.paths_sent, 12u);
  EXPECT_LT(r.seconds, 5.0);
}
