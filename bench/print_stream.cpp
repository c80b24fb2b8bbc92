// bench_print_stream: Marlin streaming of a short-segment G-code file (default 100k lines)
// to the printer simulator at 115200 baud with a 2 ms round trip, ping-pong against
// ADVANCED_OK windowing, in one run. The baseline is the line-rate limit: baud/10 bytes/s
// divided by the mean bytes of a numbered line as sent. Then the same file with 1 % of the
// bytes corrupted in both directions (unpaced, motion 2000x): lines lost, lines run twice,
// moves that differ from the file's.
//   bench_print_stream [LINES] [LATENCY_MS]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "devices/driver/marlin_driver.hpp"
#include "devices/protocol/marlin.hpp"
#include "simulators/marlin_sim.hpp"

using namespace coverit;
using namespace coverit::devices;

namespace {

// Short segments (0.1 mm at 100 mm/s: 1 ms of motion each, faster than the line can feed).
struct Pos {
  double x = 0, y = 0, z = 0, e = 0;
};

std::string make_gcode(std::size_t lines, std::vector<Pos>* moves = nullptr) {
  std::string g = "G90\nM82\nG92 E0\nG1 Z0.2 F6000\n";
  if (moves) moves->push_back({0, 0, 0.2, 0});
  double e = 0;
  char buf[96];
  std::size_t n = 4;
  for (std::size_t k = 0; n < lines; ++k, ++n) {
    const double a = static_cast<double>(k) * 0.1 / 40.0;  // 0.1 mm steps on a 40 mm circle
    e += 0.0033;
    std::snprintf(buf, sizeof buf, "G1 X%.3f Y%.3f E%.4f%s\n", 110 + 40 * std::cos(a), 110 + 40 * std::sin(a), e,
                  k == 0 ? " F6000" : "");
    g += buf;
    if (moves) {  // what the file says, read back at its own precision
      Pos p{0, 0, 0.2, 0};
      std::sscanf(buf, "G1 X%lf Y%lf E%lf", &p.x, &p.y, &p.e);
      moves->push_back(p);
    }
  }
  return g;
}

struct Row {
  double seconds = 0, lines_per_s = 0;
  bool ok = false;
  std::string error;
  std::size_t resends = 0, overflows = 0, max_queue = 0;
};

// A printer simulator on a pty and the host's end of it at 115200 baud.
struct Rig {
  std::unique_ptr<simulators::MarlinSimServer> server;
  std::unique_ptr<Transport> link;
  /// "" when both are open, else why not.
  std::string open(const PrinterProfile& profile, const simulators::MarlinSimOptions& so) {
    server = simulators::MarlinSimServer::on_pty(profile, so);
    LineSettings ls;
    ls.baud = 115200;
    link = make_termios_transport(server->path(), ls);
    return link->open(deadline_in(std::chrono::seconds(2))).ok() ? "" : "cannot open the pty";
  }
};

Row run(const PrinterProfile& profile, const GcodeProgram& prog, bool windowing, double latency_ms) {
  simulators::MarlinSimOptions so;
  so.baud = 115200;
  so.latency_ms = latency_ms;
  so.speed_factor = 1;
  so.dtr_reset = true;
  Rig rig;
  Row row;
  if (row.error = rig.open(profile, so); !row.error.empty()) return row;
  Transport* t = rig.link.get();
  simulators::MarlinSimServer* server = rig.server.get();
  MarlinOptions o;
  o.windowing = windowing;
  o.ok_timeout = std::chrono::milliseconds(2000);
  o.deadline = deadline_in(std::chrono::hours(2));
  MarlinSession s(*t, profile, o);
  if (auto err = s.connect(deadline_in(std::chrono::seconds(20))); !err.empty()) {
    row.error = err;
    return row;
  }
  PrintControl c;
  const PrintResult r = s.print(prog, 0, "", c);
  row.ok = r.ok();
  row.error = r.error;
  row.seconds = r.seconds;
  row.lines_per_s = static_cast<double>(r.progress.lines_acked) / r.seconds;
  row.resends = r.progress.resends;
  server->with([&](const simulators::MarlinSim& m) {
    row.overflows = m.stats().overflows;
    row.max_queue = m.stats().max_queue;
    return 0;
  });
  t->close(deadline_in(std::chrono::seconds(2)));
  server->stop();
  return row;
}

struct CorruptRow {
  bool ok = false;
  std::string error;
  double seconds = 0;
  std::size_t corrupted_in = 0, corrupted_out = 0, resends = 0, lost = 0, twice = 0, wrong_moves = 0, executed = 0;
};

CorruptRow run_corrupted(const PrinterProfile& profile, const GcodeProgram& prog, const std::vector<Pos>& want) {
  simulators::MarlinSimOptions so;
  so.faults.seed = 11;
  so.faults.corrupt_to_printer = 0.01;
  so.faults.corrupt_to_host = 0.01;
  so.speed_factor = 2000;
  so.dtr_reset = true;
  Rig rig;
  CorruptRow row;
  if (row.error = rig.open(profile, so); !row.error.empty()) return row;
  Transport* t = rig.link.get();
  simulators::MarlinSimServer* server = rig.server.get();
  MarlinOptions o;
  o.ok_timeout = std::chrono::milliseconds(25);  // the simulator runs 2000x
  o.deadline = deadline_in(std::chrono::hours(2));
  MarlinSession s(*t, profile, o);
  if (auto err = s.connect(deadline_in(std::chrono::seconds(20))); !err.empty()) {
    row.error = err;
    return row;
  }
  PrintControl c;
  const PrintResult r = s.print(prog, 0, "", c);
  row.ok = r.ok();
  row.error = r.error;
  row.seconds = r.seconds;
  row.resends = r.progress.resends;
  for (int i = 0; i < 5000 && !server->with([](const simulators::MarlinSim& m) { return m.idle(); }); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  server->with([&](const simulators::MarlinSim& m) {
    row.corrupted_in = m.stats().corrupted_in;
    row.corrupted_out = m.stats().corrupted_out;
    // The job's lines are the last prog.lines.size() numbers; each must run once.
    const auto& ex = m.executed_lines();
    row.executed = ex.size();
    if (!ex.empty()) {
      const long last = ex.back(), first = last - static_cast<long>(prog.lines.size()) + 1;
      std::vector<int> seen(prog.lines.size(), 0);
      for (long n : ex)
        if (n >= first && n <= last) ++seen[static_cast<std::size_t>(n - first)];
      for (int k : seen) {
        if (k == 0) ++row.lost;
        if (k > 1) row.twice += static_cast<std::size_t>(k - 1);
      }
    } else {
      row.lost = prog.lines.size();
    }
    const auto& got = m.moves();
    const std::size_t n = std::min(got.size(), want.size());
    row.wrong_moves = std::max(got.size(), want.size()) - n;
    for (std::size_t i = 0; i < n; ++i)
      if (std::abs(got[i].x - want[i].x) > 1e-9 || std::abs(got[i].y - want[i].y) > 1e-9 ||
          std::abs(got[i].z - want[i].z) > 1e-9 || std::abs(got[i].e - want[i].e) > 1e-9)
        ++row.wrong_moves;
    return 0;
  });
  t->close(deadline_in(std::chrono::seconds(2)));
  server->stop();
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t lines = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 100000;
  const double latency = argc > 2 ? std::atof(argv[2]) : 2.0;
  const auto profile =
      find_printer_profile(std::filesystem::path(COVERIT_BENCH_SOURCE_DIR) / "firmware_profiles" / "printers", "generic-marlin2");
  const GcodeProgram prog = parse_gcode(make_gcode(lines), "bench.gcode");
  // Mean bytes of a line as sent: numbers after M110 N0 and M115 start at 2.
  double bytes = 0;
  for (std::size_t i = 0; i < prog.lines.size(); ++i)
    bytes += static_cast<double>(marlin::numbered_line(static_cast<long>(i + 2), prog.lines[i].command).size());
  bytes /= static_cast<double>(prog.lines.size());
  const double limit = 115200 / 10.0 / bytes;
  const Row pp = run(profile, prog, false, latency);
  const Row win = run(profile, prog, true, latency);
  std::printf("%zu lines of short segments, %.1f bytes a line as sent, 115200 baud, %.1f ms round trip, %s\n", prog.lines.size(),
              bytes, latency, profile.id.c_str());
  std::printf("%-36s %10s %10s %8s %8s %9s %9s\n", "case", "seconds", "lines/s", "ratio", "resends", "overflows", "max queue");
  std::printf("%-36s %10s %10.1f %8.3f %8s %9s %9s\n", "line-rate limit (baseline)", "-", limit, 1.0, "-", "-", "-");
  auto row = [&](const char* name, const Row& r) {
    std::printf("%-36s %10.2f %10.1f %8.3f %8zu %9zu %9zu%s%s\n", name, r.seconds, r.lines_per_s, r.lines_per_s / limit, r.resends,
                r.overflows, r.max_queue, r.ok ? "" : "  FAILED: ", r.error.c_str());
  };
  row("ping-pong (one line in flight)", pp);
  row("ADVANCED_OK windowing", win);
  std::printf("windowing / ping-pong: %.2fx\n", win.lines_per_s / pp.lines_per_s);

  std::vector<Pos> want;
  const GcodeProgram cprog = parse_gcode(make_gcode(lines, &want), "bench.gcode");
  std::printf("\n1 %% of the bytes corrupted both ways, %zu lines, unpaced, motion 2000x\n", cprog.lines.size());
  std::printf("%-18s %8s %12s %12s %8s %6s %6s %12s %6s\n", "printer", "seconds", "bad to fw", "bad to host", "resends", "lost",
              "twice", "wrong moves", "done");
  bool all = pp.ok && win.ok;
  for (const char* id : {"generic-marlin2", "prusa-mk3s"}) {
    const auto prof =
        find_printer_profile(std::filesystem::path(COVERIT_BENCH_SOURCE_DIR) / "firmware_profiles" / "printers", id);
    const CorruptRow c = run_corrupted(prof, cprog, want);
    std::printf("%-18s %8.1f %12zu %12zu %8zu %6zu %6zu %12zu %6s%s%s\n", id, c.seconds, c.corrupted_in, c.corrupted_out, c.resends,
                c.lost, c.twice, c.wrong_moves, c.ok ? "yes" : "no", c.ok ? "" : "  FAILED: ", c.error.c_str());
    all = all && c.ok && c.lost == 0 && c.twice == 0 && c.wrong_moves == 0;
  }
  return all ? 0 : 1;
}
