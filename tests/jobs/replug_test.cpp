// Unplug and re-plug of a device under coveritd's controller: a cutter simulator on a pty
// behind a symlink (as udev names a real USB-serial cutter) is unplugged mid-cut: the job
// becomes interrupted (its confirmed paths kept) and the device "unplugged"; plugged in
// again, the device is idle and the job resumes by itself and finishes, re-cutting no
// confirmed path; a printer unplugged mid-print resumes from its journal's layer and
// prints no earlier layer again. A device whose port is missing at start takes no job
// until it appears.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <iostream>
#include <thread>

#include "devices/driver/print_journal.hpp"
#include "devices/profile/cutter_profile.hpp"
#include "devices/profile/printer_profile.hpp"
#include "jobs/controller.hpp"
#include "simulators/marlin_sim.hpp"
#include "simulators/sim_server.hpp"
#include "tests/jobs/fixtures.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using namespace coverit::jobs;
using namespace std::chrono_literals;

namespace {

// Hang guard only (not a timing check): waits until pred() or the guard passes.
template <class F>
bool wait_until(F pred, std::chrono::seconds guard = 300s) {
  const auto end = std::chrono::steady_clock::now() + guard;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(10ms);
  }
  return true;
}

devices::CutterProfile hpgl_profile() { return devices::find_cutter_profile(devices::default_cutter_profile_dir(), "generic-hpgl-serial"); }

std::unique_ptr<simulators::SimServer> cutter_sim(const devices::CutterProfile& p, double speed) {
  simulators::SimOptions so;
  so.speed_factor = speed;
  so.line_baud = p.serial->baud;  // as the dry run sets it for an XON/XOFF serial cutter
  return simulators::SimServer::on_pty(p, so);
}

std::string status_of(const Controller& c, const std::string& name) {
  for (const auto& s : c.device_status())
    if (s.config.name == name) return s.status;
  return "?";
}

std::string stored_status(const Store& store, const std::string& name) {
  for (const auto& d : store.devices())
    if (d.name == name) return d.status;
  return "?";
}

Job cut_job(const Spool& spool, int parts) {
  Job j;
  j.kind = JobKind::Cut;
  j.device = "cutter";
  j.input = spool.put("layout.json", test::square_layout(parts));
  return j;
}

}  // namespace

TEST(SimUnplug, LinkVanishesAndComesBackOnANewPty) {
  const auto dir = test::temp_dir();
  auto sim = cutter_sim(hpgl_profile(), 50);
  const std::string link = (dir / "ttyCUT0").string();
  sim->link_at(link);
  EXPECT_TRUE(std::filesystem::is_symlink(link));
  EXPECT_EQ(std::filesystem::read_symlink(link).string(), sim->path());
  const int fd = ::open(link.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  const std::string first = sim->path();
  sim->unplug();
  EXPECT_FALSE(sim->plugged());
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(link)));
  char b[16];
  EXPECT_LE(::read(fd, b, sizeof b), 0);  // hung up: EIO (or end of file), never a hang (non-blocking)
  ::close(fd);
  sim->replug();
  EXPECT_TRUE(sim->plugged());
  ASSERT_TRUE(std::filesystem::exists(link));
  EXPECT_EQ(std::filesystem::read_symlink(link).string(), sim->path());
  const int fd2 = ::open(link.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  EXPECT_GE(fd2, 0);
  if (fd2 >= 0) ::close(fd2);
  (void)first;
}

