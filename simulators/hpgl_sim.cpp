// The virtual HP-GL cutter: device-control escapes answered on arrival (ESC.B free
// buffer, ESC.E extended error, ESC.O extended status); HP-GL instructions run from the
// buffer in order; OA/OE/OS/OH answered when reached (so OA proves what came before it ran).
#include <cmath>

#include "devices/protocol/hpgl.hpp"
#include "devices/protocol/numbers.hpp"
#include "simulators/sim_device.hpp"

namespace coverit::simulators {
namespace {

using namespace devices;

class HpglInterpreter final : public Interpreter {
public:
  bool on_arrival(char c, SimMachine& m, std::string& pending) override {
    if (esc_ == 0) {
      if (c != '\x1b') return false;
      esc_ = 1;
      return true;
    }
    if (esc_ == 1) {
      esc_ = 0;
      if (c == '.') {
        esc_ = 2;
        return true;
      }
      dc_error_ = 11;
      pending.clear();
      return false;
    }
    esc_ = 0;
    std::string r;
    switch (c) {
      case 'B': {
        const std::size_t free = m.flow_control_ignored() ? m.capacity() : m.capacity() - std::min(m.capacity(), m.fill());
        append_int(r, static_cast<long>(free));
        break;
      }
      case 'E':
        append_int(r, dc_error_);
        dc_error_ = 0;
        break;
      case 'O': {
        long status = (m.fill() > 0 || m.motions_queued() > 0) ? 8 : 0;
        if (!m.media_loaded()) status |= 32;
        append_int(r, status);
        break;
      }
      default: dc_error_ = 12; return true;
    }
    r += '\r';
    m.reply(r);
    return true;
  }

  void on_overflow(SimMachine&) override { dc_error_ = 16; }

  std::size_t take(std::string_view buf, SimMachine& m) override {
    std::size_t sep = 0;
    while (sep < buf.size() && (buf[sep] == ';' || buf[sep] == ' ' || buf[sep] == '\r' || buf[sep] == '\n')) ++sep;
    if (sep) return sep;
    const hpgl::Parsed p = hpgl::parse_command(buf);
    if (p.status == hpgl::Parsed::Status::Incomplete) return 0;
    if (p.status == hpgl::Parsed::Status::Error) {
      error_ = p.error;
      m.count_error();
      return p.consumed;
    }
    run(p.command, m);
    return p.consumed;
  }

private:
  void run(const hpgl::Command& c, SimMachine& m) {
    const double upm = m.profile().units_per_mm;
    auto to_mm = [&](long x, long y) { return PointMm{static_cast<double>(x) / upm, static_cast<double>(y) / upm}; };
    auto moves = [&](bool down, bool relative) {
      for (std::size_t i = 0; i + 1 < c.args.size(); i += 2) {
        PointMm t = to_mm(c.args[i], c.args[i + 1]);  // the device's axes
        if (relative) {
          const PointMm here = devices::to_device_axes(m.profile(), m.position());
          t = {here.x + t.x, here.y + t.y};
        }
        m.move_to(devices::from_device_axes(m.profile(), t), down && pen_selected_);
      }
      if (c.args.empty()) m.move_to(m.position(), down && pen_selected_);
    };
    switch (c.op) {
      case hpgl::Op::IN:
        error_ = 0;
        relative_ = false;
        pen_down_ = false;
        m.move_to(m.position(), false);
        break;
      case hpgl::Op::SP:
        pen_selected_ = c.args.empty() || c.args[0] != 0;
        if (pen_selected_) m.select_tool(c.args.empty() ? 1 : static_cast<int>(c.args[0]));
        if (!pen_selected_) m.move_to(m.position(), false);
        break;
      case hpgl::Op::VS:
        if (!c.args.empty()) {
          if (c.args[0] <= 0) error_ = 3;
          else m.set_speed(static_cast<double>(c.args[0]) * 10.0);
        }
        break;
      case hpgl::Op::FS: break;
      case hpgl::Op::PU: pen_down_ = false; moves(false, relative_); break;
      case hpgl::Op::PD: pen_down_ = true; moves(true, relative_); break;
      case hpgl::Op::PA: relative_ = false; if (!c.args.empty()) moves(pen_down_, false); break;
      case hpgl::Op::PR: relative_ = true; if (!c.args.empty()) moves(pen_down_, true); break;
      case hpgl::Op::OA: {
        std::string r;
        const PointMm here = devices::to_device_axes(m.profile(), m.position());
        append_int(r, std::lround(here.x * upm));
        r += ',';
        append_int(r, std::lround(here.y * upm));
        r += ',';
        append_int(r, m.tool_down() ? 1 : 0);
        r += '\r';
        m.reply(r);
        break;
      }
      case hpgl::Op::OE: {
        std::string r;
        append_int(r, error_);
        r += '\r';
        error_ = 0;
        m.reply(r);
        break;
      }
      case hpgl::Op::OS: {
        std::string r;
        append_int(r, 8 + (error_ ? 32 : 0));
        r += '\r';
        m.reply(r);
        break;
      }
      case hpgl::Op::OH: {
        std::string r = "0,0,";
        append_int(r, std::lround(m.profile().width_mm * upm));
        r += ',';
        append_int(r, std::lround(m.profile().length_mm * upm));
        r += '\r';
        m.reply(r);
        break;
      }
      default: break;
    }
  }

  int esc_ = 0;
  long error_ = 0;
  long dc_error_ = 0;
  bool relative_ = false;
  bool pen_down_ = false;
  bool pen_selected_ = true;
};

}  // namespace

std::unique_ptr<Interpreter> make_hpgl_interpreter() { return std::make_unique<HpglInterpreter>(); }

}  // namespace coverit::simulators
