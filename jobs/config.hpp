#pragma once
// The daemon's configuration file (JSON), every field optional but "devices":
//   {"port": 8787,                      HTTP port on the bind address (0: any free port)
//    "bind": "127.0.0.1",               address to listen on
//    "data_dir": "/var/lib/coveritd",   database, spool, token
//    "dry_run": false,                  every device replaced by its simulator
//    "sim_speed": 50,                   simulators run this many times faster than real
//    "max_body_mb": 64,                 larger requests get 413
//    "prepare_threads": 0,              0: one per core
//    "port_poll_ms": 1000,              look for unplugged / re-plugged devices this often (0: never)
//    "sim_faults": {...},               dry runs only: simulator fault injection (jobs/sim_faults.hpp)
//    "devices": {"cutter-a": {"profile": "silhouette-cameo-4", "port": "/dev/ttyUSB0", "serial_number": "X1"},
//                "cutter-b": "sim:graphtec-ce6000-hpgl",
//                "printer-a": {"profile": "generic-marlin2", "port": "sim"}}}
// A device is a cutter or a printer depending on which profile folder has its profile.
// "port": "sim" (or the "sim:PROFILE" shorthand) runs the device's simulator.
#include <filesystem>
#include <string>
#include <vector>

#include "jobs/sim_faults.hpp"

namespace coverit::jobs {

struct DeviceConfig {
  std::string name;     ///< what jobs and the API call it
  std::string kind;     ///< "cutter" or "printer"
  std::string profile;  ///< profile id (firmware_profiles/cutters or printers)
  std::string port;     ///< transport spec (tty, tcp:HOST:PORT, usb, ...) or "sim"
  /// USB serial number of the device's port (empty: none). When given, detection finds the
  /// device by it on whatever port it is plugged into now, else by the port path.
  std::string serial_number = {};
  bool simulated() const { return port == "sim"; }
};

struct DaemonConfig {
  int port = 8787;                     ///< HTTP port (0: any free one, written to DATA_DIR/port)
  std::string bind = "127.0.0.1";      ///< listen address
  std::filesystem::path data_dir;      ///< empty: $XDG_DATA_HOME/coveritd or ~/.local/share/coveritd
  bool dry_run = false;                ///< replace every device by its simulator
  double sim_speed = 50;               ///< simulator speed factor (times real time), > 0
  double max_body_mb = 64;             ///< request body limit, MiB, > 0
  unsigned prepare_threads = 0;        ///< prepare pool size (0: hardware threads)
  double port_poll_ms = 1000;          ///< device ports are looked for this often, ms (0: never; unplug not detected)
  std::filesystem::path cutter_profiles;   ///< empty: the shipped profiles
  std::filesystem::path printer_profiles;  ///< empty: the shipped profiles
  std::vector<DeviceConfig> devices;
  SimFaultConfig sim_faults;           ///< fault injection into the simulators (off unless configured)
};

/// Throws UserError naming the file and the field on anything malformed, an unknown
/// profile or a duplicate device name.
DaemonConfig parse_config(const std::string& text, const std::string& file);
DaemonConfig load_config(const std::filesystem::path& file);

/// The default data folder ($XDG_DATA_HOME/coveritd, else $HOME/.local/share/coveritd).
std::filesystem::path default_data_dir();

}  // namespace coverit::jobs
