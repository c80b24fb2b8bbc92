// bench_jobs: the issue-11 acceptance run. N mixed jobs (cuts and prints, default 50) on
// four simulated devices (2 cutters, 2 printers) through coveritd, once undisturbed (the
// baseline) and once with the daemon killed by SIGKILL at K random moments (default 20)
// and restarted, every interrupted job resumed through the API. Prints a table: jobs
// done, lost, duplicated, interrupted and resumed, cut paths re-cut, wall time, and the
// wall-time ratio against the baseline.
//   bench_jobs [JOBS] [KILLS] [SIM_SPEED]
#include <cstdio>
#include <map>
#include <random>
#include <set>

#include "jobs/store.hpp"
#include "tests/jobs/daemon_harness.hpp"
#include "tests/jobs/fixtures.hpp"

using nlohmann::json;
using namespace coverit;

namespace {

struct Outcome {
  std::size_t jobs = 0, done = 0, lost = 0, duplicated = 0, interrupted = 0, recut = 0, kills = 0, max_per_device = 0;
  double seconds = 0;
  bool ok = true;
};

json list_jobs(const jobs::ClientOptions& c) {
  const auto r = jobs::http_request(c, "GET", "/api/v1/jobs");
  return r.status == 200 ? r.json()["jobs"] : json::array();
}

Outcome run(const std::filesystem::path& dir, int n, int kills, double sim_speed, unsigned seed) {
  Outcome o;
  std::filesystem::remove_all(dir);
  test::DaemonProcess d(std::filesystem::path(COVERIT_BENCH_BIN_DIR) / "coveritd", dir, sim_speed);
  if (!d.start()) {
    std::fprintf(stderr, "bench_jobs: coveritd did not start (see %s/coveritd.log)\n", dir.c_str());
    o.ok = false;
    return o;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const char* devices[] = {"cut-a", "cut-b", "print-a", "print-b"};
  std::vector<std::int64_t> ids;
  for (int i = 0; i < n; ++i) {
    const std::string dev = devices[i % 4];
    const bool cut = dev[0] == 'c';
    const json body = {{"kind", cut ? "cut" : "print"},
                       {"device", dev},
                       {"file", {{"name", cut ? "layout.json" : "part.gcode"}, {"content", cut ? test::square_layout(6 + i % 7) : test::layered_gcode(3 + i % 4, 16)}}}};
    const auto r = jobs::http_request(d.client(), "POST", "/api/v1/jobs", body.dump());
    if (r.status != 201) {
      std::fprintf(stderr, "bench_jobs: submit refused: %s\n", r.body.c_str());
      o.ok = false;
      return o;
    }
    ids.push_back(r.json()["id"].get<std::int64_t>());
  }
  o.jobs = ids.size();
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> wait_ms(200, 2500);
  std::map<std::int64_t, std::size_t> acked;
  auto all_final = [](const json& list) {
    for (const auto& j : list)
      if (j["state"] != "done" && j["state"] != "failed" && j["state"] != "cancelled") return false;
    return true;
  };
  for (int k = 0; k < kills && !all_final(list_jobs(d.client())); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms(rng)));
    d.kill9();
    ++o.kills;
    if (!d.start()) {
      o.ok = false;
      return o;
    }
    for (const auto& j : list_jobs(d.client())) {
      if (j["state"] != "interrupted") continue;
      ++o.interrupted;
      const auto id = j["id"].get<std::int64_t>();
      if (j["kind"] == "cut") acked[id] = j["progress"]["paths_acked"].get<std::size_t>();
      jobs::http_request(d.client(), "POST", "/api/v1/jobs/" + std::to_string(id) + "/resume");
    }
  }
  json list;
  const auto guard = std::chrono::steady_clock::now() + std::chrono::hours(1);
  while (!all_final(list = list_jobs(d.client())) && std::chrono::steady_clock::now() < guard)
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  d.terminate();
  std::multiset<std::int64_t> seen;
  for (const auto& j : list) {
    seen.insert(j["id"].get<std::int64_t>());
    if (j["state"] == "done") ++o.done;
    if (j["kind"] == "cut" && !j["artifacts"].empty()) {
      std::ifstream in(dir / "spool" / j["artifacts"].back()["hash"].get<std::string>());
      const std::size_t cuts = json::parse(in)["cuts"].size();
      const std::size_t want = j["progress"]["paths_total"].get<std::size_t>() - (acked.count(j["id"]) ? acked[j["id"]] : 0);
      if (cuts > want) o.recut += cuts - want;
    }
  }
  for (auto id : ids)
    if (!seen.count(id)) ++o.lost;
  o.duplicated = seen.size() - std::set<std::int64_t>(seen.begin(), seen.end()).size();
  // Jobs at once per device, from the durable event log (a kill leaves a job "running"
  // until the restart marks it interrupted: that ends it too).
  jobs::Store store(dir / "jobs.db");
  std::map<std::int64_t, std::string> device_of;
  for (const auto& j : store.list()) device_of[j.id] = j.device;
  std::map<std::string, std::set<std::int64_t>> running;
  for (const auto& e : store.events_after(0, 1u << 30)) {
    if (e.type != "state") continue;
    auto& r = running[device_of[e.job_id]];
    if (e.data["state"] == "running" && e.data["from"] == "queued") r.insert(e.job_id);
    else if (e.data["state"] != "paused" && e.data["state"] != "running") r.erase(e.job_id);
    o.max_per_device = std::max(o.max_per_device, r.size());
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 50;
  const int kills = argc > 2 ? std::atoi(argv[2]) : 20;
  const double speed = argc > 3 ? std::atof(argv[3]) : 20;
  if (n <= 0 || kills < 0 || !(speed > 0)) {
    std::fprintf(stderr, "usage: bench_jobs [JOBS>0] [KILLS>=0] [SIM_SPEED>0]\n");
    return 2;
  }
  const unsigned seed = std::random_device{}();
  const auto root = std::filesystem::temp_directory_path() / ("coverit_bench_jobs_" + std::to_string(::getpid()));
  const Outcome base = run(root / "baseline", n, 0, speed, seed);
  const Outcome hit = run(root / "killed", n, kills, speed, seed);
  std::printf("%-22s %8s %8s\n", "", "baseline", "kill -9");
  std::printf("%-22s %8zu %8zu\n", "jobs", base.jobs, hit.jobs);
  std::printf("%-22s %8zu %8zu\n", "done", base.done, hit.done);
  std::printf("%-22s %8zu %8zu\n", "lost", base.lost, hit.lost);
  std::printf("%-22s %8zu %8zu\n", "duplicated", base.duplicated, hit.duplicated);
  std::printf("%-22s %8zu %8zu\n", "kills", base.kills, hit.kills);
  std::printf("%-22s %8zu %8zu\n", "interrupted, resumed", base.interrupted, hit.interrupted);
  std::printf("%-22s %8zu %8zu\n", "cut paths re-cut", base.recut, hit.recut);
  std::printf("%-22s %8zu %8zu\n", "max jobs on a device", base.max_per_device, hit.max_per_device);
  std::printf("%-22s %8.1f %8.1f\n", "wall time (s)", base.seconds, hit.seconds);
  std::printf("ratio kill -9 / baseline wall time: %.2f (seed %u)\n", base.seconds > 0 ? hit.seconds / base.seconds : 0, seed);
  std::filesystem::remove_all(root);
  const bool ok = base.ok && hit.ok && hit.done == hit.jobs && hit.lost == 0 && hit.duplicated == 0 && hit.recut == 0 && hit.max_per_device <= 1 && base.max_per_device <= 1;
  return ok ? 0 : 1;
}
