// bench_soak: the issue-13 soak test. coveritd in dry-run mode with five simulated devices
// (GP-GL, HP-GL and GRBL cutters, two Marlin printers), fault injection on in every
// simulator (corrupted bytes, lost replies, stalls, disconnects: jobs/sim_faults.hpp),
// cut and print jobs submitted continuously through the API and through `coverit send`,
// the daemon killed with SIGKILL and restarted at random moments during the first 60 % of
// the run (the rest is a steady phase where memory and descriptors must stay flat), every
// interrupted job resumed through the API, then a drain until every job is final.
// Verdict (exit 1 on fail): every job done, or failed with an error while a fault was
// injected into one of its runs; none lost (an acknowledged submission missing), none
// doubled (a file name twice), none unknown; every cut recording a run of the planned
// paths in plan order (a done job's last run exactly the paths not confirmed before);
// every done print's last run executing the file's moves (after at most the resume
// preamble's); RSS of coveritd flat in the steady phase; descriptors of the idle daemon
// the same at the start and at the end.
//   bench_soak [--minutes M=30] [--sim-speed K=20] [--seed S] [--kill-min-s A=8] [--kill-max-s B=40] [--keep]
#include <dirent.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>

#include "devices/plan/layout_input.hpp"
#include "devices/plan/plan.hpp"
#include "devices/profile/cutter_profile.hpp"
#include "tests/jobs/daemon_harness.hpp"
#include "tests/jobs/fixtures.hpp"

using nlohmann::json;
using namespace coverit;
namespace fs = std::filesystem;
using SteadyClock = std::chrono::steady_clock;

namespace {

struct Args {
  double minutes = 30;
  double sim_speed = 20;
  unsigned seed = std::random_device{}();
  double kill_min_s = 8, kill_max_s = 40;
  bool keep = false;
};

struct DeviceSpec {
  const char* name;
  const char* profile;
  bool cutter;
};
const DeviceSpec kDevices[] = {{"cut-gpgl", "silhouette-cameo-4", true},
                               {"cut-hpgl", "generic-hpgl-serial", true},
                               {"cut-grbl", "grbl-drag-knife", true},
                               {"print-marlin", "generic-marlin2", false},
                               {"print-prusa", "prusa-mk3s", false}};

struct Submission {
  std::string name, device, text;
  bool cut = true, via_cli = false;
  std::optional<std::int64_t> id;  // acknowledged (201 / CLI exit 0)
};

struct Sample {
  double t = 0;  // s since the start
  long rss_kb = 0;
  int fds = 0;
  int process = 0;  // how many restarts before it
};

long rss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  return 0;
}

int fd_count(pid_t pid) {
  DIR* d = ::opendir(("/proc/" + std::to_string(pid) + "/fd").c_str());
  if (!d) return 0;
  int n = 0;
  while (const dirent* e = ::readdir(d))
    if (e->d_name[0] != '.') ++n;
  ::closedir(d);
  return n;
}

json list_jobs(const jobs::ClientOptions& c) {
  const auto r = jobs::http_request(c, "GET", "/api/v1/jobs");
  const json j = r.status == 200 ? r.json() : json();
  return j.is_object() && j.contains("jobs") ? j["jobs"] : json();
}

// --- what the file says -----------------------------------------------------------------

std::vector<devices::PolylineMm> planned_paths(const std::string& layout, const std::string& profile_id) {
  const auto profile = devices::find_cutter_profile(devices::default_cutter_profile_dir(), profile_id);
  const auto sheets = devices::parse_layout(layout, "layout.json");
  std::vector<devices::PolylineMm> out;
  for (const auto& step : devices::plan_cuts(sheets.at(0), profile).steps)
    out.insert(out.end(), step.polylines.begin(), step.polylines.end());
  return out;
}

