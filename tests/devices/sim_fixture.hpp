#pragma once
// Shared by the driver-against-simulator tests: a layout of small patches, comparison of
// a recording with what was sent, running a job on a simulator over a pty or TCP.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "devices/driver/driver.hpp"
#include "devices/profile/cutter_profile.hpp"
#include "simulators/sim_server.hpp"

namespace coverit::test {

inline devices::CutterProfile shipped(const std::string& id) {
  return devices::find_cutter_profile(std::filesystem::path(COVERIT_TEST_SOURCE_DIR) / "firmware_profiles" / "cutters", id);
}

/// n closed patches (irregular heptagons) on a grid, coordinates off the device grid.
inline std::vector<devices::PolylineMm> patches(int n, double size_mm = 8) {
  std::vector<devices::PolylineMm> out;
  for (int k = 0; k < n; ++k) {
    const double cx = 10 + (k % 5) * (size_mm * 1.5) + 0.0137 * k, cy = 10 + (k / 5) * (size_mm * 1.5) + 0.0071 * k;
    devices::PolylineMm p;
    for (int i = 0; i < 7; ++i) {
      const double a = 2 * M_PI * i / 7 + 0.1 * k;
      const double r = size_mm / 2 * (0.8 + 0.2 * std::sin(3.0 * i + k));
      p.push_back({cx + r * std::cos(a), cy + r * std::sin(a)});
    }
    p.push_back(p.front());
    out.push_back(p);
  }
  return out;
}

/// Every recorded polyline matches the sent one within tol_mm, same count, same order.
inline ::testing::AssertionResult same_cuts(const std::vector<devices::PolylineMm>& sent, const std::vector<devices::PolylineMm>& rec,
                                            double tol_mm) {
  if (sent.size() != rec.size())
    return ::testing::AssertionFailure() << "sent " << sent.size() << " polylines, recorded " << rec.size();
  for (std::size_t i = 0; i < sent.size(); ++i) {
    if (sent[i].size() != rec[i].size())
      return ::testing::AssertionFailure() << "polyline " << i << ": sent " << sent[i].size() << " points, recorded " << rec[i].size();
    for (std::size_t j = 0; j < sent[i].size(); ++j) {
      const double d = std::hypot(sent[i][j].x - rec[i][j].x, sent[i][j].y - rec[i][j].y);
      if (d > tol_mm)
        return ::testing::AssertionFailure() << "polyline " << i << " point " << j << " is off by " << d << " mm (sent " << sent[i][j].x
                                             << "," << sent[i][j].y << " recorded " << rec[i][j].x << "," << rec[i][j].y << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

struct SimRun {
  devices::JobResult result;
  simulators::SimStats stats;
  simulators::Recording rec;
  bool idle_at_done = false;
  double seconds = 0;
};

/// Runs the path on a simulator: over a pty (tcp=false) or loopback TCP.
inline SimRun run_on_sim(const devices::CutterProfile& p, simulators::SimOptions so, const devices::ToolPath& path, bool tcp = false,
                         int baud = 0, std::chrono::milliseconds deadline = std::chrono::seconds(30),
                         std::chrono::milliseconds stall = std::chrono::milliseconds(1500)) {
  SimRun r;
  auto server = tcp ? simulators::SimServer::on_tcp(p, so, 0) : simulators::SimServer::on_pty(p, so);
  devices::LineSettings ls;
  ls.baud = baud ? baud : (p.serial ? p.serial->baud : 115200);
  auto t = tcp ? devices::make_tcp_transport("127.0.0.1", server->port()) : devices::make_termios_transport(server->path(), ls);
  const auto open = t->open(devices::deadline_in(std::chrono::seconds(2)));
  EXPECT_TRUE(open.ok()) << open.message;
  devices::JobControl control;
  devices::RunOptions o;
  o.deadline = devices::Clock::now() + deadline;
  o.stall_timeout = stall;
  auto driver = devices::make_driver(p);
  const auto t0 = devices::Clock::now();
  r.result = driver->run(path, *t, control, o);
  r.idle_at_done = server->idle();
  t->close(devices::deadline_in(std::chrono::seconds(1)));
  r.seconds = std::chrono::duration<double>(devices::Clock::now() - t0).count();
  server->stop();
  r.stats = server->stats();
  r.rec = server->recording();
  return r;
}

}  // namespace coverit::test
