// bench_print_stream: Marlin streaming of a short-segment G-code file (default 100k lines)
// to the printer simulator at 115200 baud with a 2 ms round trip, ping-pong against
// ADVANCED_OK windowing, in one run. The baseline is the line-rate limit: baud/10 bytes/s
// divided by the mean bytes of a numbered line as sent.
//   bench_print_stream [LINES] [LATENCY_MS]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "devices/driver/marlin_driver.hpp"
#include "devices/protocol/marlin.hpp"
#include "simulators/marlin_sim.hpp"

using namespace coverit;
using namespace coverit::devices;

namespace {

// Short segments (0.1 mm at 100 mm/s: 1 ms of motion each, faster than the line can feed).
std::string make_gcode(std::size_t lines) {
  std::string g = "G90\nM82\nG92 E0\nG1 Z0.2 F6000\n";
  double e = 0;
  char buf[96];
  std::size_t n = 4;
  for (std::size_t k = 0; n < lines; ++k, ++n) {
    const double a = static_cast<double>(k) * 0.1 / 40.0;  // 0.1 mm steps on a 40 mm circle
    e += 0.0033;
    std::snprintf(buf, sizeof buf, "G1 X%.3f Y%.3f E%.4f%s\n", 110 + 40 * std::cos(a), 110 + 40 * std::sin(a), e,
                  k == 0 ? " F6000" : "");
    g += buf;
  }
  return g;
}

struct Row {
  double seconds = 0, lines_per_s = 0;
  bool ok = false;
  std::string error;
  std::size_t resends = 0, overflows = 0, max_queue = 0;
};

Row run(const PrinterProfile& profile, const GcodeProgram& prog, bool windowing, double latency_ms) {
  simulators::MarlinSimOptions so;
  so.baud = 115200;
  so.latency_ms = latency_ms;
  so.speed_factor = 1;
  so.dtr_reset = true;
  auto server = simulators::MarlinSimServer::on_pty(profile, so);
  LineSettings ls;
  ls.baud = 115200;
  auto t = make_termios_transport(server->path(), ls);
  Row row;
  if (!t->open(deadline_in(std::chrono::seconds(2))).ok()) {
    row.error = "cannot open the pty";
    return row;
  }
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
  return pp.ok && win.ok ? 0 : 1;
}
