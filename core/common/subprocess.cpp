#include "core/common/subprocess.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

extern char** environ;

namespace coverit {
namespace {

using Clock = std::chrono::steady_clock;

class Fd {
public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { reset(); }
  int get() const { return fd_; }
  void reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  void assign(int fd) {
    reset();
    fd_ = fd;
  }

private:
  int fd_ = -1;
};

void make_pipe(Fd& read_end, Fd& write_end) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::system_error(errno, std::generic_category(), "pipe2");
  read_end.assign(fds[0]);
  write_end.assign(fds[1]);
  ::fcntl(fds[0], F_SETFL, ::fcntl(fds[0], F_GETFL) | O_NONBLOCK);
}

// Splits one pipe's bytes into lines ('\n' or '\r' end a line; "\r\n" is one end).
struct LineSplitter {
  std::string buf;
  bool last_was_cr = false;
  bool just_cut = false;  // a long line was cut: its '\n' ends nothing more
  bool from_stderr = false;
  std::size_t max_bytes = 0;
  const std::function<void(std::string_view, bool)>* sink = nullptr;

  void emit() {
    if (sink && *sink) (*sink)(buf, from_stderr);
    buf.clear();
  }
  void feed(const char* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      const char c = p[i];
      if (c == '\n' && last_was_cr) {
        last_was_cr = false;
        continue;
      }
      last_was_cr = (c == '\r');
      if (c == '\n' || c == '\r') {
        if (!(just_cut && buf.empty())) emit();
        just_cut = false;
        continue;
      }
      just_cut = false;
      buf.push_back(c);
      if (buf.size() >= max_bytes) {
        emit();
        just_cut = true;
      }
    }
  }
  void finish() {
    if (!buf.empty()) emit();
  }
};

// Reads what is there; returns false at end of file (or a hard error).
bool read_some(int fd, LineSplitter& s) {
  char chunk[8192];
  for (;;) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n > 0) {
      s.feed(chunk, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) return false;
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return true;
    return false;
  }
}

// Polls the open pipes for up to timeout_ms and reads what arrived.
void pump(Fd& out, Fd& err, LineSplitter& so, LineSplitter& se, int timeout_ms) {
  pollfd fds[2];
  int n = 0;
  if (out.get() >= 0) fds[n++] = {out.get(), POLLIN, 0};
  if (err.get() >= 0) fds[n++] = {err.get(), POLLIN, 0};
  const int r = ::poll(n ? fds : nullptr, static_cast<nfds_t>(n), timeout_ms);
  if (r <= 0) return;
  for (int i = 0; i < n; ++i) {
    if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR | POLLNVAL))) continue;
    Fd& fd = fds[i].fd == out.get() ? out : err;
    LineSplitter& s = fds[i].fd == out.get() ? so : se;
    if (!read_some(fd.get(), s)) fd.reset();
  }
}

bool exited_not_reaped(pid_t pid) {
  siginfo_t info;
  std::memset(&info, 0, sizeof info);
  for (;;) {
    if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0) return info.si_pid == pid;
    if (errno != EINTR) return true;  // ECHILD: someone else reaped it; treat as ended
  }
}

int reap(pid_t pid) {
  int status = 0;
  for (;;) {
    if (::waitpid(pid, &status, 0) == pid) return status;
    if (errno != EINTR) return -1;
  }
}

// True while a process of group `pgid` runs (zombies do not count: they hold nothing,
// and the one who reaps them is not always us).
bool group_has_live_members(pid_t pgid) {
  if (::kill(-pgid, 0) != 0 && errno == ESRCH) return false;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(entry.path() / "stat");
    std::string stat;
    if (!std::getline(in, stat)) continue;
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 1));
    char state = 0;
    long ppid = 0, pgrp = 0;
    if (!(rest >> state >> ppid >> pgrp)) continue;
    if (pgrp == pgid && state != 'Z' && state != 'X') return true;
  }
  return false;
}

std::vector<std::string> child_environment(const std::vector<std::string>& unset) {
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e) {
    std::string_view kv(*e);
    const std::string_view key = kv.substr(0, kv.find('='));
    bool drop = false;
    for (const std::string& u : unset) drop = drop || key == u;
    if (!drop) env.emplace_back(kv);
  }
  return env;
}

}  // namespace

