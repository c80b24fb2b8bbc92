#pragma once
// Runs a SimDevice on a pseudo-terminal or a loopback TCP port in its own thread, so that
// the real transports and drivers talk to it.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "simulators/sim_device.hpp"

namespace coverit::simulators {

class SimServer {
public:
  /// A pty: connect to path(). Throws std::runtime_error when no pty can be made.
  static std::unique_ptr<SimServer> on_pty(const CutterProfile& profile, SimOptions options);
  /// 127.0.0.1:port (0: any free port, see port()); one client at a time.
  static std::unique_ptr<SimServer> on_tcp(const CutterProfile& profile, SimOptions options, int port);
  ~SimServer();
  SimServer(const SimServer&) = delete;
  SimServer& operator=(const SimServer&) = delete;

  const std::string& path() const { return path_; }
  int port() const { return port_; }
  /// "PATH" for a pty, "tcp:127.0.0.1:PORT" for TCP.
  std::string address() const;
  void stop();

  SimStats stats() const;
  Recording recording() const;
  bool idle() const;
  bool disconnected() const;
  /// Starts a fresh device (new recording and stats), same options.
  void reset();

private:
  SimServer(const CutterProfile& profile, SimOptions options);
  void run();
  void serve_fd(int fd, bool is_socket);
  CutterProfile profile_;
  SimOptions options_;
  mutable std::mutex mu_;
  std::unique_ptr<SimDevice> device_;
  int master_ = -1;  // pty master
  int slave_keep_ = -1;  // held open so the pty survives clients coming and going
  int listen_ = -1;
  std::string path_;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace coverit::simulators
