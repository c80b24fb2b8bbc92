// jobs/controller: mixed jobs on four simulated devices (two cutters, two printers) all
// end done with never two jobs at once on a device; priorities; dependencies; cancel of
// queued jobs; a stop mid-cut leaves the job interrupted and its resume cuts only the
// paths not yet confirmed.
#include <gtest/gtest.h>

#include <iostream>
#include <thread>

#include "core/mesh/mesh_io.hpp"
#include "jobs/controller.hpp"
#include "tests/jobs/fixtures.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using namespace coverit::jobs;
using namespace std::chrono_literals;

namespace {

std::vector<DeviceConfig> four_devices() {
  return {{"cut-a", "cutter", "silhouette-cameo-4", "sim"},
          {"cut-b", "cutter", "generic-hpgl-serial", "sim"},
          {"print-a", "printer", "generic-marlin2", "sim"},
          {"print-b", "printer", "prusa-mk3s", "sim"}};
}

// Waits (hang guard only, not a timing check) until every job is final.
bool wait_all_final(const Store& store, std::chrono::seconds guard) {
  const auto end = std::chrono::steady_clock::now() + guard;
  while (std::chrono::steady_clock::now() < end) {
    bool all = true;
    for (const Job& j : store.list()) all = all && is_final(j.state);
    if (all) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

Job cut_job(const Spool& spool, const std::string& device, int parts, int priority = 0) {
  Job j;
  j.kind = JobKind::Cut;
  j.device = device;
  j.priority = priority;
  j.input = spool.put("layout.json", test::square_layout(parts));
  return j;
}

Job print_job(const Spool& spool, const std::string& device, int layers) {
  Job j;
  j.kind = JobKind::Print;
  j.device = device;
  j.input = spool.put("part.gcode", test::layered_gcode(layers, 12));
  return j;
}

std::size_t recorded_cuts(const Spool& spool, const Job& j) {
  for (const Artifact& a : j.artifacts)
    if (a.name == "recording.json") return nlohmann::json::parse(spool.read(a.hash))["cuts"].size();
  return 0;
}

}  // namespace

TEST(Controller, MixedJobsOnFourDevicesAllEndDoneOneAtATimePerDevice) {
  const auto dir = test::temp_dir();
  Store store(dir / "jobs.db");
  Spool spool(dir / "spool");
  ControllerOptions o;
  o.work_root = dir / "jobs";
  o.sim_speed = 200;
  Controller c(store, spool, four_devices(), o);
  c.start();
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 4; ++i) {
    for (const char* d : {"cut-a", "cut-b"}) {
      const OpResult r = c.submit(cut_job(spool, d, 2 + i));
      ASSERT_TRUE(r.ok()) << r.message;
      ids.push_back(r.job.id);
    }
    for (const char* d : {"print-a", "print-b"}) {
      const OpResult r = c.submit(print_job(spool, d, 2 + i));
      ASSERT_TRUE(r.ok()) << r.message;
      ids.push_back(r.job.id);
    }
  }
  ASSERT_TRUE(wait_all_final(store, 600s));
  c.stop();
  for (const Job& j : store.list()) {
    EXPECT_EQ(j.state, JobState::Done) << j.id << " " << j.error;
    EXPECT_EQ(j.runs, 1) << j.id;
    if (j.kind == JobKind::Cut) {
      EXPECT_EQ(j.progress.paths_acked, j.progress.paths_total) << j.id;
      EXPECT_GT(j.progress.paths_total, 0u);
      EXPECT_GT(recorded_cuts(spool, j), 0u) << j.id;
    } else {
      EXPECT_EQ(j.progress.lines_acked, j.progress.lines_total) << j.id;
      // The streamed G-code is kept (print.gcode: here the uploaded file, byte for
      // byte), then the dry run's moves.
      ASSERT_EQ(j.artifacts.size(), 2u) << j.id;
      EXPECT_EQ(j.artifacts[0].name, "print.gcode");
      EXPECT_EQ(j.artifacts[0].hash, j.input.hash);
      EXPECT_EQ(spool.read(j.artifacts[0].hash), spool.read(j.input.hash));
      EXPECT_EQ(j.artifacts[1].name, "moves.json");
    }
  }
  EXPECT_EQ(store.list().size(), ids.size());
  for (const auto& d : four_devices()) EXPECT_EQ(c.max_active(d.name), 1) << d.name;
  // From the durable event log: on each device, a job starts only after the previous ended.
  std::map<std::int64_t, std::string> device_of;
  for (const Job& j : store.list()) device_of[j.id] = j.device;
  std::map<std::string, std::int64_t> running;
  for (const Event& e : store.events_after(0, 100000)) {
    if (e.type != "state") continue;
    const std::string& dev = device_of[e.job_id];
    const std::string st = e.data["state"];
    if (st == "running" && e.data["from"] == "queued") {
      EXPECT_EQ(running[dev], 0) << dev << ": job " << e.job_id << " started while " << running[dev] << " ran";
      running[dev] = e.job_id;
    } else if (st == "done" || st == "failed" || st == "cancelled" || st == "interrupted") {
      EXPECT_EQ(running[dev], e.job_id);
      running[dev] = 0;
    }
  }
}

TEST(Controller, RejectsUnknownDevicesWrongKindsAndMissingInput) {
  const auto dir = test::temp_dir();
  Store store(dir / "jobs.db");
  Spool spool(dir / "spool");
  ControllerOptions o;
  o.work_root = dir / "jobs";
  Controller c(store, spool, four_devices(), o);
  EXPECT_EQ(c.submit(cut_job(spool, "no-such", 1)).http, 404);
  EXPECT_EQ(c.submit(cut_job(spool, "print-a", 1)).http, 400);   // a cut on a printer
  EXPECT_EQ(c.submit(print_job(spool, "cut-a", 1)).http, 400);   // a print on a cutter
  Job none;
  none.kind = JobKind::Cut;
  none.device = "cut-a";
  EXPECT_EQ(c.submit(none).http, 400);
  none.depends_on = 99;
  EXPECT_EQ(c.submit(none).http, 404);
  EXPECT_TRUE(store.list().empty());
  EXPECT_EQ(c.cancel(5).http, 404);
}

TEST(Controller, HigherPriorityRunsFirstAndQueuedJobsCancel) {
  const auto dir = test::temp_dir();
  Store store(dir / "jobs.db");
  Spool spool(dir / "spool");
  ControllerOptions o;
  o.work_root = dir / "jobs";
  o.sim_speed = 200;
  Controller c(store, spool, four_devices(), o);
  // Queued before the workers start, so the order is the queue's alone.
  const auto low = c.submit(cut_job(spool, "cut-a", 2, 0)).job.id;
  const auto high = c.submit(cut_job(spool, "cut-a", 3, 10)).job.id;
  const auto gone = c.submit(cut_job(spool, "cut-a", 4, 5)).job.id;
  ASSERT_TRUE(c.cancel(gone).ok());
  EXPECT_EQ(c.cancel(gone).http, 409);  // already cancelled
  c.start();
  ASSERT_TRUE(wait_all_final(store, 300s));
  c.stop();
  EXPECT_EQ(store.get(gone)->state, JobState::Cancelled);
  EXPECT_EQ(store.get(gone)->runs, 0);
  ASSERT_EQ(store.get(high)->state, JobState::Done);
  ASSERT_EQ(store.get(low)->state, JobState::Done);
  EXPECT_LE(store.get(high)->started_ms, store.get(low)->started_ms);
  EXPECT_LE(store.get(high)->finished_ms, store.get(low)->started_ms);
}

TEST(Controller, DependentJobFailsWhenItsDependencyIsCancelled) {
  const auto dir = test::temp_dir();
  Store store(dir / "jobs.db");
  Spool spool(dir / "spool");
  ControllerOptions o;
  o.work_root = dir / "jobs";
  Controller c(store, spool, four_devices(), o);
  Job prep;
  prep.kind = JobKind::Prepare;
  prep.input = spool.put("cube.stl", "solid x\nendsolid x\n");
  const auto p = c.submit(prep).job.id;
  Job cut;
  cut.kind = JobKind::Cut;
  cut.device = "cut-a";
  cut.depends_on = p;
  const auto k = c.submit(cut).job.id;
  ASSERT_TRUE(c.cancel(p).ok());
  c.start();
  ASSERT_TRUE(wait_all_final(store, 120s));
  c.stop();
  EXPECT_EQ(store.get(k)->state, JobState::Failed);
  EXPECT_NE(store.get(k)->error.find("cancelled"), std::string::npos) << store.get(k)->error;
  EXPECT_EQ(store.get(k)->runs, 0);
}

TEST(Controller, StopMidCutInterruptsAndResumeCutsOnlyTheRest) {
  const auto dir = test::temp_dir();
  Store store(dir / "jobs.db");
  Spool spool(dir / "spool");
  ControllerOptions o;
  o.work_root = dir / "jobs";
  o.sim_speed = 5;  // slow enough to stop it halfway
  std::int64_t id = 0;
  std::size_t acked = 0, total = 0;
  {
    Controller c(store, spool, four_devices(), o);
    c.start();
    id = c.submit(cut_job(spool, "cut-b", 24)).job.id;
    const auto guard = std::chrono::steady_clock::now() + 300s;
    while (store.get(id)->progress.paths_acked < 3 && !is_final(store.get(id)->state) && std::chrono::steady_clock::now() < guard)
      std::this_thread::sleep_for(20ms);
    c.stop();
    const Job j = *store.get(id);
    ASSERT_EQ(j.state, JobState::Interrupted) << j.error;
    acked = j.progress.paths_acked;
    total = j.progress.paths_total;
    ASSERT_GE(acked, 3u);
    ASSERT_LT(acked, total);
    EXPECT_EQ(c.pause(id).http, 409);
  }
  o.sim_speed = 200;
  Controller c(store, spool, four_devices(), o);
  c.start();
  ASSERT_TRUE(c.resume(id).ok());
  ASSERT_TRUE(wait_all_final(store, 300s));
  c.stop();
  const Job j = *store.get(id);
  ASSERT_EQ(j.state, JobState::Done) << j.error;
  EXPECT_EQ(j.runs, 2);
  EXPECT_EQ(j.progress.paths_acked, total);
  // Two recordings: the second run cut exactly the paths the first had not confirmed.
  std::vector<std::size_t> cuts;
  for (const Artifact& a : j.artifacts)
    if (a.name == "recording.json") cuts.push_back(nlohmann::json::parse(spool.read(a.hash))["cuts"].size());
  ASSERT_EQ(cuts.size(), 2u);
  EXPECT_EQ(cuts[1], total - acked);
}

TEST(Controller, PauseResumeAndCancelReachTheRunningDriver) {
  const auto dir = test::temp_dir();
  Store store(dir / "jobs.db");
  Spool spool(dir / "spool");
  ControllerOptions o;
  o.work_root = dir / "jobs";
  o.sim_speed = 1;  // real time: both jobs are still cutting when paused and cancelled
  Controller c(store, spool, four_devices(), o);
  c.start();
  const auto a = c.submit(cut_job(spool, "cut-a", 24)).job.id;
  const auto b = c.submit(cut_job(spool, "cut-b", 24)).job.id;
  const auto guard = std::chrono::steady_clock::now() + 300s;
  auto wait_acked = [&](std::int64_t id, std::size_t n) {
    while (store.get(id)->progress.paths_acked < n && !is_final(store.get(id)->state) && std::chrono::steady_clock::now() < guard)
      std::this_thread::sleep_for(20ms);
  };
  // GP-GL (cut-a) confirms paths only at the end; HP-GL (cut-b) after each path.
  while (store.get(a)->state == JobState::Queued && std::chrono::steady_clock::now() < guard) std::this_thread::sleep_for(20ms);
  wait_acked(b, 1);
  // Pause a, cancel b.
  const OpResult p = c.pause(a);
  ASSERT_TRUE(p.ok()) << p.message;
  EXPECT_EQ(store.get(a)->state, JobState::Paused);
  EXPECT_EQ(c.pause(a).http, 409);
  const auto st = c.device_status();
  EXPECT_EQ(std::find_if(st.begin(), st.end(), [](const DeviceStatus& s) { return s.config.name == "cut-a"; })->status, "paused");
  const auto t_cancel = std::chrono::steady_clock::now();
  EXPECT_EQ(c.cancel(b).http, 202);
  while (!is_final(store.get(b)->state) && std::chrono::steady_clock::now() < guard) std::this_thread::sleep_for(5ms);
  std::cout << "cancel to cancelled: "
            << std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t_cancel).count() << " ms\n";
  const Job jb = *store.get(b);
  EXPECT_EQ(jb.state, JobState::Cancelled) << jb.error;
  EXPECT_LT(jb.progress.paths_acked, jb.progress.paths_total);
  ASSERT_TRUE(c.resume(a).ok());
  EXPECT_EQ(store.get(a)->state, JobState::Running);
  while (!is_final(store.get(a)->state) && std::chrono::steady_clock::now() < guard) std::this_thread::sleep_for(20ms);
  c.stop();
  EXPECT_EQ(store.get(a)->state, JobState::Done) << store.get(a)->error;
  // A cancelled job restarts from the start; a done one does not.
  EXPECT_EQ(c.restart(a).http, 409);
  const OpResult r = c.restart(b);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.job.state, JobState::Queued);
  EXPECT_EQ(r.job.progress.paths_acked, 0u);
}

