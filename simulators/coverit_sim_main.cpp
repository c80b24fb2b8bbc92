// coverit-sim --profile NAME --pty|--tcp PORT [--record FILE]: a virtual cutter. Prints
// the port to use on the first line of stdout, runs until SIGINT/SIGTERM, then writes the
// recording (FILE.json and, when FILE ends in .svg, SVG).
#include <CLI/CLI.hpp>

#include <csignal>
#include <fstream>
#include <iostream>
#include <thread>

#include "devices/profile/cutter_profile.hpp"
#include "simulators/marlin_sim.hpp"
#include "simulators/sim_server.hpp"

namespace {
volatile int g_stop = 0;  // set by the signal handler only (int is sig_atomic_t on Linux)
extern "C" void on_signal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  using namespace coverit;
  CLI::App app{"coverit-sim: virtual HPGL/GP-GL/GRBL cutters (pty or TCP) and Marlin printers (pty).", "coverit-sim"};
  app.set_version_flag("--version", std::string("coverit-sim ") + COVERIT_VERSION);
  std::string profile_name, record, profiles_dir;
  bool pty = false;
  int tcp_port = -1;
  double speed_factor = 1, drop = 0, seconds = 0;
  std::size_t buffer = 0, stall_after = 0, disconnect_after = 0;
  int baud = 0;
  bool ignore_flow = false, no_media = false;
  std::uint64_t seed = 1;
  app.add_option("--profile", profile_name, "Cutter profile id (firmware_profiles/cutters/ID.xml)")->required();
  app.add_option("--profiles", profiles_dir, "Folder of cutter profiles");
  app.add_flag("--pty", pty, "Serve on a new pseudo-terminal (its path is printed)");
  app.add_option("--tcp", tcp_port, "Serve on 127.0.0.1:PORT (0: any free port, printed)");
  app.add_option("--record", record, "Write the pen-down polylines here on exit (.json, or .svg)");
  app.add_option("--speed-factor", speed_factor, "Run motion this many times faster");
  app.add_option("--buffer", buffer, "Input buffer bytes (default: the profile's)");
  app.add_option("--baud", baud, "Take host bytes at most at this line rate");
  app.add_option("--seed", seed, "Seed of the faults");
  app.add_option("--drop", drop, "Fault: probability of losing each byte");
  app.add_flag("--ignore-flow-control", ignore_flow, "Fault: never push back");
  app.add_option("--stall-after", stall_after, "Fault: stop after N bytes");
  app.add_option("--disconnect-after", disconnect_after, "Fault: hang up after N bytes");
  double stall_s = 0, corrupt_replies = 0, lose_replies = 0;
  app.add_option("--stall-s", stall_s, "Fault: with --stall-after, the stall ends after this many seconds (0: never)");
  app.add_option("--corrupt-replies", corrupt_replies, "Cutters, fault: probability that a reply has one bit flipped");
  app.add_option("--lose-replies", lose_replies, "Cutters, fault: probability that a reply is lost");
  app.add_flag("--no-media", no_media, "Report no media loaded");
  app.add_option("--seconds", seconds, "Exit after this many seconds (0: run until a signal)");
  double latency_ms = 0, corrupt = 0;
  app.add_option("--latency-ms", latency_ms, "Printers: round-trip latency of the simulated serial link (ms)");
  app.add_option("--corrupt", corrupt, "Printers: probability that a byte is changed on the wire, both ways");
  CLI11_PARSE(app, argc, argv);
  if (pty == (tcp_port >= 0)) {
    std::cerr << "coverit-sim: give exactly one of --pty or --tcp PORT\n";
    return 2;
  }
  try {
    // A printer profile id (firmware_profiles/printers): the virtual Marlin printer.
    const auto printers = profiles_dir.empty() ? devices::default_printer_profile_dir() : std::filesystem::path(profiles_dir);
    if (std::filesystem::is_regular_file(printers / (profile_name + ".xml"))) {
      if (!pty) throw std::runtime_error("a printer simulator serves on --pty only");
      const auto pp = devices::find_printer_profile(printers, profile_name);
      simulators::MarlinSimOptions mo;
      mo.speed_factor = speed_factor;
      mo.baud = baud;
      mo.latency_ms = latency_ms;
      mo.dtr_reset = pp.serial.dtr_reset;
      mo.faults.seed = seed;
      mo.faults.corrupt_to_printer = mo.faults.corrupt_to_host = corrupt;
      std::signal(SIGINT, on_signal);
      std::signal(SIGTERM, on_signal);
      return simulators::run_marlin_sim_command(pp, mo, seconds, &g_stop);
    }
    const auto dir = profiles_dir.empty() ? devices::default_cutter_profile_dir() : std::filesystem::path(profiles_dir);
    const devices::CutterProfile profile = devices::find_cutter_profile(dir, profile_name);
    simulators::SimOptions o;
    o.speed_factor = speed_factor;
    o.buffer_bytes = buffer;
    o.line_baud = baud;
    o.backpressure = profile.buffer.fill == devices::FlowControl::Enq || profile.buffer.fill == devices::FlowControl::None;
    o.media_loaded = !no_media;
    o.faults.seed = seed;
    o.faults.drop_probability = drop;
    o.faults.ignore_flow_control = ignore_flow;
    if (stall_after) o.faults.stall_after_bytes = stall_after;
    if (disconnect_after) o.faults.disconnect_after_bytes = disconnect_after;
    o.faults.stall_s = stall_s;
    o.faults.corrupt_reply_probability = corrupt_replies;
    o.faults.lose_reply_probability = lose_replies;
    auto server = pty ? simulators::SimServer::on_pty(profile, o) : simulators::SimServer::on_tcp(profile, o, tcp_port);
    std::cout << server->address() << std::endl;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const auto t0 = std::chrono::steady_clock::now();
    while (!g_stop && (seconds <= 0 || std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(seconds)))
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    server->stop();
    const auto st = server->stats();
    std::cerr << "coverit-sim: received " << st.received << " bytes, " << st.commands << " commands, " << st.overflows
              << " overflows, " << st.command_errors << " command errors, max fill " << st.max_fill << "\n";
    if (!record.empty()) {
      const auto rec = server->recording();
      std::ofstream out(record, std::ios::binary);
      if (record.size() > 4 && record.substr(record.size() - 4) == ".svg") out << rec.to_svg(profile.width_mm, std::min(profile.length_mm, 2000.0));
      else out << rec.to_json();
      if (!out) {
        std::cerr << "coverit-sim: cannot write " << record << "\n";
        return 1;
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "coverit-sim: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