TEST(Replug, UnplugMidCutInterruptsAndRePlugResumesWithoutRecutting) {
  const auto dir = test::temp_dir();
  Store store(dir / "jobs.db");
  Spool spool(dir / "spool");
  const auto profile = hpgl_profile();
  auto sim = cutter_sim(profile, 4);  // slow enough to unplug in the middle
  const std::string link = (dir / "ttyCUT0").string();
  sim->link_at(link);
  ControllerOptions o;
  o.work_root = dir / "jobs";
  o.port_poll = 100ms;
  o.unplug_grace = 1000ms;
  Controller c(store, spool, {{"cutter", "cutter", "generic-hpgl-serial", link}}, o);
  c.start();
  EXPECT_EQ(status_of(c, "cutter"), "idle");
  const std::int64_t id = c.submit(cut_job(spool, 40)).job.id;
  ASSERT_TRUE(wait_until([&] { return store.get(id)->progress.paths_acked >= 3 || is_final(store.get(id)->state); }));
  ASSERT_EQ(store.get(id)->state, JobState::Running) << store.get(id)->error;
  sim->unplug();
  ASSERT_TRUE(wait_until([&] { return store.get(id)->state != JobState::Running; }));
  const Job j1 = *store.get(id);
  ASSERT_EQ(j1.state, JobState::Interrupted) << j1.error;
  EXPECT_EQ(j1.interrupted_by, "unplug");
  EXPECT_NE(j1.error.find("unplugged"), std::string::npos) << j1.error;
  EXPECT_EQ(status_of(c, "cutter"), "unplugged");
  EXPECT_EQ(stored_status(store, "cutter"), "unplugged");
  const std::size_t acked = j1.progress.paths_acked, total = j1.progress.paths_total;
  ASSERT_GE(acked, 3u);
  ASSERT_LT(acked, total);
  // Every confirmed path was really cut; beyond them at most the path in progress and
  // one whose confirmation was lost with the hang-up.
  const std::size_t cut_before = sim->recording().cuts.size();
  std::cout << "unplugged at " << acked << "/" << total << " confirmed paths, " << cut_before << " cut\n";
  EXPECT_GE(cut_before, acked);
  EXPECT_LE(cut_before, acked + 2);
  // While unplugged it stays interrupted (several polls).
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(store.get(id)->state, JobState::Interrupted);

  sim->replug();
  ASSERT_TRUE(wait_until([&] { return is_final(store.get(id)->state); }));
  c.stop();
  const Job j2 = *store.get(id);
  ASSERT_EQ(j2.state, JobState::Done) << j2.error;
  EXPECT_EQ(j2.runs, 2);
  EXPECT_EQ(j2.progress.paths_acked, total);
  EXPECT_TRUE(j2.interrupted_by.empty());
  // The re-plugged cutter (a fresh device) cut exactly the paths not confirmed before.
  EXPECT_EQ(sim->recording().cuts.size(), total - acked);
  EXPECT_EQ(stored_status(store, "cutter"), "idle");
  // The durable event log tells the story: unplugged, then present again.
  std::vector<std::string> dev;
  for (const Event& e : store.events_after(0, 100000))
    if (e.type == "device") dev.push_back(e.data["status"]);
  ASSERT_GE(dev.size(), 3u);  // present (start), unplugged, present
  EXPECT_EQ(dev[dev.size() - 2], "unplugged");
  EXPECT_EQ(dev.back(), "present");
}

TEST(Replug, MissingPortAtStartHoldsTheQueueUntilItAppears) {
  const auto dir = test::temp_dir();
  Store store(dir / "jobs.db");
  Spool spool(dir / "spool");
  const std::string link = (dir / "ttyCUT1").string();
  ControllerOptions o;
  o.work_root = dir / "jobs";
  o.port_poll = 100ms;
  Controller c(store, spool, {{"cutter", "cutter", "generic-hpgl-serial", link}}, o);
  c.start();
  EXPECT_EQ(status_of(c, "cutter"), "unplugged");
  const std::int64_t id = c.submit(cut_job(spool, 2)).job.id;
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(store.get(id)->state, JobState::Queued);  // not failed: waiting for its device
  EXPECT_EQ(store.get(id)->runs, 0);
  auto sim = cutter_sim(hpgl_profile(), 100);
  sim->link_at(link);
  ASSERT_TRUE(wait_until([&] { return is_final(store.get(id)->state); }));
  c.stop();
  EXPECT_EQ(store.get(id)->state, JobState::Done) << store.get(id)->error;
  EXPECT_EQ(sim->recording().cuts.size(), store.get(id)->progress.paths_total);
}

TEST(Replug, UserResumeWhileUnpluggedWaitsForTheDevice) {
  const auto dir = test::temp_dir();
  Store store(dir / "jobs.db");
  Spool spool(dir / "spool");
  const std::string link = (dir / "ttyCUT2").string();
  ControllerOptions o;
  o.work_root = dir / "jobs";
  o.port_poll = 100ms;
  // A job left interrupted by an unplug in an earlier run of the daemon.
  Job j = cut_job(spool, 3);
  j.id = store.insert(j);
  j = *store.get(j.id);
  j.state = JobState::Running;
  store.update(j);
  j.state = JobState::Interrupted;
  j.interrupted_by = "unplug";
  store.update(j);
  Controller c(store, spool, {{"cutter", "cutter", "generic-hpgl-serial", link}}, o);
  c.start();
  EXPECT_EQ(status_of(c, "cutter"), "unplugged");
  EXPECT_EQ(store.get(j.id)->state, JobState::Interrupted);
  const OpResult r = c.resume(j.id);  // coverit resume: queued, runs when the device is back
  ASSERT_TRUE(r.ok()) << r.message;
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(store.get(j.id)->state, JobState::Queued);
  auto sim = cutter_sim(hpgl_profile(), 100);
  sim->link_at(link);
  ASSERT_TRUE(wait_until([&] { return is_final(store.get(j.id)->state); }));
  c.stop();
  EXPECT_EQ(store.get(j.id)->state, JobState::Done) << store.get(j.id)->error;
}