TEST(Controller, PrepareThenCutItsLayout) {
  const auto dir = test::temp_dir();
  Store store(dir / "jobs.db");
  Spool spool(dir / "spool");
  ControllerOptions o;
  o.work_root = dir / "jobs";
  o.sim_speed = 200;
  Controller c(store, spool, four_devices(), o);
  c.start();
  Job prep;
  prep.kind = JobKind::Prepare;
  prep.input = spool.put("cube.stl", write_stl_binary(test::unit_cube()));
  prep.options = {{"size_mm", 40}, {"material", "felt"}};
  const OpResult p = c.submit(prep);
  ASSERT_TRUE(p.ok()) << p.message;
  Job cut;
  cut.kind = JobKind::Cut;
  cut.device = "cut-b";
  cut.depends_on = p.job.id;
  const OpResult k = c.submit(cut);
  ASSERT_TRUE(k.ok()) << k.message;
  ASSERT_TRUE(wait_all_final(store, 600s));
  c.stop();
  const Job jp = *store.get(p.job.id), jk = *store.get(k.job.id);
  ASSERT_EQ(jp.state, JobState::Done) << jp.error;
  ASSERT_EQ(jk.state, JobState::Done) << jk.error;
  std::string layout_hash;
  for (const Artifact& a : jp.artifacts)
    if (a.name == "layout.svg") layout_hash = a.hash;
  ASSERT_FALSE(layout_hash.empty());
  EXPECT_EQ(jk.input.hash, layout_hash);
  EXPECT_GT(jk.progress.paths_total, 0u);
  EXPECT_GT(recorded_cuts(spool, jk), 0u);
}
