// coveritd as a process: mixed jobs on four simulated devices, the daemon killed with
// SIGKILL at random moments and restarted each time: no job lost or duplicated, every
// interrupted job resumable, each resumed cut re-cuts none of the paths it had confirmed,
// and all jobs end done. Also: a bad config file exits 1 naming the field.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <random>
#include <set>

#include "tests/jobs/daemon_harness.hpp"
#include "tests/jobs/fixtures.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using namespace std::chrono_literals;
using nlohmann::json;

namespace {

json get_jobs(const jobs::ClientOptions& c) {
  const auto r = jobs::http_request(c, "GET", "/api/v1/jobs");
  EXPECT_EQ(r.status, 200) << r.error;
  return r.json()["jobs"];
}

}  // namespace

TEST(Coveritd, BadConfigExitsOneNamingTheField) {
  const auto dir = test::temp_dir();
  std::ofstream(dir / "bad.json") << R"({"devices": {"c": {"profile": "no-such-profile", "port": "sim"}}})";
  const auto r = test::run_bin("coveritd", "--config " + (dir / "bad.json").string() + " --data-dir " + (dir / "d").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("devices.c"), std::string::npos) << r.err;
  std::ofstream(dir / "bad2.json") << R"({"devices": {}, "port": "eighty"})";
  const auto r2 = test::run_bin("coveritd", "--config " + (dir / "bad2.json").string() + " --data-dir " + (dir / "d").string());
  EXPECT_EQ(r2.exit_code, 1);
  EXPECT_NE(r2.err.find("port"), std::string::npos) << r2.err;
  EXPECT_EQ(test::run_bin("coveritd", "--data-dir " + (dir / "d").string()).exit_code, 2);  // --config is required
}

TEST(Coveritd, KilledAtRandomMomentsLosesAndDuplicatesNothing) {
  const auto dir = test::temp_dir();
  test::DaemonProcess d(test::bin_dir() / "coveritd", dir / "data", 10);
  ASSERT_TRUE(d.start()) << "coveritd did not start; see " << (dir / "data/coveritd.log");
  std::set<std::int64_t> ids;
  const char* devices[] = {"cut-a", "cut-b", "print-a", "print-b"};
  for (int i = 0; i < 16; ++i) {
    const std::string dev = devices[i % 4];
    const bool cut = dev.rfind("cut", 0) == 0;
    const json body = {{"kind", cut ? "cut" : "print"},
                       {"device", dev},
                       {"file", {{"name", cut ? "layout.json" : "part.gcode"}, {"content", cut ? test::square_layout(6 + i % 5) : test::layered_gcode(3 + i % 3, 16)}}}};
    const auto r = jobs::http_request(d.client(), "POST", "/api/v1/jobs", body.dump());
    ASSERT_EQ(r.status, 201) << r.body;
    ids.insert(r.json()["id"].get<std::int64_t>());
  }
  std::random_device rd;
  const unsigned seed = rd();
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> wait_ms(200, 1500);
  std::map<std::int64_t, std::size_t> acked_before_resume;  // cut jobs: paths confirmed when last resumed
  int interrupted_seen = 0;
  for (int k = 0; k < 4; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms(rng)));
    d.kill9();
    ASSERT_TRUE(d.start()) << "restart " << k << " (seed " << seed << ")";
    const json list = get_jobs(d.client());
    std::set<std::int64_t> now;
    for (const auto& j : list) now.insert(j["id"].get<std::int64_t>());
    ASSERT_EQ(now, ids) << "jobs lost or duplicated after kill " << k << " (seed " << seed << ")";
    for (const auto& j : list) {
      const std::string st = j["state"];
      if (st != "interrupted") continue;
      ++interrupted_seen;
      const auto id = j["id"].get<std::int64_t>();
      if (j["kind"] == "cut") acked_before_resume[id] = j["progress"]["paths_acked"].get<std::size_t>();
      const auto r = jobs::http_request(d.client(), "POST", "/api/v1/jobs/" + std::to_string(id) + "/resume");
      EXPECT_EQ(r.status, 200) << r.body;
      EXPECT_EQ(r.json()["state"], "queued");
    }
  }
  // Let everything finish (hang guard only).
  const auto end = std::chrono::steady_clock::now() + 900s;
  json list;
  for (;;) {
    list = get_jobs(d.client());
    bool all = true;
    for (const auto& j : list) {
      const std::string st = j["state"];
      all = all && (st == "done" || st == "failed" || st == "cancelled");
    }
    if (all || std::chrono::steady_clock::now() > end) break;
    std::this_thread::sleep_for(200ms);
  }
  EXPECT_EQ(d.terminate(), 0);
  ASSERT_EQ(list.size(), ids.size());
  for (const auto& j : list) {
    const auto id = j["id"].get<std::int64_t>();
    EXPECT_EQ(j["state"], "done") << "job " << id << ": " << j["error"] << " (seed " << seed << ")";
    if (j["kind"] != "cut") continue;
    EXPECT_EQ(j["progress"]["paths_acked"], j["progress"]["paths_total"]) << id;
    // The recording of the run that finished cut exactly the paths not confirmed before.
    const json arts = j["artifacts"];
    ASSERT_FALSE(arts.empty()) << id;
    // (the daemon is stopped: read the spool directly)
    const std::string hash = arts.back()["hash"];
    std::ifstream in(d.dir() / "spool" / hash);
    const json recording = json::parse(in);
    const std::size_t total = j["progress"]["paths_total"];
    const std::size_t before = acked_before_resume.count(id) ? acked_before_resume[id] : 0;
    EXPECT_EQ(recording["cuts"].size(), total - before) << "job " << id << " re-cut finished paths (seed " << seed << ")";
  }
  std::cout << "kills: 4, interrupted jobs resumed: " << interrupted_seen << ", seed " << seed << "\n";
}

