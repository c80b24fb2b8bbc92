#pragma once
// The job controller: one worker thread per configured device (one active job per
// device, the device's queue ordered by priority then age, read from the store so that
// nothing queued lives only in memory), a pool of prepare workers sized to the cores,
// recovery on start, and the user's operations (submit, cancel, pause, resume, restart).
#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "jobs/config.hpp"
#include "jobs/detect.hpp"
#include "jobs/execute.hpp"
#include "jobs/job.hpp"
#include "jobs/spool.hpp"
#include "jobs/store.hpp"

namespace coverit::jobs {

struct ControllerOptions {
  std::filesystem::path work_root;   ///< per-job folders (journals) go under it; required
  bool dry_run = false;              ///< every device runs on its simulator
  double sim_speed = 50;             ///< simulator speed factor (times real time), > 0
  unsigned prepare_threads = 0;      ///< prepare pool size (0: hardware threads, at least 1)
  std::filesystem::path cutter_profiles;   ///< empty: the shipped ones
  std::filesystem::path printer_profiles;  ///< empty: the shipped ones
  std::chrono::milliseconds idle_wait{500};  ///< an idle worker re-reads its queue at least this often (ms)
  /// The configured devices' ports are looked for this often (ms); a port that vanishes
  /// makes its device "unplugged" (its job interrupted), its return makes it idle again
  /// (and resumes that job). 0: never looked for (every device counts as present).
  std::chrono::milliseconds port_poll{1000};
  /// When a device job fails, the controller looks for its port for up to this long (ms)
  /// before calling it a failure: a vanished port makes it an interrupted (resumable) job.
  std::chrono::milliseconds unplug_grace{1500};
  SimFaultConfig sim_faults;               ///< fault injection into the simulators (jobs/sim_faults.hpp)
  std::filesystem::path fault_log;         ///< where injected faults are logged (empty: work_root/../sim_faults.jsonl)
};

/// The outcome of a user operation: http 200 with the job, or an error code and message.
struct OpResult {
  int http = 200;
  std::string code;     ///< "not_found", "conflict", "bad_request"
  std::string message;
  Job job;
  bool ok() const { return http < 300; }
};

struct DeviceStatus {
  DeviceConfig config;
  bool simulated = false;
  std::string status;        ///< "idle", "busy", "paused", "unplugged"
  std::string port_now;      ///< where it is now (the serial number's port; else the configured port)
  std::int64_t job = 0;      ///< the active job (0: none)
  std::size_t queued = 0;
};

class Controller {
public:
  Controller(Store& store, const Spool& spool, std::vector<DeviceConfig> devices, ControllerOptions options);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// Recovery (active jobs of a previous process become interrupted, prepare jobs re-run),
  /// then starts the workers.
  void start();
  /// Stops the workers; running jobs end interrupted (resumable). Waits for them.
  void stop();

  /// Checks a job before anything is stored (kind, device, dependency, input): ok or the
  /// error to answer. has_file: an input comes with it (not yet in the spool).
  OpResult check(const Job& job, bool has_file) const;
  /// check(), then queues it. The input must be in the spool.
  OpResult submit(Job job);
  OpResult cancel(std::int64_t id);
  OpResult pause(std::int64_t id);
  /// Paused: continue. Interrupted: queue it again to continue where it stopped.
  OpResult resume(std::int64_t id);
  /// Interrupted, failed or cancelled: queue it again from the start.
  OpResult restart(std::int64_t id);

  const std::vector<DeviceConfig>& devices() const { return devices_; }
  const DeviceConfig* find_device(const std::string& name) const;
  std::vector<DeviceStatus> device_status() const;
  /// The most jobs ever active at once on a device (1 when it ran anything).
  int max_active(const std::string& device) const;
  /// Looks for every configured device's port now (what the poll thread does every
  /// port_poll): an unplug or a re-plug is handled before this returns.
  void poll_devices();
  /// The detected serial ports and USB devices, their profiles and configured device
  /// (GET /api/v1/ports), plus each configured device's presence.
  nlohmann::json ports_json() const;

private:
  void worker(std::string device);
  bool take_next(const std::string& device, Job& out);
  void run(Job job);
  void recover();
  void watch_ports();
  void on_unplug(const std::string& device, const std::string& why);
  void on_replug(const std::string& device);
  bool port_gone(const DeviceConfig& d, std::chrono::milliseconds grace) const;
  void wake();
  OpResult error(int http, std::string code, std::string message) const;

  Store& store_;
  const Spool& spool_;
  std::vector<DeviceConfig> devices_;
  std::unique_ptr<FaultLog> fault_log_;  // with options.sim_faults
  ControllerOptions options_;
  mutable std::mutex mu_;  // guards the maps below and every pick-and-mark of a queued job
  std::condition_variable cv_;
  std::map<std::int64_t, std::shared_ptr<RunControl>> active_;
  std::map<std::string, std::int64_t> active_on_;  // device → job
  std::map<std::string, int> active_count_, max_active_;
  std::vector<std::thread> threads_;
  std::vector<ProfileUsbId> usb_ids_;          // of the shipped (or configured) profiles
  std::map<std::string, bool> present_;        // device → its port is there (absent: not looked for yet)
  std::map<std::string, std::string> port_now_;  // device → where it is now
  std::mutex poll_mu_;                         // one poll at a time
  bool stopping_ = false;
  bool started_ = false;
};

}  // namespace coverit::jobs
