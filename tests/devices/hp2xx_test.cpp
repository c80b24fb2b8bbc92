// The HP-GL the driver writes, rendered by a real HP-GL interpreter (Debian's hp2xx),
// shows the same outlines as the simulator recorded: bounding box and pen-down length
// within 1 %.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "tests/devices/sim_fixture.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using namespace coverit::devices;

namespace {

// Wraps a transport and keeps a copy of every byte written.
class Capture final : public Transport {
public:
  explicit Capture(std::unique_ptr<Transport> t) : t_(std::move(t)) {}
  IoStatus open(Deadline d) override { return t_->open(d); }
  IoStatus close(Deadline d) override { return t_->close(d); }
  IoStatus write(std::span<const std::uint8_t> data, Deadline d) override {
    IoStatus s = t_->write(data, d);
    bytes.append(reinterpret_cast<const char*>(data.data()), s.bytes);
    return s;
  }
  IoStatus read(std::span<std::uint8_t> out, Deadline d) override { return t_->read(out, d); }
  IoStatus drain(Deadline d) override { return t_->drain(d); }
  IoStatus flush() override { return t_->flush(); }
  bool is_open() const override { return t_->is_open(); }
  std::string describe() const override { return t_->describe(); }
  using Transport::write;
  std::string bytes;

private:
  std::unique_ptr<Transport> t_;
};

struct Shape {
  double w = 0, h = 0, length = 0;
};

Shape of(const std::vector<PolylineMm>& ps) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& p : ps)
    for (const auto& q : p) {
      x0 = std::min(x0, q.x), y0 = std::min(y0, q.y), x1 = std::max(x1, q.x), y1 = std::max(y1, q.y);
    }
  return {x1 - x0, y1 - y0, total_length_mm(ps)};
}

}  // namespace

TEST(Hp2xx, RendersTheSameOutlinesAsTheSimulatorRecorded) {
  ASSERT_EQ(std::system("command -v hp2xx >/dev/null"), 0) << "hp2xx is not installed (scripts/setup.sh installs it)";
  const auto p = test::shipped("generic-hpgl-serial");
  simulators::SimOptions so;
  so.speed_factor = 50;
  auto server = simulators::SimServer::on_pty(p, so);
  LineSettings ls;
  ls.baud = 9600;
  Capture cap(make_termios_transport(server->path(), ls));
  ASSERT_TRUE(cap.open(deadline_in(std::chrono::seconds(1))).ok());
  ToolPath path;
  path.polylines = test::patches(6);
  JobControl control;
  RunOptions o;
  o.deadline = deadline_in(std::chrono::seconds(20));
  const auto r = make_driver(p)->run(path, cap, control, o);
  ASSERT_TRUE(r.ok()) << r.error;
  cap.close(deadline_in(std::chrono::seconds(1)));
  server->stop();
  const Shape sim = of(server->recording().cuts);

  const auto dir = test::temp_dir();
  std::ofstream(dir / "job.hpgl", std::ios::binary) << cap.bytes;
  const std::string cmd = "hp2xx -q -t -m hpgl -f '" + (dir / "out.hpgl").string() + "' '" + (dir / "job.hpgl").string() + "' >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(dir / "out.hpgl");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string out = ss.str();
  // hp2xx writes PU x,y; and PD x,y; one point each, in the input's units.
  const std::regex cmd_re("(PU|PD)([-0-9.]+),([-0-9.]+);");
  std::vector<PolylineMm> drawn;
  PointMm pos{};
  bool down = false;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), cmd_re); it != std::sregex_iterator(); ++it) {
    const PointMm q{std::stod((*it)[2]) / p.units_per_mm, std::stod((*it)[3]) / p.units_per_mm};
    if ((*it)[1] == "PD") {
      if (!down) drawn.push_back({pos});
      drawn.back().push_back(q);
      down = true;
    } else {
      down = false;
    }
    pos = q;
  }
  ASSERT_FALSE(drawn.empty()) << out.substr(0, 400);
  const Shape hp = of(drawn);
  EXPECT_NEAR(hp.w, sim.w, 0.01 * sim.w);
  EXPECT_NEAR(hp.h, sim.h, 0.01 * sim.h);
  EXPECT_NEAR(hp.length, sim.length, 0.01 * sim.length);
  std::cerr << "    hp2xx: " << hp.w << " x " << hp.h << " mm, " << hp.length << " mm pen down; simulator: " << sim.w << " x " << sim.h << " mm, "
            << sim.length << " mm\n";
}
