#pragma once
// A virtual Marlin printer: the serial wire (baud rate, latency, corrupted bytes), a
// 128-byte RX ring, Marlin's line checks with its exact error texts and resend modes, a
// 4-command queue, a 16-block planner drained by simulated motion time, heaters with
// ramps, M105/M155 reports, busy: keepalive during G28/G29/M109/M190, M115 capabilities,
// the emergency parser on or off, a "start" banner on connect (DTR reset) and on a
// simulated reset, and seeded faults. It records every executed move with the host line
// number of its command, so tests compare the executed path with the file.
// Time is passed in (step(now)); MarlinSimServer runs it on a pty in its own thread.
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <atomic>
#include <vector>

#include "devices/profile/printer_profile.hpp"

namespace coverit::simulators {

using MarlinClock = std::chrono::steady_clock;

struct MarlinSimFaults {
  std::uint64_t seed = 1;
  double corrupt_to_printer = 0;  ///< probability that a host byte arrives changed (at most one per line, so XOR sees it)
  double corrupt_to_host = 0;     ///< same for the printer's reply bytes
  std::set<long> lose_ok_for;     ///< host line numbers whose "ok" is never sent
  /// Host line numbers that arrive garbled once (a checksum error) while the printer's
  /// "Error:" and "Resend:" answer arrives garbled too (an "ok" after it stays intact):
  /// the host cannot tell from the replies that the line did not run.
  std::set<long> garble_with_reply;
  std::optional<long> stall_at_line;  ///< before running this line the firmware freezes (no reading, moving, answering)
  double stall_s = 1;                 ///< for this long (real seconds)
  std::optional<long> disconnect_at_line;  ///< before running this line the link drops
  std::optional<long> reset_at_line;       ///< before running this line the controller reboots ("start")
  /// Called (from the simulator's thread, under its server's lock) once per fault as it
  /// happens: "corrupt_to_printer", "corrupt_to_host", "lose_ok", "garble_with_reply", "stall",
  /// "disconnect", "reset".
  std::function<void(std::string_view kind)> on_fault;
};

struct MarlinSimOptions {
  double speed_factor = 1;  ///< motion, heating and keepalive run this many times faster than real
  int baud = 0;             ///< > 0: both directions paced at this rate (10 bits per byte)
  double latency_ms = 0;    ///< round trip added by the link (half each way), e.g. a USB-serial chip
  std::optional<bool> advanced_ok;       ///< override of the profile's firmware settings
  std::optional<bool> emergency_parser;
  std::optional<bool> ok_after_resend;
  bool dtr_reset = true;    ///< a client connecting reboots the firmware (the profile's serial dtr-reset)
  double heat_c_per_s = 3;  ///< heater ramp (simulated °C/s)
  MarlinSimFaults faults;
};

struct ExecutedMove {
  long line = -1;  ///< host line number of the G0/G1 (-1: unnumbered)
  double x = 0, y = 0, z = 0, e = 0;  ///< position after the move (mm; e in the firmware's coordinates)
};

struct MarlinSimStats {
  std::size_t received = 0;         ///< host bytes that reached the RX ring
  std::size_t corrupted_in = 0;     ///< host bytes changed on the wire
  std::size_t corrupted_out = 0;    ///< reply bytes changed on the wire
  std::size_t overflows = 0;        ///< host bytes lost to a full RX ring
  std::size_t line_errors = 0;      ///< "Error:" for line number / checksum
  std::size_t commands = 0;         ///< commands executed
  std::size_t oks_lost = 0;
  std::size_t resets = 0;
  std::size_t max_rx_fill = 0;
  std::size_t max_queue = 0;
  std::size_t max_planner = 0;
};

class MarlinSim {
public:
  MarlinSim(const devices::PrinterProfile& profile, MarlinSimOptions options);
  ~MarlinSim();

  /// A client opened the port: with dtr_reset the firmware reboots (banner after boot_s).
  void connect(MarlinClock::time_point now);
  /// Host bytes written at `now` (they arrive after latency and line time).
  void receive(std::string_view bytes, MarlinClock::time_point now);
  /// Runs the firmware up to `now`.
  void step(MarlinClock::time_point now);
  /// Reply bytes whose time on the wire has come.
  std::string take_output(MarlinClock::time_point now);
  /// When something is due next (wire byte, motion end, timer); at most `cap` from now.
  MarlinClock::time_point next_event(MarlinClock::time_point now, std::chrono::microseconds cap) const;

  bool disconnected() const { return disconnected_; }
  bool killed() const { return killed_; }
  bool idle() const;  ///< nothing queued, planned or on the wire
  const MarlinSimStats& stats() const { return stats_; }
  const std::vector<ExecutedMove>& moves() const { return moves_; }
  /// Host line numbers of the numbered commands executed, in order.
  const std::vector<long>& executed_lines() const { return executed_lines_; }
  double nozzle_c() const;
  double bed_c() const;
  const devices::PrinterProfile& profile() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool disconnected_ = false;
  bool killed_ = false;
  MarlinSimStats stats_;
  std::vector<ExecutedMove> moves_;
  std::vector<long> executed_lines_;
  friend struct Impl;
};

/// A MarlinSim on a pseudo-terminal, served by its own thread. A client opening the pty
/// counts as a connection (DTR reset); a client closing it (or being killed) leaves the
/// firmware running what it has, as a real printer does.
class MarlinSimServer {
public:
  static std::unique_ptr<MarlinSimServer> on_pty(const devices::PrinterProfile& profile, MarlinSimOptions options);
  ~MarlinSimServer();
  MarlinSimServer(const MarlinSimServer&) = delete;
  MarlinSimServer& operator=(const MarlinSimServer&) = delete;

  const std::string& path() const { return path_; }
  void stop();

  // Unplug and re-plug, for the daemon's detection tests (as SimServer's): link_at()
  // makes a symlink to the pty; unplug() removes it and closes the pty (the host is hung
  // up; the sim stays readable through with()); replug() opens a new pty with a freshly
  // booted printer behind the same link. Throw std::runtime_error when they cannot.
  void link_at(const std::string& link);
  void unplug();
  void replug();

  /// Runs f(sim) under the server's lock (to read the recording or stats).
  template <class F>
  auto with(F&& f) const {
    std::lock_guard lock(mu_);
    return f(static_cast<const MarlinSim&>(*sim_));
  }

private:
  MarlinSimServer(const devices::PrinterProfile& profile, MarlinSimOptions options);
  void run();
  void open_pty();  // master_, path_
  devices::PrinterProfile profile_;  // for replug()
  MarlinSimOptions options_;
  std::string link_;
  mutable std::mutex mu_;
  std::unique_ptr<MarlinSim> sim_;
  int master_ = -1;
  std::string path_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// coverit-sim for a printer profile: serves on a pty, prints its path, runs until
/// SIGINT/SIGTERM (or `seconds`), then prints the stats. Returns the exit code.
int run_marlin_sim_command(const devices::PrinterProfile& profile, MarlinSimOptions options, double seconds,
                           const volatile int* stop_flag);

}  // namespace coverit::simulators
