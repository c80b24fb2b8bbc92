#pragma once
// Drivers: run a tool path on a transport with the profile's protocol and flow control.
// One file per family (hpgl_driver.cpp, gpgl_driver.cpp, grbl_driver.cpp), found by the
// profile's protocol name. A job never throws for device trouble: it returns a JobResult.
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "devices/profile/cutter_profile.hpp"
#include "devices/protocol/toolpath.hpp"
#include "devices/transport/transport.hpp"

namespace coverit::devices {

struct JobProgress {
  std::size_t bytes_total = 0;
  std::size_t bytes_sent = 0;
  std::size_t bytes_acked = 0;   ///< bytes the device confirmed it ran
  std::size_t paths_total = 0;
  std::size_t paths_sent = 0;
  std::size_t paths_acked = 0;   ///< polylines the device confirmed it cut
};

enum class JobState { Done, Failed, Cancelled };
std::string to_string(JobState s);

struct JobResult {
  JobState state = JobState::Failed;
  std::string error;  ///< what went wrong, for the user (empty when Done)
  JobProgress progress;
  double seconds = 0;
  bool ok() const { return state == JobState::Done; }
};

/// Pause, resume and cancel from another thread while run() works.
class JobControl {
public:
  void pause() { paused_ = true; }
  void resume() { paused_ = false; }
  void cancel() { cancelled_ = true; }
  bool paused() const { return paused_; }
  bool cancelled() const { return cancelled_; }

private:
  std::atomic<bool> paused_{false};
  std::atomic<bool> cancelled_{false};
};

struct RunOptions {
  Deadline deadline = Clock::now() + std::chrono::minutes(60);  ///< the whole job
  /// No sign of life from the device for this long while waiting on it: the job fails.
  std::chrono::milliseconds stall_timeout{3000};
  /// Called from run()'s thread whenever progress changes.
  std::function<void(const JobProgress&)> on_progress;
  /// HP-GL: ask the position after every polyline and compare (catches lost bytes).
  bool verify_paths = true;
};

class Driver {
public:
  virtual ~Driver() = default;
  /// Opens nothing: the transport must be open. Leaves it open (the caller closes, which drains).
  virtual JobResult run(const ToolPath& path, Transport& link, JobControl& control, const RunOptions& options) = 0;
};

std::unique_ptr<Driver> make_hpgl_driver(const CutterProfile& profile);
std::unique_ptr<Driver> make_gpgl_driver(const CutterProfile& profile);
std::unique_ptr<Driver> make_grbl_driver(const CutterProfile& profile);
/// The driver for profile.protocol; nullptr if none is registered.
std::unique_ptr<Driver> make_driver(const CutterProfile& profile);
std::vector<std::string> driver_names();

/// Checks the tool, speed and force against the profile; empty string when fine.
std::string check_tool_path(const CutterProfile& profile, const ToolPath& path);

/// Opens the transport a profile names: spec is "" (the profile's USB device), a tty or
/// pty path, "tcp:HOST:PORT", "file:PATH", "usb" or "usb:BUS:ADDR". Not opened yet.
std::unique_ptr<Transport> make_transport_for(const CutterProfile& profile, const std::string& spec, std::string* error);

}  // namespace coverit::devices
