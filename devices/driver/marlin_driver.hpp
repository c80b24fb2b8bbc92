#pragma once
// Streams G-code to a Marlin printer over a Transport: M110 on connect, numbered lines
// with XOR checksums, a history of sent lines for "Resend:" (with or without the "ok"
// that follows, and the repeated errors from lines already in flight), an "ok" timeout
// with an M105 nudge, busy:/wait, temperature reports, M115 capabilities, "start"
// mid-print detected as a printer reset (the job fails), M112 sent at once on an
// emergency stop, pause and cancel. When the firmware answers "ok N P B" (ADVANCED_OK)
// as many lines are kept in flight as its free RX buffer allows; otherwise one at a time
// (ping-pong). Device trouble never throws: the result says what happened.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "devices/driver/gcode_program.hpp"
#include "devices/driver/print_journal.hpp"
#include "devices/profile/printer_profile.hpp"
#include "devices/protocol/marlin.hpp"
#include "devices/transport/transport.hpp"

namespace coverit::devices {

enum class PrintState {
  Done,
  Failed,       ///< the printer reported a fatal error or reset ("start") mid-print
  Cancelled,    ///< by the user (cancel or emergency stop)
  Interrupted,  ///< the link went away or the printer stopped answering: resume from the journal
};
std::string to_string(PrintState s);

struct PrintProgress {
  std::size_t lines_total = 0;   ///< lines of this job (preamble included)
  std::size_t lines_sent = 0;    ///< distinct lines sent at least once
  std::size_t lines_acked = 0;   ///< lines the firmware confirmed ("ok")
  std::size_t bytes_total = 0;   ///< file bytes
  std::size_t byte_offset = 0;   ///< file offset of the last confirmed line
  std::size_t layer = 0;         ///< layers started (confirmed)
  std::size_t layers_total = 0;
  std::size_t resends = 0;       ///< "Resend:" requests acted on
  std::size_t nudges = 0;        ///< M105 sent after an ok timeout
  std::size_t probes = 0;        ///< last line sent again to have the printer confirm it (after garbled replies)
  std::size_t busy = 0;          ///< "busy:" messages
  double nozzle_c = 0, nozzle_target_c = 0, bed_c = 0, bed_target_c = 0;  ///< last report (°C)
};

struct MarlinOptions {
  /// After opening a port that resets the printer: wait this long for "start".
  std::chrono::milliseconds start_timeout{10000};
  /// Lines in flight and no "ok"/"busy:" for this long: send M105 to provoke an answer.
  std::chrono::milliseconds ok_timeout{5000};
  /// No "ok"/"busy:" for this long: the printer is gone, the job is interrupted.
  std::chrono::milliseconds dead_timeout{30000};
  /// Use ADVANCED_OK windowing when the firmware reports it (false: always ping-pong).
  bool windowing = true;
  /// RX buffer of the firmware in bytes (0: the profile's rx-buffer-bytes).
  std::size_t rx_bytes = 0;
  /// The whole job must end by then.
  Deadline deadline = Clock::now() + std::chrono::hours(72);
  /// Called from print()'s thread, at most every 100 ms and at the end.
  std::function<void(const PrintProgress&)> on_progress;
  /// Where to journal layer starts (empty: no journal).
  std::filesystem::path journal;
};

/// Pause, resume, cancel and emergency stop from another thread while print() runs.
class PrintControl {
public:
  void pause() { paused_ = true; }
  void resume() { paused_ = false; }
  void cancel() { cancelled_ = true; }
  /// M112 goes out before anything else; the printer halts (needs a reset).
  void emergency_stop() { estop_ = true; }
  bool paused() const { return paused_; }
  bool cancelled() const { return cancelled_; }
  bool estop() const { return estop_; }

private:
  std::atomic<bool> paused_{false}, cancelled_{false}, estop_{false};
};

struct PrinterInfo {
  std::string firmware;                   ///< M115 FIRMWARE_NAME
  std::vector<std::string> capabilities;  ///< Cap: names reported as 1
  std::vector<std::string> missing;       ///< profile capabilities the firmware lacks
  bool advanced_ok = false;               ///< the M110 "ok" carried N/P/B
  bool saw_start = false;                 ///< "start" arrived after opening
};

struct PrintResult {
  PrintState state = PrintState::Failed;
  std::string error;  ///< for the user; empty when Done
  PrintProgress progress;
  double seconds = 0;
  std::size_t line_errors = 0;  ///< "Error:" lines about line numbers/checksums
  bool ok() const { return state == PrintState::Done; }
};

class MarlinSession {
public:
  /// The transport must be open; the session does not close it.
  MarlinSession(Transport& link, const PrinterProfile& profile, MarlinOptions options = {});
  ~MarlinSession();
  MarlinSession(const MarlinSession&) = delete;
  MarlinSession& operator=(const MarlinSession&) = delete;

  /// Waits for "start" (when the profile's port resets the printer), sends M110 N0 and
  /// M115. Empty string when the printer answered; otherwise what went wrong.
  std::string connect(Deadline deadline);
  const PrinterInfo& info() const;

  /// Streams `preamble` (G-code text, may be empty) and then program lines
  /// [from_line, end). Journals each confirmed layer start when options.journal is set.
  PrintResult print(const GcodeProgram& program, std::size_t from_line, std::string_view preamble, PrintControl& control);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coverit::devices
