#pragma once
// Fault injection for dry runs (bench/soak): how often the simulators that a dry-run job
// starts misbehave, and a log of every fault they inject. Off unless the daemon's
// configuration has a "sim_faults" object:
//   "sim_faults": {"seed": 7, "corrupt": 0.002, "lose_reply": 0.01, "stall": 0.2, "stall_s": 2,
//                  "disconnect": 0.1, "cutter_bytes": 3000}
// Each run of a job draws its faults from (seed, job id, run number), so a run is
// reproducible and a resumed run meets other faults. Every fault, as it happens, is one
// JSON line {"job", "run", "device", "kind"} appended to the log (DATA_DIR/sim_faults.jsonl).
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

namespace coverit::simulators {
struct SimOptions;
struct MarlinSimOptions;
}  // namespace coverit::simulators

namespace coverit::jobs {

struct Job;

struct SimFaultConfig {
  std::uint64_t seed = 1;   ///< with the job id and run number, what each run meets
  /// Probability per byte that it arrives changed, at most one byte per line or reply.
  /// Printers: both ways (Marlin's checksums and resends see it). Cutters: the replies only
  /// (an OA position, "ok", a status): HP-GL, GP-GL and GRBL commands carry no checksum, a
  /// real cutter would cut a changed command as sent, so host bytes to a cutter stay whole.
  double corrupt = 0;
  double lose_reply = 0;    ///< cutters: probability per reply that it is lost; printers: per numbered line, that its "ok" is
  double stall = 0;         ///< probability per run of one stall at a random point of the run
  double stall_s = 2;       ///< how long a stall lasts, seconds of real time, > 0
  double disconnect = 0;    ///< probability per run that the link drops at a random point
  std::size_t cutter_bytes = 3000;  ///< cutters: stalls and disconnects fall within the first this many host bytes
  bool enabled = false;     ///< the configuration had "sim_faults"
};

/// Reads the "sim_faults" object; throws UserError naming the file and field.
SimFaultConfig parse_sim_faults(const nlohmann::json& j, const std::string& file);

/// Appends one line per injected fault to a file (opened per line: holds no descriptor).
/// Thread-safe: the simulators of all devices call it from their own threads.
class FaultLog {
public:
  explicit FaultLog(std::filesystem::path file) : file_(std::move(file)) {}
  void record(std::int64_t job, int run, const std::string& device, std::string_view kind);
  const std::filesystem::path& file() const { return file_; }

private:
  std::filesystem::path file_;
  std::mutex mu_;
};

/// The faults of this run of `job` on a cutter simulator (seeded from config, job, run).
void apply_sim_faults(const SimFaultConfig& config, const Job& job, const std::string& device, FaultLog* log,
                      simulators::SimOptions& options);
/// The faults of this run of `job` on a printer simulator; lines: the numbered lines the
/// run will send (from its resume line on), where stalls, disconnects and lost "ok"s fall.
void apply_sim_faults(const SimFaultConfig& config, const Job& job, const std::string& device, FaultLog* log, std::size_t lines,
                      simulators::MarlinSimOptions& options);

}  // namespace coverit::jobs
