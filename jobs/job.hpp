#pragma once
// The job model of coveritd: what a job is (kind, device, input, options), where it is
// (state, progress) and what it produced (artifacts). Plain values; the store keeps them,
// the controller moves them through the state machine below.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace coverit::jobs {

enum class JobKind { Prepare, Cut, Print };
enum class JobState { Queued, Preparing, Running, Paused, Done, Failed, Cancelled, Interrupted };

std::string to_string(JobKind k);
std::string to_string(JobState s);
/// nullopt for an unknown name.
std::optional<JobKind> parse_kind(const std::string& s);
std::optional<JobState> parse_state(const std::string& s);

/// True when a job may go from `from` to `to`:
///   queued → preparing | running | cancelled | failed (a dependency failed)
///   preparing → done | failed | cancelled | interrupted
///   running → paused | done | failed | cancelled | interrupted
///   paused → running | cancelled | interrupted
///   interrupted → queued (resume or restart) | cancelled
///   failed, cancelled → queued (restart only)
///   done → nothing
bool can_transition(JobState from, JobState to);
/// Done, failed and cancelled: nothing runs and nothing will unless restarted.
bool is_final(JobState s);
/// Preparing, running and paused: a worker owns the job.
bool is_active(JobState s);

struct Progress {
  std::string stage;             ///< what runs now ("segment", "cut", "print", ...)
  double fraction = 0;           ///< 0..1 of the whole job
  std::size_t lines_total = 0;   ///< print: G-code lines of the file
  std::size_t lines_acked = 0;   ///< print: lines the printer confirmed (file line index reached)
  std::size_t paths_total = 0;   ///< cut: polylines of the plan (all steps)
  std::size_t paths_acked = 0;   ///< cut: polylines the cutter confirmed, in plan order
};

struct Artifact {
  std::string name;   ///< what it is for the user ("layout.svg", "recording.json")
  std::string hash;   ///< SHA-256 of the bytes, hex: the spool file name
  std::size_t bytes = 0;
};

struct Job {
  std::int64_t id = 0;            ///< store row id, > 0 once stored
  JobKind kind = JobKind::Cut;
  JobState state = JobState::Queued;
  std::string device;             ///< configured device name (empty for prepare)
  int priority = 0;               ///< higher runs first on its device; equal: older first
  std::int64_t depends_on = 0;    ///< job that must be done first (0: none)
  Artifact input;                 ///< the uploaded file (or, with depends_on, empty until taken)
  nlohmann::json options = nlohmann::json::object();  ///< kind-specific (material, sheet, ...)
  Progress progress;
  std::string error;              ///< why it failed or was interrupted
  std::vector<Artifact> artifacts;
  bool resume = false;            ///< next run continues from progress (journal / next path)
  /// Why it is interrupted: "unplug" (its device's port vanished mid-run: it is queued to
  /// resume on its own when the device is back), "" otherwise (daemon stopped or crashed).
  std::string interrupted_by;
  int runs = 0;                   ///< how many times a worker started it
  std::int64_t created_ms = 0, started_ms = 0, finished_ms = 0, updated_ms = 0;  ///< Unix ms (0: not yet)
};

nlohmann::json to_json(const Job& j);
/// Throws std::runtime_error naming the field on malformed input.
Job job_from_json(const nlohmann::json& j);
nlohmann::json to_json(const Artifact& a);

/// Unix time, ms.
std::int64_t now_ms();

}  // namespace coverit::jobs
