// jobs/job, jobs/store, jobs/spool: the state machine, the store's round trip and
// migration, and the spool's naming rules.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <fstream>

#include "jobs/config.hpp"
#include "jobs/job.hpp"
#include "jobs/spool.hpp"
#include "jobs/store.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using namespace coverit::jobs;

namespace {

Job sample_job() {
  Job j;
  j.kind = JobKind::Print;
  j.device = "printer-a";
  j.priority = 7;
  j.depends_on = 3;
  j.input = {"part.gcode", std::string(64, 'a'), 1234};
  j.options = {{"sheet", 2}, {"material", "felt"}};
  j.progress.stage = "print";
  j.progress.fraction = 0.25;
  j.progress.lines_total = 400;
  j.progress.lines_acked = 100;
  j.progress.paths_total = 9;
  j.progress.paths_acked = 4;
  j.error = "nothing";
  j.artifacts.push_back({"recording.json", std::string(64, 'b'), 99});
  j.resume = true;
  j.runs = 2;
  j.started_ms = 11;
  j.finished_ms = 12;
  return j;
}

}  // namespace

TEST(JobModel, NamesRoundTrip) {
  for (int i = 0; i < 3; ++i) EXPECT_EQ(parse_kind(to_string(static_cast<JobKind>(i))), static_cast<JobKind>(i));
  for (int i = 0; i < 8; ++i) EXPECT_EQ(parse_state(to_string(static_cast<JobState>(i))), static_cast<JobState>(i));
  EXPECT_FALSE(parse_kind("bake"));
  EXPECT_FALSE(parse_state("sleeping"));
}

TEST(JobModel, StateMachine) {
  using S = JobState;
  EXPECT_TRUE(can_transition(S::Queued, S::Running));
  EXPECT_TRUE(can_transition(S::Queued, S::Preparing));
  EXPECT_TRUE(can_transition(S::Running, S::Paused));
  EXPECT_TRUE(can_transition(S::Paused, S::Running));
  EXPECT_TRUE(can_transition(S::Running, S::Interrupted));
  EXPECT_TRUE(can_transition(S::Interrupted, S::Queued));
  EXPECT_TRUE(can_transition(S::Failed, S::Queued));
  EXPECT_FALSE(can_transition(S::Queued, S::Done));
  EXPECT_FALSE(can_transition(S::Queued, S::Paused));
  EXPECT_FALSE(can_transition(S::Paused, S::Done));
  EXPECT_FALSE(can_transition(S::Interrupted, S::Running));
  // Nothing leaves done.
  for (int i = 0; i < 8; ++i) EXPECT_FALSE(can_transition(S::Done, static_cast<S>(i))) << i;
  // Every final state but done can be restarted, and only to queued.
  for (S s : {S::Failed, S::Cancelled})
    for (int i = 0; i < 8; ++i) EXPECT_EQ(can_transition(s, static_cast<S>(i)), static_cast<S>(i) == S::Queued);
}

TEST(JobModel, JsonRoundTrip) {
  Job j = sample_job();
  j.id = 5;
  const Job back = job_from_json(to_json(j));
  EXPECT_EQ(to_json(back), to_json(j));
  nlohmann::json bad = to_json(j);
  bad["state"] = "sleeping";
  EXPECT_THROW(job_from_json(bad), std::runtime_error);
  bad = to_json(j);
  bad.erase("progress");
  EXPECT_THROW(job_from_json(bad), std::runtime_error);
}

TEST(JobStore, RoundTripAcrossReopen) {
  const auto dir = test::temp_dir();
  const Job j = sample_job();
  std::int64_t id = 0;
  {
    Store s(dir / "jobs.db");
    EXPECT_EQ(s.schema_version(), Store::kSchemaVersion);
    id = s.insert(j);
    EXPECT_GT(id, 0);
    Job changed = *s.get(id);
    changed.state = JobState::Running;
    s.update(changed);
  }
  Store s(dir / "jobs.db");
  const auto got = s.get(id);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->state, JobState::Running);
  EXPECT_EQ(got->device, j.device);
  EXPECT_EQ(got->priority, j.priority);
  EXPECT_EQ(got->depends_on, j.depends_on);
  EXPECT_EQ(got->input.hash, j.input.hash);
  EXPECT_EQ(got->options, j.options);
  EXPECT_EQ(got->progress.lines_acked, j.progress.lines_acked);
  EXPECT_EQ(got->progress.paths_acked, j.progress.paths_acked);
  ASSERT_EQ(got->artifacts.size(), 1u);
  EXPECT_EQ(got->artifacts[0].name, "recording.json");
  EXPECT_FALSE(s.get(id + 100));
  // The submission and the state change are events, in order.
  const auto ev = s.events_after(0);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].type, "submitted");
  EXPECT_EQ(ev[1].type, "state");
  EXPECT_EQ(ev[1].data["from"], "queued");
  EXPECT_EQ(ev[1].data["state"], "running");
  EXPECT_TRUE(s.events_after(ev[1].id).empty());
}

