#pragma once
// The host end of a running job, shared by the drivers: writes with pacing and XON/XOFF,
// reads replies into the driver's decoder, waits with deadlines and a stall timeout, and
// honours pause and cancel. Internal to devices/driver.
#include <functional>
#include <string>
#include <string_view>

#include "devices/driver/driver.hpp"

namespace coverit::devices::detail {

class Link {
public:
  Link(Transport& t, JobControl& control, const RunOptions& options, std::function<void(std::string_view)> on_input);

  /// Token-bucket pacing to the line rate (bytes/s, 0: none) with bursts of at most `burst` bytes.
  void set_pacing(double bytes_per_s, std::size_t burst);
  void set_xoff(bool xoff);
  bool xoff() const { return xoff_; }

  /// Sends bytes (respecting pacing, XOFF, pause); false when the job must stop.
  bool send(std::string_view bytes);
  /// Reads what is there (waiting at most until `until`); false on a link failure.
  bool poll(Deadline until);
  /// Polls until pred() holds; false (with error set) on stall, deadline, cancel or failure.
  bool wait_for(const std::function<bool()>& pred, std::string_view what);

  void fail(std::string message);
  bool failed() const { return !error_.empty(); }
  bool cancelled() const { return control_.cancelled(); }
  const std::string& error() const { return error_; }
  void alive() { last_life_ = Clock::now(); }

  JobProgress& progress() { return progress_; }
  void report();
  JobResult finish(Clock::time_point t0);
  Transport& transport() { return t_; }
  const RunOptions& options() const { return options_; }

private:
  bool check_stop();
  Transport& t_;
  JobControl& control_;
  const RunOptions& options_;
  std::function<void(std::string_view)> on_input_;
  double rate_ = 0;
  std::size_t burst_ = 64;
  double tokens_ = 0;
  Clock::time_point last_refill_ = Clock::now();
  bool xoff_ = false;
  Clock::time_point last_life_ = Clock::now();
  std::string error_;
  JobProgress progress_;
};

/// Device bytes for an error message: printable ASCII as is, anything else as \xNN (a
/// corrupted reply must not look like a good one, nor break the terminal or the JSON).
std::string printable(std::string_view bytes);

}  // namespace coverit::devices::detail