double tolerance_mm(const std::string& profile_id) {
  const auto profile = devices::find_cutter_profile(devices::default_cutter_profile_dir(), profile_id);
  return 1.0 / profile.units_per_mm + 0.002;  // device rounding + the recording's 3 decimals
}

bool same_polyline(const devices::PolylineMm& a, const json& rec, double tol, bool allow_prefix) {
  if (rec.size() > a.size() || (!allow_prefix && rec.size() != a.size())) return false;
  for (std::size_t i = 0; i < rec.size(); ++i)
    if (std::hypot(a[i].x - rec[i][0].get<double>(), a[i].y - rec[i][1].get<double>()) > tol) return false;
  return true;
}

// A recording is a run of the plan: cuts[i] == plan[first + i] (the last may be a
// prefix when the run ended early). Returns `first`, or nullopt.
std::optional<std::size_t> recording_offset(const std::vector<devices::PolylineMm>& plan, const json& cuts, double tol, bool complete) {
  if (cuts.empty()) return plan.size();
  for (std::size_t first = 0; first + cuts.size() <= plan.size(); ++first) {
    bool ok = true;
    for (std::size_t i = 0; ok && i < cuts.size(); ++i)
      ok = same_polyline(plan[first + i], cuts[i], tol, !complete && i + 1 == cuts.size());
    if (ok) return first;
  }
  return std::nullopt;
}

struct FileMove {
  std::optional<double> x, y, z, e;
};

std::vector<FileMove> file_moves(const std::string& gcode) {
  std::vector<FileMove> out;
  std::istringstream in(gcode);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("G28", 0) == 0) {  // homing: the simulator records it as a move (to where the profile homes)
      out.push_back({});
      continue;
    }
    if (line.rfind("G1 ", 0) != 0 && line.rfind("G0 ", 0) != 0) continue;
    FileMove m;
    std::istringstream w(line.substr(3));
    std::string word;
    while (w >> word) {
      const double v = std::strtod(word.c_str() + 1, nullptr);
      if (word[0] == 'X') m.x = v;
      if (word[0] == 'Y') m.y = v;
      if (word[0] == 'Z') m.z = v;
      if (word[0] == 'E') m.e = v;
    }
    if (m.x || m.y || m.z || m.e) out.push_back(m);  // a feed-only G1 is no move
  }
  return out;
}

// How many leading moves of the run are not the file's (the resume preamble's), matching
// the file's moves from its end backwards; nullopt when the match stops early.
std::optional<std::size_t> print_preamble_moves(const std::vector<FileMove>& file, const json& moves, std::size_t max_preamble) {
  auto same = [](const FileMove& f, const json& m) {
    auto near = [](std::optional<double> want, double got) { return !want || std::abs(*want - got) <= 0.002; };
    return near(f.x, m[1].get<double>()) && near(f.y, m[2].get<double>()) && near(f.z, m[3].get<double>()) && near(f.e, m[4].get<double>());
  };
  std::vector<json> ran;  // every executed move of the run
  for (const auto& m : moves) ran.push_back(m);
  std::size_t i = ran.size(), k = file.size();
  while (i > 0 && k > 0 && same(file[k - 1], ran[i - 1])) {
    --i;
    --k;
  }
  if (i > max_preamble) return std::nullopt;
  return i;
}

// --- the run --------------------------------------------------------------------------

struct CliChild {
  pid_t pid = -1;
  std::size_t submission = 0;
  fs::path out;
};