TEST(Replug, PrinterUnpluggedMidPrintResumesFromItsJournalLayer) {
  const auto dir = test::temp_dir();
  Store store(dir / "jobs.db");
  Spool spool(dir / "spool");
  const auto profile = devices::find_printer_profile(devices::default_printer_profile_dir(), "generic-marlin2");
  simulators::MarlinSimOptions so;
  so.speed_factor = 20;
  so.dtr_reset = profile.serial.dtr_reset;
  auto sim = simulators::MarlinSimServer::on_pty(profile, so);
  const std::string link = (dir / "ttyACM9").string();
  sim->link_at(link);
  ControllerOptions o;
  o.work_root = dir / "jobs";
  o.port_poll = 100ms;
  Controller c(store, spool, {{"printer", "printer", "generic-marlin2", link}}, o);
  c.start();
  const int layers = 30, segs = 12;
  Job pj;
  pj.kind = JobKind::Print;
  pj.device = "printer";
  pj.input = spool.put("part.gcode", test::layered_gcode(layers, segs));
  const std::int64_t id = c.submit(pj).job.id;
  // Past the heating and a few layers (8 header lines, then 13 a layer).
  ASSERT_TRUE(wait_until([&] { return store.get(id)->progress.lines_acked >= 8 + 13 * 6 || is_final(store.get(id)->state); }));
  ASSERT_EQ(store.get(id)->state, JobState::Running) << store.get(id)->error;
  sim->unplug();
  ASSERT_TRUE(wait_until([&] { return store.get(id)->state != JobState::Running; }));
  const Job j1 = *store.get(id);
  ASSERT_EQ(j1.state, JobState::Interrupted) << j1.error;
  EXPECT_EQ(j1.interrupted_by, "unplug");
  EXPECT_EQ(status_of(c, "printer"), "unplugged");
  const auto journal = devices::read_journal(dir / "jobs" / std::to_string(id) / "print.journal.json");
  const std::size_t layer = journal.layer;
  ASSERT_GE(layer, 1u);
  ASSERT_LT(layer, static_cast<std::size_t>(layers - 1));
  std::cout << "unplugged in layer " << layer << " of " << layers << "\n";

  sim->replug();
  ASSERT_TRUE(wait_until([&] { return is_final(store.get(id)->state); }));
  c.stop();
  const Job j2 = *store.get(id);
  ASSERT_EQ(j2.state, JobState::Done) << j2.error;
  EXPECT_EQ(j2.runs, 2);
  EXPECT_EQ(j2.progress.lines_acked, j2.progress.lines_total);
  // The re-plugged printer (rebooted) ran the resume preamble (G92 E, back to Z and XY:
  // travel moves below the layer), then only the layers from the journal's on, each once.
  const double z0 = 0.2 * static_cast<double>(layer + 1);
  ASSERT_TRUE(wait_until([&] { return sim->with([](const simulators::MarlinSim& m) { return m.idle(); }); }, 60s));  // the planner's last moves
  std::size_t first = 0, extruding = 0;
  double min_z = 1e9;
  sim->with([&](const simulators::MarlinSim& m) {
    const auto& mv = m.moves();
    while (first < mv.size() && mv[first].z < z0 - 1e-6) ++first;
    for (std::size_t i = first; i < mv.size(); ++i) {
      min_z = std::min(min_z, mv[i].z);
      if (i > first && mv[i].e > mv[i - 1].e + 1e-9) ++extruding;
    }
    return 0;
  });
  EXPECT_LE(first, 4u);  // the preamble's moves only
  EXPECT_GE(min_z, z0 - 1e-6);
  EXPECT_EQ(extruding, static_cast<std::size_t>(layers - static_cast<int>(layer)) * segs);
}
