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

  // Unplug and re-plug (pty only), for the daemon's detection tests. A real USB-serial
  // cutter unplugged loses its port node; plugged in again it gets a new one that udev
  // links at the same name. So: link_at() makes a symlink to the pty; unplug() removes the
  // link, then closes the pty (the host sees a hang-up; stats and recording stay
  // readable); replug() opens a new pty with a fresh device and points the link at it.
  /// Throws std::runtime_error when the link cannot be made (or on a TCP server).
  void link_at(const std::string& link);
  void unplug();
  /// Throws std::runtime_error when no pty can be made.
  void replug();
  bool plugged() const { return master_ >= 0; }

private:
  SimServer(const CutterProfile& profile, SimOptions options);
  void run();
  void serve_fd(int fd, bool is_socket);
  void open_pty();  // master_, slave_keep_, path_
  CutterProfile profile_;
  SimOptions options_;
  mutable std::mutex mu_;
  std::unique_ptr<SimDevice> device_;
  int master_ = -1;  // pty master
  int slave_keep_ = -1;  // held open so the pty survives clients coming and going
  int listen_ = -1;
  std::string path_;
  std::string link_;  // link_at(): a symlink to path_ kept across re-plugs
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace coverit::simulators
