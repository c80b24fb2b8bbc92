// The virtual GRBL 1.1 machine: a serial RX buffer (lines wait there until the planner
// has a free block, and `ok` is sent when a line leaves it), a planner of N blocks run at
// the feed rate, realtime '?' '!' '~' and soft reset, error:N for bad lines.
#include "devices/protocol/grbl.hpp"
#include "devices/protocol/numbers.hpp"
#include "simulators/sim_device.hpp"

namespace coverit::simulators {
namespace {

using namespace devices;

class GrblInterpreter final : public Interpreter {
public:
  bool on_arrival(char c, SimMachine& m, std::string&) override {
    switch (c) {
      case grbl::kStatusQuery: m.reply(status(m)); return true;
      case grbl::kFeedHold: m.set_hold(true); return true;
      case grbl::kCycleStart: m.set_hold(false); return true;
      case grbl::kSoftReset:
        m.clear_buffer();
        m.set_hold(false);
        m.reply("\r\nGrbl 1.1h ['$' for help]\r\n");
        return true;
      default: return false;
    }
  }

  std::size_t take(std::string_view buf, SimMachine& m) override {
    const std::size_t nl = buf.find('\n');
    if (nl == std::string_view::npos) {
      if (buf.size() >= m.capacity()) {  // a line longer than the RX buffer
        m.reply("error:11\r\n");
        m.count_error();
        return buf.size();
      }
      return 0;
    }
    const std::string_view text = buf.substr(0, nl);
    if (!text.empty() && text.front() == '$') {
      m.reply("ok\r\n");
      return nl + 1;
    }
    const grbl::Parsed p = grbl::parse_line(text);
    if (!p.ok) {
      m.count_error();
      m.reply("error:" + std::to_string(p.error) + "\r\n");
      return nl + 1;
    }
    if (!p.empty) {
      if (int err = run(p.line, m); err != 0) {
        m.count_error();
        m.reply("error:" + std::to_string(err) + "\r\n");
        return nl + 1;
      }
    }
    m.reply("ok\r\n");
    return nl + 1;
  }

private:
  bool tool_down(const SimMachine& m) const {
    const GrblTool& g = m.profile().grbl;
    return g.z_axis ? z_ < (g.z_up_mm + g.z_down_mm) / 2 : spindle_;
  }

  void init(const SimMachine& m) {
    if (z_init_) return;
    z_init_ = true;
    z_ = m.profile().grbl.z_up_mm;
  }

  int run(const grbl::Line& l, SimMachine& m) {
    init(m);
    const std::string& c = l.code;
    if (c == "G21" || c == "G90" || c == "G17" || c == "G94" || c == "G54") {
      if (c == "G90") relative_ = false;
      return 0;
    }
    if (c == "G91") {
      relative_ = true;
      return 0;
    }
    if (c == "G20") return 20;  // inches: not on this machine
    if (c == "M3" || c == "M4" || c == "M5") {
      spindle_ = c != "M5";
      m.move_to(m.position(), tool_down(m));
      return 0;
    }
    if (c == "G4") {
      m.dwell(l.p.value_or(0));
      return 0;
    }
    if (c == "G0" || c == "G1" || (c.empty() && (l.x || l.y || l.z))) {
      if (c == "G1" && !l.f && feed_ <= 0) return 22;
      if (l.f) feed_ = *l.f;
      const double rapid = m.profile().speed.max;
      m.set_speed(((c == "G0") ? rapid : feed_) / 60.0);
      if (l.z) {
        const double dz = relative_ ? *l.z : *l.z - z_;
        z_ += dz;
        m.dwell(std::abs(dz) / (((c == "G0") ? rapid : feed_) / 60.0));
        m.move_to(m.position(), tool_down(m));
      }
      if (l.x || l.y) {
        PointMm t = devices::to_device_axes(m.profile(), m.position());  // the machine's axes
        if (relative_) {
          t.x += l.x.value_or(0);
          t.y += l.y.value_or(0);
        } else {
          t.x = l.x.value_or(t.x);
          t.y = l.y.value_or(t.y);
        }
        m.move_to(devices::from_device_axes(m.profile(), t), tool_down(m));
      }
      return 0;
    }
    return 20;
  }

  std::string status(const SimMachine& m) {
    init(m);
    std::string s = "<";
    s += m.hold() ? "Hold:0" : (m.fill() > 0 || m.motions_queued() > 0) ? "Run" : "Idle";
    s += "|MPos:";
    const PointMm here = to_device_axes(m.profile(), m.position());
    append_fixed(s, here.x, 3);
    s += ',';
    append_fixed(s, here.y, 3);
    s += ',';
    append_fixed(s, z_, 3);
    s += "|Bf:";
    const long blocks = m.profile().buffer.planner_blocks;
    append_int(s, std::max(0L, blocks - static_cast<long>(m.motions_queued())));
    s += ',';
    append_int(s, static_cast<long>(m.capacity() - std::min(m.capacity(), m.fill())));
    s += ">\r\n";
    return s;
  }

  double z_ = 0;
  bool z_init_ = false;
  double feed_ = 0;
  bool spindle_ = false;
  bool relative_ = false;
};

}  // namespace

std::unique_ptr<Interpreter> make_grbl_interpreter() { return std::make_unique<GrblInterpreter>(); }

}  // namespace coverit::simulators