TEST(JobStore, QueueOrderIsPriorityThenAge) {
  const auto dir = test::temp_dir();
  Store s(dir / "jobs.db");
  Job a = sample_job(), b = sample_job(), c = sample_job(), other = sample_job();
  a.state = b.state = c.state = other.state = JobState::Queued;
  a.priority = 1;
  b.priority = 5;
  c.priority = 1;
  other.device = "printer-b";
  const auto ia = s.insert(a), ib = s.insert(b), ic = s.insert(c);
  s.insert(other);
  const auto q = s.queued_for("printer-a");
  ASSERT_EQ(q.size(), 3u);
  EXPECT_EQ(q[0].id, ib);
  EXPECT_EQ(q[1].id, ia);
  EXPECT_EQ(q[2].id, ic);
  Job done = *s.get(ib);
  done.state = JobState::Running;
  s.update(done);
  EXPECT_EQ(s.queued_for("printer-a").size(), 2u);
}

TEST(JobStore, MigratesAVersionOneDatabase) {
  const auto dir = test::temp_dir();
  std::int64_t id = 0;
  {
    Store old(dir / "jobs.db", 5000, 1);
    EXPECT_EQ(old.schema_version(), 1);
    id = old.insert(sample_job());
    EXPECT_THROW(old.devices(), StoreError);  // no devices table in version 1
  }
  Store s(dir / "jobs.db");
  EXPECT_EQ(s.schema_version(), 2);
  ASSERT_TRUE(s.get(id));
  EXPECT_EQ(s.get(id)->device, "printer-a");
  s.put_device({"cutter-1", "cutter", "silhouette-cameo-4", "sim", "idle", 0});
  s.put_device({"cutter-1", "cutter", "silhouette-cameo-4", "sim", "busy", 0});
  const auto d = s.devices();
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].status, "busy");
}

TEST(JobStore, RefusesAFileThatIsNoDatabase) {
  const auto dir = test::temp_dir();
  {
    std::ofstream(dir / "junk.db") << "this is not a database, just some words long enough to fill a header of sqlite";
  }
  EXPECT_THROW(Store(dir / "junk.db"), StoreError);
}

TEST(Spool, StoresByContentHashAtomically) {
  const auto dir = test::temp_dir();
  Spool sp(dir / "spool");
  const Artifact a = sp.put("layout.json", "{\"sheets\":[]}");
  EXPECT_EQ(a.hash, sha256_hex("{\"sheets\":[]}"));
  EXPECT_EQ(a.bytes, 13u);
  EXPECT_EQ(sp.read(a.hash), "{\"sheets\":[]}");
  const Artifact b = sp.put("other-name.json", "{\"sheets\":[]}");
  EXPECT_EQ(b.hash, a.hash);
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "spool")) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1u);  // same bytes stored once, no temporary left behind
  // Known vector: SHA-256 of "abc".
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Spool, NamesNeverEscape) {
  for (const char* bad : {"", ".", "..", "../x", "a/b", "..\\x", ".hidden", "/etc/passwd", "a\nb"}) EXPECT_FALSE(is_safe_upload_name(bad)) << bad;
  for (const char* good : {"layout.json", "bunny 2.stl", "a..b.gcode"}) EXPECT_TRUE(is_safe_upload_name(good)) << good;
  const auto dir = test::temp_dir();
  Spool sp(dir / "spool");
  EXPECT_THROW(sp.put("../evil", "x"), std::invalid_argument);
  EXPECT_THROW(sp.path_of("../../etc/passwd"), std::invalid_argument);
  EXPECT_THROW(sp.read(std::string(64, 'c')), std::runtime_error);
}

// The daemon configuration's "sim_faults" (jobs/sim_faults.hpp): values read, absent means
// off, bad values and unknown fields named with the file.
TEST(SimFaults, ConfigReadAndBadFieldsNamed) {
  const auto c = coverit::jobs::parse_config(
      R"({"devices": {"c": "sim:generic-hpgl-serial"}, "sim_faults": {"seed": 3, "corrupt": 0.01, "stall": 1, "stall_s": 0.5}})", "cfg.json");
  EXPECT_TRUE(c.sim_faults.enabled);
  EXPECT_EQ(c.sim_faults.seed, 3u);
  EXPECT_DOUBLE_EQ(c.sim_faults.corrupt, 0.01);
  EXPECT_DOUBLE_EQ(c.sim_faults.stall_s, 0.5);
  EXPECT_FALSE(coverit::jobs::parse_config(R"({"devices": {"c": "sim:generic-hpgl-serial"}})", "cfg.json").sim_faults.enabled);
  for (const char* bad : {R"("sim_faults": {"corrupt": 2})", R"("sim_faults": {"stall_s": 0})", R"("sim_faults": {"oops": 1})", R"("sim_faults": 5)"}) {
    try {
      coverit::jobs::parse_config(std::string(R"({"devices": {"c": "sim:generic-hpgl-serial"}, )") + bad + "}", "cfg.json");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("sim_faults"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cfg.json"), std::string::npos) << e.what();
    }
  }
}
