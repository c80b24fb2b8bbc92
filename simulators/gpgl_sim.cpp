// The virtual GP-GL (Graphtec / Silhouette) cutter: ESC ENQ answered on arrival with
// 0 ready, 1 moving, 2 no media, 3 paused; commands up to ETX run in order; coordinates
// in y,x order when the profile says so.
#include "devices/protocol/gpgl.hpp"
#include "simulators/sim_device.hpp"

namespace coverit::simulators {
namespace {

using namespace devices;

class GpglInterpreter final : public Interpreter {
public:
  bool on_arrival(char c, SimMachine& m, std::string& pending) override {
    if (!esc_) {
      if (c != gpgl::kEsc) return false;
      esc_ = true;
      return true;
    }
    esc_ = false;
    if (c == '\x05') {
      char s = '0';
      if (!m.media_loaded()) s = '2';
      else if (m.hold()) s = '3';
      else if (m.fill() > 0 || m.motions_queued() > 0) s = '1';
      m.reply(std::string{s, gpgl::kEtx});
      return true;
    }
    pending = std::string(1, gpgl::kEsc);  // ESC EOT and others run in order from the buffer
    return false;
  }

  std::size_t take(std::string_view buf, SimMachine& m) override {
    std::size_t sep = 0;
    while (sep < buf.size() && (buf[sep] == gpgl::kEtx || buf[sep] == ' ' || buf[sep] == '\r' || buf[sep] == '\n')) ++sep;
    if (sep) return sep;
    const gpgl::Parsed p = gpgl::parse_command(buf);
    if (p.status == gpgl::Parsed::Status::Incomplete) return 0;
    if (p.status == gpgl::Parsed::Status::Error) {
      m.count_error();
      return p.consumed;
    }
    const double upm = m.profile().units_per_mm;
    const bool yx = m.profile().quirks.yx_order;
    auto pt = [&](long a, long b) {
      const double x = static_cast<double>(yx ? b : a) / upm;
      const double y = static_cast<double>(yx ? a : b) / upm;
      return devices::from_device_axes(m.profile(), PointMm{x, y});
    };
    const auto& a = p.command.args;
    switch (p.command.op) {
      case gpgl::Op::Init: m.move_to(m.position(), false); break;
      case gpgl::Op::Home: m.move_to({0, 0}, false); break;
      case gpgl::Op::Move: m.move_to(pt(a[0], a[1]), false); break;
      case gpgl::Op::Draw:
        for (std::size_t i = 0; i + 1 < a.size(); i += 2) m.move_to(pt(a[i], a[i + 1]), true);
        break;
      case gpgl::Op::Tool: m.select_tool(static_cast<int>(a[0])); break;
      case gpgl::Op::Speed: m.set_speed(static_cast<double>(a[0]) * 10.0); break;  // level ~ cm/s
      case gpgl::Op::Firmware: m.reply(std::string("SIM GP-GL V1.00") + gpgl::kEtx); break;
      case gpgl::Op::TB: m.reply(std::string("    0,    0") + gpgl::kEtx); break;
      default: break;
    }
    return p.consumed;
  }

private:
  bool esc_ = false;
};

}  // namespace

std::unique_ptr<Interpreter> make_gpgl_interpreter() { return std::make_unique<GpglInterpreter>(); }

}  // namespace coverit::simulators