TEST(Coveritd, CoveritClientSendWatchJobsAndExitCodes) {
  const auto dir = test::temp_dir();
  test::DaemonProcess d(test::bin_dir() / "coveritd", dir / "data", 100);
  ASSERT_TRUE(d.start());
  const std::string dd = " --data-dir " + (dir / "data").string();
  std::ofstream(dir / "layout.json") << test::square_layout(3);
  const auto s = test::run_bin("coverit", "send " + (dir / "layout.json").string() + " --device cut-a --json" + dd);
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto id = json::parse(s.out)["jobs"][0].get<std::int64_t>();
  const auto w = test::run_bin("coverit", "watch " + std::to_string(id) + dd);
  EXPECT_EQ(w.exit_code, 0) << w.err;
  EXPECT_NE(w.err.find("done"), std::string::npos) << w.err;
  const auto l = test::run_bin("coverit", "jobs" + dd);
  EXPECT_EQ(l.exit_code, 0);
  EXPECT_NE(l.out.find("done"), std::string::npos) << l.out;
  // The dry-run cut's recording comes back as a file, byte for byte what the API serves.
  const auto art = test::run_bin("coverit", "artifacts " + std::to_string(id) + " --out " + (dir / "got").string() + dd);
  ASSERT_EQ(art.exit_code, 0) << art.err;
  ASSERT_TRUE(std::filesystem::exists(dir / "got" / "recording.json")) << art.out;
  {
    std::ifstream in(dir / "got" / "recording.json");
    std::stringstream ss;
    ss << in.rdbuf();
    const json rec = json::parse(ss.str(), nullptr, false);
    EXPECT_FALSE(rec.is_discarded());
    EXPECT_GT(std::filesystem::file_size(dir / "got" / "recording.json"), 10u);
  }
  // The daemon's devices, as a table and as JSON.
  const auto dv = test::run_bin("coverit", "devices --daemon" + dd);
  ASSERT_EQ(dv.exit_code, 0) << dv.err;
  for (const char* name : {"cut-a", "cut-b", "print-a", "print-b", "silhouette-cameo-4", "idle"})
    EXPECT_NE(dv.out.find(name), std::string::npos) << name << "\n" << dv.out;
  const auto dj = test::run_bin("coverit", "devices --daemon --json" + dd);
  ASSERT_EQ(dj.exit_code, 0) << dj.err;
  const json djs = json::parse(dj.out, nullptr, false);
  ASSERT_FALSE(djs.is_discarded()) << dj.out;
  ASSERT_EQ(djs["devices"].size(), 4u);
  EXPECT_EQ(djs["devices"][0]["status"], "idle");
  EXPECT_EQ(test::run_bin("coverit", "devices --daemon --data-dir " + (dir / "nowhere").string()).exit_code, 1);  // no token
  // A print job keeps the G-code it streamed as print.gcode, fetched with the moves.
  const std::string gcode = test::layered_gcode(2, 8);
  std::ofstream(dir / "part.gcode") << gcode;
  const auto sp = test::run_bin("coverit", "send " + (dir / "part.gcode").string() + " --device print-a --json" + dd);
  ASSERT_EQ(sp.exit_code, 0) << sp.err;
  const auto pid = json::parse(sp.out)["jobs"][0].get<std::int64_t>();
  EXPECT_EQ(test::run_bin("coverit", "watch " + std::to_string(pid) + dd).exit_code, 0);
  const auto pa = test::run_bin("coverit", "artifacts " + std::to_string(pid) + " --out " + (dir / "gotp").string() + dd);
  ASSERT_EQ(pa.exit_code, 0) << pa.err;
  {
    std::ifstream in(dir / "gotp" / "print.gcode");
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(ss.str(), gcode) << pa.out;
    EXPECT_TRUE(std::filesystem::exists(dir / "gotp" / "moves.json")) << pa.out;
  }
  EXPECT_EQ(test::run_bin("coverit", "artifacts 999 --out " + (dir / "got2").string() + dd).exit_code, 1);
  EXPECT_EQ(test::run_bin("coverit", "cancel 999" + dd).exit_code, 1);      // no such job: refused
  EXPECT_EQ(test::run_bin("coverit", "resume " + std::to_string(id) + dd).exit_code, 1);  // done: conflict
  EXPECT_EQ(test::run_bin("coverit", "send " + (dir / "layout.json").string() + " --device nope" + dd).exit_code, 1);
  EXPECT_EQ(d.terminate(), 0);
  EXPECT_EQ(test::run_bin("coverit", "jobs" + dd).exit_code, 3);  // daemon gone
  EXPECT_EQ(test::run_bin("coverit", "jobs --data-dir " + (dir / "nowhere").string()).exit_code, 1);  // no token
}