pid_t spawn(const std::vector<std::string>& args, const fs::path& out) {
  std::vector<char*> argv;
  std::vector<std::string> a = args;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, (out.string() + ".err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

int run(const Args& a) {
  const fs::path root = fs::temp_directory_path() / ("coverit_soak_" + std::to_string(::getpid()));
  const fs::path data = root / "data", files = root / "files";
  fs::remove_all(root);
  fs::create_directories(files);
  const fs::path bin(COVERIT_BENCH_BIN_DIR);
  json cfg = {{"sim_faults", {{"seed", a.seed}, {"corrupt", 0.0005}, {"lose_reply", 0.002}, {"stall", 0.15}, {"stall_s", 2.0},
                              {"disconnect", 0.06}, {"cutter_bytes", 2500}}}};
  for (const auto& d : kDevices) cfg["devices"][d.name] = std::string("sim:") + d.profile;
  test::DaemonProcess daemon(bin / "coveritd", data, a.sim_speed, cfg.dump());
  std::mt19937 rng(a.seed);
  const auto t0 = SteadyClock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(SteadyClock::now() - t0).count(); };
  const double total_s = a.minutes * 60, kill_until_s = 0.6 * total_s;

  if (!daemon.start()) {
    std::fprintf(stderr, "bench_soak: coveritd did not start (see %s/coveritd.log)\n", data.c_str());
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const int fds_idle_start = fd_count(daemon.pid());
  const long rss_start = rss_kb(daemon.pid());

  std::vector<Submission> subs;
  std::vector<CliChild> children;
  std::vector<Sample> samples;
  std::map<std::int64_t, std::vector<std::size_t>> resumed_at;  // job -> paths_acked at each resume
  std::size_t restarts = 0, resumes = 0, api_refused = 0;
  std::uniform_real_distribution<double> kill_gap(a.kill_min_s, a.kill_max_s);
  double next_kill = kill_gap(rng), next_submit = 0, next_poll = 0, next_sample = 0;
  std::size_t turn = 0;
  auto reap = [&](bool wait) {
    for (auto it = children.begin(); it != children.end();) {
      int st = 0;
      const pid_t r = ::waitpid(it->pid, &st, wait ? 0 : WNOHANG);
      if (r == 0) {
        ++it;
        continue;
      }
      if (r == it->pid && WIFEXITED(st) && WEXITSTATUS(st) == 0) {
        std::ifstream in(it->out);
        const json j = json::parse(in, nullptr, false);
        if (j.is_object() && j.contains("jobs") && j["jobs"].size() == 1) subs[it->submission].id = j["jobs"][0].get<std::int64_t>();
      }
      it = children.erase(it);
    }
  };
  auto sample = [&] {
    if (daemon.pid() > 0) samples.push_back({elapsed(), rss_kb(daemon.pid()), fd_count(daemon.pid()), static_cast<int>(restarts)});
  };
  auto resume_interrupted = [&](const json& list) {
    for (const auto& j : list) {
      if (j["state"] != "interrupted") continue;
      const auto id = j["id"].get<std::int64_t>();
      const auto r = jobs::http_request(daemon.client(), "POST", "/api/v1/jobs/" + std::to_string(id) + "/resume");
      if (r.status != 200) continue;
      ++resumes;
      resumed_at[id].push_back(j["progress"]["paths_acked"].get<std::size_t>());
    }
  };
  // The jobs not yet final, read one by one (GET jobs/ID), new ones found by probing the
  // next ids (they are sequential): the soak's own load on the daemon stays the same as
  // the store grows (GET jobs returns every job: its reply grows with the history).
  std::map<std::int64_t, json> open;
  std::int64_t next_probe = 1;
  auto poll_open = [&]() -> json {
    json out = json::array();
    for (auto it = open.begin(); it != open.end();) {
      const auto r = jobs::http_request(daemon.client(), "GET", "/api/v1/jobs/" + std::to_string(it->first));
      if (r.status != 200) return json();  // the daemon is down: nothing known this round
      it->second = r.json();
      const std::string st = it->second["state"].get<std::string>();
      if (st == "done" || st == "failed" || st == "cancelled") {
        it = open.erase(it);
      } else {
        out.push_back(it->second);
        ++it;
      }
    }
    for (;;) {
      const auto r = jobs::http_request(daemon.client(), "GET", "/api/v1/jobs/" + std::to_string(next_probe));
      if (r.status == 0) return json();
      if (r.status != 200) break;
      ++next_probe;
      const json j = r.json();
      const std::string st = j["state"].get<std::string>();
      if (st != "done" && st != "failed" && st != "cancelled") {
        open[j["id"].get<std::int64_t>()] = j;
        out.push_back(j);
      }
    }
    return out;
  };
  auto all_final = [](const json& list) {
    if (!list.is_array()) return false;
    for (const auto& j : list)
      if (j["state"] != "done" && j["state"] != "failed" && j["state"] != "cancelled") return false;
    return true;
  };

  bool ok = true;
  while (elapsed() < total_s && ok) {
    const double now = elapsed();
    reap(false);
    if (now >= next_sample) {
      sample();
      next_sample = now + 1;
    }
    json list;
    if (now >= next_poll) {
      list = poll_open();
      resume_interrupted(list);
      next_poll = now + 1;
    }
    if (now >= next_submit && list.is_array()) {
      // Keep each device's backlog at two jobs at most, so the queue does not grow without end.
      const DeviceSpec& d = kDevices[turn % std::size(kDevices)];
      std::size_t pending = 0;
      for (const auto& j : list)
        if (j["device"] == d.name && j["state"] != "done" && j["state"] != "failed" && j["state"] != "cancelled") ++pending;
      if (pending < 2) {
        Submission s;
        const std::size_t k = subs.size();
        char name[64];
        std::snprintf(name, sizeof name, "soak-%05zu.%s", k, d.cutter ? "json" : "gcode");
        s.name = name;
        s.device = d.name;
        s.cut = d.cutter;
        s.text = d.cutter ? test::square_layout(3 + static_cast<int>(k % 6)) : test::layered_gcode(2 + static_cast<int>(k % 3), 12);
        s.via_cli = k % 2 == 1;
        subs.push_back(s);
        if (s.via_cli) {
          std::ofstream(files / s.name) << s.text;
          const fs::path out = files / (s.name + ".out");
          const pid_t pid = spawn({(bin / "coverit").string(), "send", (files / s.name).string(), "--device", d.name, "--json", "--data-dir", data.string()}, out);
          if (pid > 0) children.push_back({pid, k, out});
        } else {
          const json body = {{"kind", d.cutter ? "cut" : "print"}, {"device", d.name}, {"file", {{"name", s.name}, {"content", s.text}}}};
          const auto r = jobs::http_request(daemon.client(), "POST", "/api/v1/jobs", body.dump());
          if (r.status == 201) subs.back().id = r.json()["id"].get<std::int64_t>();
          else if (r.status != 0) {
            ++api_refused;
            std::fprintf(stderr, "bench_soak: submission refused (%d): %s\n", r.status, r.body.c_str());
          }
        }
      }
      ++turn;
      next_submit = now + 0.4;
    }
    if (now >= next_kill && now < kill_until_s) {
      sample();
      daemon.kill9();
      ++restarts;
      if (!daemon.start()) {
        std::fprintf(stderr, "bench_soak: coveritd did not restart (see %s/coveritd.log)\n", data.c_str());
        ok = false;
        break;
      }
      sample();
      resume_interrupted(poll_open());
      next_kill = now + kill_gap(rng);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // Drain: no more submissions; resume what is interrupted until every job is final.
  reap(true);
  const double drain_start = elapsed();
  json list;
  while (ok && elapsed() - drain_start < 600) {
    const json pending = poll_open();
    if (pending.is_array() && pending.empty() && all_final(list_jobs(daemon.client()))) break;
    resume_interrupted(pending);
    if (elapsed() >= next_sample) {
      sample();
      next_sample = elapsed() + 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  const double drain_s = elapsed() - drain_start;
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const int fds_idle_end = daemon.pid() > 0 ? fd_count(daemon.pid()) : -1;
  sample();
  list = list_jobs(daemon.client());  // every job, once, for the checks
  const pid_t last_pid = daemon.pid();
  (void)last_pid;
  daemon.terminate();

  // --- checks -------------------------------------------------------------------------
  std::map<std::string, std::size_t> outcome, faults, failed_errors, failed_by_faults;
  std::size_t lost = 0, doubled = 0, unknown = 0, unanswered = 0, unanswered_arrived = 0, stuck = 0, path_bad = 0, recordings = 0,
              unexplained_failures = 0, resumed_done = 0, print_moves_checked = 0;
  {
    std::ifstream in(data / "sim_faults.jsonl");
    std::string line;
    std::map<std::pair<std::int64_t, int>, std::set<std::string>> run_faults;  // (job, run) -> kinds
    while (std::getline(in, line)) {
      const json f = json::parse(line, nullptr, false);  // a kill may cut the last line short
      if (!f.is_object()) continue;
      ++faults[f["kind"].get<std::string>()];
      run_faults[{f["job"].get<std::int64_t>(), f["run"].get<int>()}].insert(f["kind"].get<std::string>());
    }
    std::map<std::string, const Submission*> by_name;
    for (const auto& s : subs) by_name[s.name] = &s;
    std::map<std::string, std::size_t> seen;
    std::map<std::string, std::vector<devices::PolylineMm>> plans;
    std::map<std::string, double> tol;
    for (const auto& d : kDevices)
      if (d.cutter) tol[d.name] = tolerance_mm(d.profile);
    for (const auto& j : list) {
      const std::string name = j["input"]["name"].get<std::string>();
      const std::string state = j["state"].get<std::string>();
      ++seen[name];
      const auto it = by_name.find(name);
      if (it == by_name.end()) {
        ++unknown;
        continue;
      }
      const Submission& s = *it->second;
      const auto id = j["id"].get<std::int64_t>();
      ++outcome[state];
      if (state != "done" && state != "failed") ++stuck;
      if (state == "failed") {
        ++failed_errors[j["error"].get<std::string>().substr(0, 60)];
        // The run that failed (the last one) must have met a fault.
        const auto rf = run_faults.find({id, j["runs"].get<int>()});
        std::string kinds;
        if (rf != run_faults.end())
          for (const auto& k : rf->second) kinds += (kinds.empty() ? "" : "+") + k;
        ++failed_by_faults[s.device.substr(0, s.device.find('-')) + " run met " + (kinds.empty() ? "no fault" : kinds)];
        if (j["error"].get<std::string>().empty() || kinds.empty()) {
          ++unexplained_failures;
          std::fprintf(stderr, "bench_soak: job %lld (%s) failed in a run without an injected fault: %s\n", static_cast<long long>(id), name.c_str(),
                       j["error"].get<std::string>().c_str());
        }
      }
      if (state == "done" && resumed_at.count(id)) ++resumed_done;
      // Every run's recording against the file.
      std::vector<json> runs;
      for (const auto& art : j["artifacts"])
        if (art["name"] == (s.cut ? "recording.json" : "moves.json")) {
          std::ifstream f(data / "spool" / art["hash"].get<std::string>());
          runs.push_back(json::parse(f, nullptr, false));
        }
      if (s.cut) {
        const std::string profile = [&] {
          for (const auto& d : kDevices)
            if (s.device == d.name) return std::string(d.profile);
          return std::string();
        }();
        if (!plans.count(name)) plans[name] = planned_paths(s.text, profile);
        const auto& plan = plans[name];
        for (std::size_t r = 0; r < runs.size(); ++r) {
          ++recordings;
          const bool last_done = state == "done" && r + 1 == runs.size();
          const auto first = runs[r].is_object() ? recording_offset(plan, runs[r]["cuts"], tol[s.device], last_done) : std::nullopt;
          const std::size_t want_first = resumed_at.count(id) ? resumed_at[id].back() : 0;
          const bool good = first && (!last_done || (*first == want_first && *first + runs[r]["cuts"].size() == plan.size()));
          if (!good) {
            ++path_bad;
            std::fprintf(stderr, "bench_soak: job %lld (%s on %s) run %zu: the recording (%zu cuts) is not the planned paths %s\n",
                         static_cast<long long>(id), name.c_str(), s.device.c_str(), r + 1, runs[r].is_object() ? runs[r]["cuts"].size() : 0,
                         first ? ("from " + std::to_string(*first) + ", want from " + std::to_string(want_first)).c_str() : "in order");
          }
        }
        if (state == "done" && runs.empty()) ++path_bad;
      } else if (state == "done") {
        ++print_moves_checked;
        const auto moves = file_moves(s.text);
        const auto pre = runs.empty() || !runs.back().is_object() ? std::nullopt : print_preamble_moves(moves, runs.back()["moves"], resumed_at.count(id) ? 6 : 0);
        const std::size_t ran = runs.empty() || !runs.back().is_object() ? 0 : runs.back()["moves"].size();
        if (!pre || (!resumed_at.count(id) && ran != moves.size())) {
          ++path_bad;
          std::fprintf(stderr, "bench_soak: job %lld (%s on %s): the executed moves (%zu) are not the file's (%zu)\n", static_cast<long long>(id),
                       name.c_str(), s.device.c_str(), ran, moves.size());
        }
      }
    }
    for (const auto& s : subs) {
      const std::size_t n = seen.count(s.name) ? seen[s.name] : 0;
      if (n > 1) ++doubled;
      if (s.id && n == 0) ++lost;
      if (!s.id) {
        ++unanswered;
        if (n) ++unanswered_arrived;
      }
    }
  }

  // Memory and descriptors over time.
  std::vector<Sample> steady;
  for (const auto& s : samples)
    if (s.t > kill_until_s + 5 && static_cast<std::size_t>(s.process) == restarts) steady.push_back(s);
  double rss_first = 0, rss_last = 0;
  if (steady.size() >= 6) {
    const std::size_t third = steady.size() / 3;
    for (std::size_t i = 0; i < third; ++i) rss_first += steady[i].rss_kb;
    for (std::size_t i = steady.size() - third; i < steady.size(); ++i) rss_last += steady[i].rss_kb;
    rss_first /= static_cast<double>(third);
    rss_last /= static_cast<double>(third);
  }
  long peak = 0;
  for (const auto& s : samples) peak = std::max(peak, s.rss_kb);
  const bool rss_flat = steady.size() >= 6 && rss_last <= rss_first * 1.10 + 4096;
  const bool fds_flat = fds_idle_end >= 0 && std::abs(fds_idle_end - fds_idle_start) <= 2;

  std::size_t cli = 0, api = 0;
  for (const auto& s : subs) (s.via_cli ? cli : api)++;
  std::printf("bench_soak: %.1f min (kills during the first %.1f min), sim speed %g, seed %u\n", total_s / 60, kill_until_s / 60, a.sim_speed, a.seed);
  std::printf("%-34s %8zu  (API %zu, CLI %zu)\n", "jobs submitted", subs.size(), api, cli);
  std::printf("%-34s %8zu  (%zu of them reached the daemon)\n", "submissions unanswered (kill)", unanswered, unanswered_arrived);
  for (const char* st : {"done", "failed", "cancelled", "interrupted", "queued", "running", "paused"})
    if (outcome.count(st)) std::printf("%-34s %8zu\n", (std::string("  ") + st).c_str(), outcome[st]);
  std::printf("%-34s %8zu\n", "  done after interrupt + resume", resumed_done);
  std::printf("%-34s %8zu\n", "lost", lost);
  std::printf("%-34s %8zu\n", "doubled", doubled);
  std::printf("%-34s %8zu\n", "unknown jobs", unknown);
  std::printf("%-34s %8zu\n", "not final after the drain", stuck);
  std::printf("%-34s %8zu\n", "failed in a run without a fault", unexplained_failures);
  std::printf("%-34s %8zu  (%zu cut recordings, %zu done prints checked)\n", "runs whose path differs from file", path_bad, recordings, print_moves_checked);
  std::printf("%-34s %8zu\n", "daemon kill -9 + restarts", restarts);
  std::printf("%-34s %8zu\n", "resumes through the API", resumes);
  std::printf("faults injected by kind:\n");
  for (const auto& [k, n] : faults) std::printf("  %-32s %8zu\n", k.c_str(), n);
  std::printf("failed jobs by the faults of their failing run:\n");
  for (const auto& [k, n] : failed_by_faults) std::printf("  %4zu  %s\n", n, k.c_str());
  std::printf("failure errors (first 60 characters):\n");
  for (const auto& [e, n] : failed_errors) std::printf("  %4zu  %s\n", n, e.c_str());
  std::printf("%-34s %8.1f MiB (at start %.1f)\n", "peak RSS of coveritd", peak / 1024.0, rss_start / 1024.0);
  std::printf("%-34s %8.1f -> %.1f MiB (%zu samples)  %s\n", "steady-phase RSS, first -> last 1/3", rss_first / 1024, rss_last / 1024, steady.size(),
              rss_flat ? "flat" : "GROWS");
  std::printf("%-34s %8d -> %d  %s\n", "open fds of the idle daemon", fds_idle_start, fds_idle_end, fds_flat ? "flat" : "LEAK");
  std::printf("%-34s %8.1f s\n", "drain time", drain_s);
  std::printf("RSS / fds over time (every ~%0.0f s; * = a restarted process):\n", std::max(1.0, total_s / 20));
  std::printf("  %8s %9s %5s %8s\n", "t (s)", "RSS MiB", "fds", "process");
  double next_row = 0;
  for (const auto& s : samples)
    if (s.t >= next_row) {
      std::printf("  %8.0f %9.1f %5d %7d%s\n", s.t, s.rss_kb / 1024.0, s.fds, s.process, s.process ? "*" : "");
      next_row = s.t + std::max(1.0, total_s / 20);
    }
  const bool pass = ok && lost == 0 && doubled == 0 && unknown == 0 && stuck == 0 && unexplained_failures == 0 && path_bad == 0 && rss_flat &&
                    fds_flat && api_refused == 0 && outcome["done"] > 0;
  std::printf("verdict: %s\n", pass ? "PASS" : "FAIL");
  if (!a.keep && pass) fs::remove_all(root);
  else std::printf("data kept in %s\n", root.c_str());
  return pass ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> double {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_soak: %s needs a value\n", k.c_str());
        std::exit(2);
      }
      char* end = nullptr;
      const double v = std::strtod(argv[++i], &end);
      if (!end || *end || !std::isfinite(v)) {
        std::fprintf(stderr, "bench_soak: %s: not a number: %s\n", k.c_str(), argv[i]);
        std::exit(2);
      }
      return v;
    };
    if (k == "--minutes") a.minutes = value();
    else if (k == "--sim-speed") a.sim_speed = value();
    else if (k == "--seed") a.seed = static_cast<unsigned>(value());
    else if (k == "--kill-min-s") a.kill_min_s = value();
    else if (k == "--kill-max-s") a.kill_max_s = value();
    else if (k == "--keep") a.keep = true;
    else {
      std::fprintf(stderr, "usage: bench_soak [--minutes M=30] [--sim-speed K=20] [--seed S] [--kill-min-s A=8] [--kill-max-s B=40] [--keep]\n");
      return 2;
    }
  }
  if (!(a.minutes > 0) || !(a.sim_speed > 0) || !(a.kill_min_s > 0) || a.kill_max_s < a.kill_min_s) {
    std::fprintf(stderr, "bench_soak: --minutes, --sim-speed and --kill-min-s must be > 0, --kill-max-s >= --kill-min-s\n");
    return 2;
  }
  return run(a);
}