SubprocessResult run_subprocess(const std::vector<std::string>& argv, const SubprocessOptions& o) {
  if (argv.empty() || argv[0].empty()) throw std::invalid_argument("run_subprocess: empty argv");
  if (!(o.timeout_s > 0) || !std::isfinite(o.timeout_s)) throw std::invalid_argument("run_subprocess: timeout_s must be > 0");
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.timeout_s));

  Fd out_r, out_w, err_r, err_w;
  make_pipe(out_r, out_w);
  make_pipe(err_r, err_w);

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, out_w.get(), 1);
  posix_spawn_file_actions_adddup2(&fa, err_w.get(), 2);
  if (!o.working_dir.empty()) posix_spawn_file_actions_addchdir_np(&fa, o.working_dir.c_str());

  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  posix_spawnattr_setpgroup(&attr, 0);  // a group of its own: killed as a whole
  sigset_t none, defaults;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  sigemptyset(&defaults);
  for (int s : {SIGPIPE, SIGINT, SIGTERM, SIGQUIT, SIGHUP, SIGCHLD, SIGUSR1, SIGUSR2, SIGALRM}) sigaddset(&defaults, s);
  posix_spawnattr_setsigdefault(&attr, &defaults);

  std::vector<std::string> args_store = argv;
  std::vector<char*> args;
  for (auto& a : args_store) args.push_back(a.data());
  args.push_back(nullptr);
  std::vector<std::string> env_store = child_environment(o.unset_env);
  std::vector<char*> env;
  for (auto& e : env_store) env.push_back(e.data());
  env.push_back(nullptr);

  SubprocessResult r;
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, argv[0].c_str(), &fa, &attr, args.data(), env.data());
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  out_w.reset();
  err_w.reset();
  if (rc != 0) {
    r.end = SubprocessEnd::SpawnFailed;
    r.spawn_errno = rc;
    r.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
    return r;
  }
  r.pid = pid;

  LineSplitter so, se;
  so.sink = se.sink = &o.on_line;
  so.max_bytes = se.max_bytes = o.max_line_bytes > 0 ? o.max_line_bytes : 64 * 1024;
  se.from_stderr = true;
  const int interval = o.poll_interval_ms > 0 ? o.poll_interval_ms : 20;

  bool killed = false;
  for (;;) {
    const auto now = Clock::now();
    if (now >= deadline) {
      r.end = SubprocessEnd::TimedOut;
      killed = true;
      break;
    }
    if (o.keep_going && !o.keep_going()) {
      r.end = SubprocessEnd::Cancelled;
      killed = true;
      break;
    }
    const auto left_ms = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count() + 1;
    pump(out_r, err_r, so, se, static_cast<int>(std::min<long long>(interval, left_ms)));
    if (exited_not_reaped(pid)) break;
  }

  // Whatever is left of the group (helpers it started, or everything on a kill) goes
  // now; the leader is not reaped yet, so its pid (the group id) cannot be reused.
  ::kill(-pid, SIGKILL);
  if (!killed) {
    // Read what the child wrote before it ended, until the pipes close (the kill above
    // closed any copies its helpers held), with a short grace.
    const auto grace = Clock::now() + std::chrono::milliseconds(500);
    while ((out_r.get() >= 0 || err_r.get() >= 0) && Clock::now() < grace) pump(out_r, err_r, so, se, 20);
  }
  so.finish();
  se.finish();
  const int status = reap(pid);
  // SIGKILL is delivered at once but a process takes a moment to die: return only when
  // none of the group runs any more (bounded, in case one is stuck in the kernel).
  const auto settle = Clock::now() + std::chrono::seconds(2);
  while (group_has_live_members(pid) && Clock::now() < settle) ::usleep(2000);
  r.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (!killed) {
    if (status >= 0 && WIFEXITED(status)) {
      r.end = SubprocessEnd::Exited;
      r.exit_code = WEXITSTATUS(status);
    } else if (status >= 0 && WIFSIGNALED(status)) {
      r.end = SubprocessEnd::Signalled;
      r.signal = WTERMSIG(status);
    } else {
      r.end = SubprocessEnd::Exited;
      r.exit_code = -1;
    }
  }
  return r;
}

std::filesystem::path find_on_path(std::string_view name) {
  if (name.empty()) return {};
  if (name.find('/') != std::string_view::npos) {
    std::filesystem::path p(name);
    return ::access(p.c_str(), X_OK) == 0 ? p : std::filesystem::path{};
  }
  const char* path = std::getenv("PATH");
  std::string_view dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  while (true) {
    const auto colon = dirs.find(':');
    std::string_view d = dirs.substr(0, colon);
    if (d.empty()) d = ".";
    std::filesystem::path p = std::filesystem::path(d) / name;
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0) return p;
    if (colon == std::string_view::npos) break;
    dirs.remove_prefix(colon + 1);
  }
  return {};
}

std::string signal_name(int signal) {
  switch (signal) {
    case SIGSEGV: return "SIGSEGV";
    case SIGABRT: return "SIGABRT";
    case SIGKILL: return "SIGKILL";
    case SIGTERM: return "SIGTERM";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGILL: return "SIGILL";
    case SIGINT: return "SIGINT";
    case SIGHUP: return "SIGHUP";
    case SIGPIPE: return "SIGPIPE";
    case SIGQUIT: return "SIGQUIT";
    case SIGTRAP: return "SIGTRAP";
    default: return "signal " + std::to_string(signal);
  }
}

}  // namespace coverit
