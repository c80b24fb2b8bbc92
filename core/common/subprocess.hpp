#pragma once
// Running another program as a child process, without a shell: posix_spawn with its
// stdout and stderr on pipes (both read as they come, so neither can fill up and block
// the child), stdin from /dev/null, in a process group of its own. A deadline and a
// cancel check bound every run; on either the whole group is killed (SIGKILL) and reaped,
// so nothing is left behind. Used by the slicer wrapper (core/print/slicer.hpp).
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace coverit {

struct SubprocessOptions {
  /// Working directory of the child; empty = the caller's.
  std::filesystem::path working_dir;
  /// Wall-clock limit for the whole run, seconds (> 0). When it passes, the child's
  /// process group is killed and the result says TimedOut.
  double timeout_s = 60;
  /// Called for every output line (without its '\n' or '\r'), from the calling thread,
  /// in the order the bytes arrived on each pipe. `from_stderr` tells the pipe.
  std::function<void(std::string_view line, bool from_stderr)> on_line;
  /// Polled at least every `poll_interval_ms`; returning false cancels the run (the
  /// process group is killed and the result says Cancelled).
  std::function<bool()> keep_going;
  /// How often keep_going and the child's state are checked, milliseconds.
  int poll_interval_ms = 20;
  /// Lines longer than this are cut into pieces of this many bytes.
  std::size_t max_line_bytes = 64 * 1024;
  /// Environment variables removed from the child's environment (the rest is inherited).
  std::vector<std::string> unset_env;
};

enum class SubprocessEnd {
  Exited,       ///< ran to its end; exit_code is its status
  Signalled,    ///< killed by a signal it did not get from us; signal is set
  TimedOut,     ///< our deadline passed; we killed it
  Cancelled,    ///< keep_going returned false; we killed it
  SpawnFailed,  ///< could not be started; spawn_errno is set
};

struct SubprocessResult {
  SubprocessEnd end = SubprocessEnd::SpawnFailed;
  int exit_code = -1;   ///< Exited only
  int signal = 0;       ///< Signalled only
  int spawn_errno = 0;  ///< SpawnFailed only (ENOENT, EACCES, ENOEXEC, ...)
  int pid = -1;         ///< the child's pid (= its process group id); -1 if never started
  double elapsed_s = 0;
};

/// Runs argv[0] (a path; no PATH search, no shell) with argv. Never throws for the
/// child's behaviour; throws std::invalid_argument on an empty argv or a bad timeout and
/// std::system_error if pipes cannot be made.
SubprocessResult run_subprocess(const std::vector<std::string>& argv, const SubprocessOptions& options = {});

/// The first executable file called `name` in the directories of $PATH; empty if none.
std::filesystem::path find_on_path(std::string_view name);

/// "SIGSEGV", "SIGKILL", ... or "signal N".
std::string signal_name(int signal);

}  // namespace coverit
