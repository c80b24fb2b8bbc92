// bench_stream: HP-GL streaming efficiency over a pty at 9600 baud (8N1, XON/XOFF) to a
// simulated cutter that drains faster than the line. Prints bytes/s against the line rate
// (960 bytes/s): the baseline measured in the same run is the line itself.
#include <cstdio>
#include <filesystem>

#include "devices/driver/driver.hpp"
#include "simulators/sim_server.hpp"

using namespace coverit;
using namespace coverit::devices;

int main(int argc, char** argv) {
  const int patches = argc > 1 ? std::atoi(argv[1]) : 40;
  const auto p = find_cutter_profile(std::filesystem::path(COVERIT_BENCH_SOURCE_DIR) / "firmware_profiles" / "cutters", "generic-hpgl-serial");
  simulators::SimOptions so;
  so.line_baud = 9600;
  so.speed_factor = 100;  // drains faster than the line
  auto server = simulators::SimServer::on_pty(p, so);
  LineSettings ls;
  ls.baud = 9600;
  auto t = make_termios_transport(server->path(), ls);
  if (!t->open(deadline_in(std::chrono::seconds(1))).ok()) return 1;
  ToolPath path;
  for (int k = 0; k < patches; ++k) {
    PolylineMm pl;
    for (int i = 0; i <= 12; ++i) {
      const double a = 2 * 3.14159265358979 * i / 12;
      pl.push_back({20 + (k % 10) * 25 + 10 * std::cos(a) + 0.013 * k, 20 + (k / 10) * 25 + 10 * std::sin(a)});
    }
    path.polylines.push_back(pl);
  }
  JobControl control;
  RunOptions o;
  o.deadline = deadline_in(std::chrono::seconds(120));
  const auto r = make_driver(p)->run(path, *t, control, o);
  t->close(deadline_in(std::chrono::seconds(2)));
  server->stop();
  const double line = 9600 / 10.0;
  const double rate = r.progress.bytes_sent / r.seconds;
  std::printf("%-34s %10s %10s %10s %8s\n", "case", "bytes", "seconds", "bytes/s", "ratio");
  std::printf("%-34s %10s %10s %10.1f %8.3f\n", "line rate 9600 8N1 (baseline)", "-", "-", line, 1.0);
  std::printf("%-34s %10zu %10.3f %10.1f %8.3f\n", "hpgl xon/xoff pty, whole job", r.progress.bytes_sent, r.seconds, rate, rate / line);
  std::printf("job %s%s%s; simulator overflows %zu, max fill %zu of %zu\n", to_string(r.state).c_str(), r.ok() ? "" : ": ",
              r.error.c_str(), server->stats().overflows, server->stats().max_fill, p.buffer.bytes);
  return r.ok() ? 0 : 1;
}
