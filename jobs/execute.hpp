#pragma once
// Running one job to its end on its device (cut, print) or on the prepare pool: the glue
// between the job model and the drivers (devices/driver), the simulators (dry run) and
// the pipeline (core/project/pipeline.hpp). One call per run; the controller persists
// the progress each call reports and the result.
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "devices/driver/driver.hpp"
#include "devices/driver/marlin_driver.hpp"
#include "jobs/config.hpp"
#include "jobs/job.hpp"
#include "jobs/sim_faults.hpp"
#include "jobs/spool.hpp"

namespace coverit::jobs {

/// Cancel, pause and resume of a running job, handed straight to the driver's own
/// controls (which the drivers poll between writes, well within a second).
class RunControl {
public:
  void cancel() {
    cancelled_ = true;
    cut.cancel();
    print.cancel();
  }
  /// Stop because the daemon shuts down: the job ends interrupted, not cancelled.
  void shutdown() {
    shutdown_ = true;
    cut.cancel();
    print.cancel();
  }
  void pause() {
    cut.pause();
    print.pause();
  }
  void resume() {
    cut.resume();
    print.resume();
  }
  /// Stop because the device's port vanished: the job ends interrupted (resumable).
  void unplug() {
    unplugged_ = true;
    cut.cancel();
    print.cancel();
  }
  bool cancelled() const { return cancelled_; }
  bool shutting_down() const { return shutdown_; }
  bool unplugged() const { return unplugged_; }
  devices::JobControl cut;
  devices::PrintControl print;

private:
  std::atomic<bool> cancelled_{false}, shutdown_{false}, unplugged_{false};
};

struct ExecContext {
  DeviceConfig device;                 ///< the device (empty name for prepare)
  bool simulate = false;               ///< run on the device's simulator (dry run or port "sim")
  double sim_speed = 50;               ///< simulator speed factor, > 0
  std::filesystem::path work_dir;      ///< this job's folder (journal, unpacked input)
  std::filesystem::path cutter_profiles;   ///< empty: the shipped ones
  std::filesystem::path printer_profiles;  ///< empty: the shipped ones
  double timeout_s = 6 * 3600;         ///< the whole run must end by then, s
  const Spool* spool = nullptr;
  RunControl* control = nullptr;
  const SimFaultConfig* sim_faults = nullptr;  ///< fault injection into the simulator (null: none)
  FaultLog* fault_log = nullptr;              ///< where injected faults are logged (null: nowhere)
  /// Called from the run's thread when progress changes.
  std::function<void(const Progress&)> on_progress;
};

struct ExecResult {
  JobState state = JobState::Failed;  ///< done, failed, cancelled or interrupted
  std::string error;
  Progress progress;
  std::vector<Artifact> artifacts;  ///< stored in the spool already
};

/// Cut: the input is a layout .json (options.sheet, default 0), a Cover-it layout.svg or
/// a plain SVG of outlines; planned with devices/plan and run step by step. With
/// job.resume, the first progress.paths_acked polylines (in plan order) are skipped.
/// Dry run: the simulator's recording of this run is the artifact "recording.json".
ExecResult run_cut_job(const Job& job, const ExecContext& ctx);
/// Print: the input is a .gcode file, or a model (.stl, .3mf) sliced first with PrusaSlicer
/// and the profile's settings for options.material (default "pla"; options.up "y" for a
/// Y-up model), streamed with the Marlin driver and journalled in
/// work_dir/print.journal.json; with job.resume it continues from the journal's layer.
/// Dry run: the executed moves are the artifact "moves.json".
ExecResult run_print_job(const Job& job, const ExecContext& ctx);
/// Prepare: the input is a mesh (STL, OBJ, OFF, PLY, 3MF); options.material (default
/// "felt"), options.size_mm, options.sheet_width_mm (the roll, mm; default 500: give the
/// cutter's width when a cut follows). Runs the pipeline without guides; artifacts "layout.svg"
/// and, for a closed mesh, "print.stl".
ExecResult run_prepare_job(const Job& job, const ExecContext& ctx);

}  // namespace coverit::jobs
