#pragma once
// Runs coveritd (build/bin) as a child process on a temporary data folder with four
// simulated devices, for the crash tests and bench/jobs: start, kill -9, restart.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "jobs/client.hpp"

extern char** environ;

namespace coverit::test {

class DaemonProcess {
public:
  /// bin: the coveritd executable; dir: its data folder (created); sim_speed: simulators;
  /// config: the configuration file's text (default: the four devices above).
  DaemonProcess(std::filesystem::path bin, std::filesystem::path dir, double sim_speed, const std::string& config = default_config())
      : bin_(std::move(bin)), dir_(std::move(dir)), sim_speed_(sim_speed) {
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "config.json") << config;
  }
  static std::string default_config() {
    return R"({"devices": {"cut-a": "sim:silhouette-cameo-4", "cut-b": "sim:generic-hpgl-serial",
      "print-a": "sim:generic-marlin2", "print-b": "sim:prusa-mk3s"}})";
  }
  ~DaemonProcess() { kill9(); }

  /// Starts it and waits (up to `guard`) until health answers; false if it did not.
  bool start(std::chrono::seconds guard = std::chrono::seconds(60)) {
    std::filesystem::remove(dir_ / "port");
    std::vector<std::string> args = {bin_.string(), "--config", (dir_ / "config.json").string(), "--port", "0", "--data-dir", dir_.string(),
                                     "--dry-run", "--sim-speed", std::to_string(sim_speed_)};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    const std::string log = (dir_ / "coveritd.log").string();
    posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
      pid_ = -1;
      return false;
    }
    const auto end = std::chrono::steady_clock::now() + guard;
    while (std::chrono::steady_clock::now() < end) {
      std::ifstream p(dir_ / "port");
      int port = 0;
      if (p >> port && port > 0) {
        client_.port = port;
        std::ifstream t(dir_ / "token");
        std::getline(t, client_.token);
        client_.timeout = std::chrono::seconds(30);
        if (jobs::http_request(client_, "GET", "/api/v1/health").status == 200) return true;
      }
      int st = 0;
      if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        pid_ = -1;
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  void kill9() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int st = 0;
    ::waitpid(pid_, &st, 0);
    pid_ = -1;
  }

  /// SIGTERM and wait; the exit status (or -1).
  int terminate() {
    if (pid_ <= 0) return -1;
    ::kill(pid_, SIGTERM);
    int st = 0;
    ::waitpid(pid_, &st, 0);
    pid_ = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }

  const jobs::ClientOptions& client() const { return client_; }
  /// The running daemon's process id (-1: none).
  pid_t pid() const { return pid_; }
  const std::filesystem::path& dir() const { return dir_; }

private:
  std::filesystem::path bin_, dir_;
  double sim_speed_;
  pid_t pid_ = -1;
  jobs::ClientOptions client_;
};

}  // namespace coverit::test
