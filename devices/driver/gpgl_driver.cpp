// GP-GL cutters (Silhouette over USB, Graphtec in GP-GL mode): ESC EOT, ESC ENQ for the
// status (no media fails the job at once), speed !, force FX, blade offset FC, tool J,
// M/D in y,x when the profile says so. Flow control: the USB pipe pushes back (fill="enq":
// the status is polled at the end until the cutter is ready again), or XON/XOFF on serial.
#include <cmath>
#include <deque>
#include <optional>

#include "devices/driver/link.hpp"
#include "devices/protocol/gpgl.hpp"
#include "devices/protocol/numbers.hpp"

namespace coverit::devices {
namespace {

using detail::Link;

class GpglDriver final : public Driver {
public:
  explicit GpglDriver(const CutterProfile& p) : p_(p) {}

  JobResult run(const ToolPath& path, Transport& t, JobControl& control, const RunOptions& o) override {
    const auto t0 = Clock::now();
    gpgl::ReplyDecoder dec;
    std::deque<gpgl::Event> events;
    Link link(t, control, o, [&](std::string_view in) {
      for (char c : in) {
        if (c == '\x13') link.set_xoff(true);
        else if (c == '\x11') link.set_xoff(false);
        else
          for (auto& e : dec.feed(std::string_view(&c, 1))) events.push_back(std::move(e));
      }
    });
    if (const std::string bad = check_tool_path(p_, path); !bad.empty()) {
      link.fail(bad);
      return link.finish(t0);
    }
    const Tool& tool = *p_.find_tool(path.tool);
    const double upm = p_.units_per_mm;
    const bool yx = p_.quirks.yx_order;
    auto args = [&](PointMm sheet, std::vector<long>& out) {
      const PointMm q = to_device_axes(p_, sheet);
      const long x = to_device_units(q.x, upm), y = to_device_units(q.y, upm);
      out.push_back(yx ? y : x);
      out.push_back(yx ? x : y);
    };
    if (p_.buffer.fill == FlowControl::XonXoff && p_.serial) link.set_pacing(p_.serial->baud / 10.0, 16);

    std::optional<gpgl::Status> status;
    auto take_events = [&] {
      while (!events.empty()) {
        const gpgl::Event e = events.front();
        events.pop_front();
        if (e.kind == gpgl::Event::Kind::Status) status = e.status;
        // Text replies (FG, TB) are not asked for during a job: ignored.
      }
    };
    auto ask_status = [&]() -> bool {
      status.reset();
      if (!link.send(gpgl::encode(gpgl::Command{gpgl::Op::Status, {}}))) return false;
      return link.wait_for([&] { take_events(); return status.has_value(); }, "the ESC ENQ status answer");
    };

    JobProgress& pr = link.progress();
    std::string header = p_.init;
    bool ok = link.send(header) && ask_status();
    if (ok && *status == gpgl::Status::NoMedia) {
      link.fail("the cutter has no media loaded");
      ok = false;
    }
    std::string setup;
    if (ok) {
      setup += gpgl::encode(gpgl::Command{gpgl::Op::Tool, {tool.slot}});
      setup += gpgl::encode(gpgl::Command{gpgl::Op::Speed, {std::lround(path.speed.value_or(p_.speed.default_value))}});
      setup += gpgl::encode(gpgl::Command{gpgl::Op::Force, {std::lround(path.force.value_or(p_.force.default_value))}});
      setup += gpgl::encode(gpgl::Command{gpgl::Op::BladeOffset, {tool.cuts ? to_device_units(tool.blade_offset_mm, upm) : 0}});
    }
    std::vector<std::string> chunks;
    const std::size_t max_points = 32;
    for (const PolylineMm& pl : path.polylines) {
      if (pl.empty()) continue;
      gpgl::Command m{gpgl::Op::Move, {}};
      args(pl.front(), m.args);
      std::string s = gpgl::encode(m);
      for (std::size_t i = 1; i < pl.size(); i += max_points) {
        gpgl::Command d{gpgl::Op::Draw, {}};
        for (std::size_t j = i; j < std::min(pl.size(), i + max_points); ++j) args(pl[j], d.args);
        s += gpgl::encode(d);
      }
      chunks.push_back(std::move(s));
    }
    pr.paths_total = chunks.size();
    pr.bytes_total = header.size() + 2 + setup.size() + p_.end.size();
    for (const auto& c : chunks) pr.bytes_total += c.size();
    if (ok) ok = link.send(setup);
    // With the pipe pushing back, a status question waits behind everything sent before it:
    // ask every half buffer, so that each answer comes within one half buffer of motion
    // (and no media mid-job is seen at once).
    const bool enq = p_.buffer.fill == FlowControl::Enq;
    std::size_t since_status = 0;
    for (std::size_t i = 0; ok && i < chunks.size(); ++i) {
      for (std::size_t off = 0; ok && off < chunks[i].size(); off += 64) {
        const std::string_view piece = std::string_view(chunks[i]).substr(off, 64);
        ok = link.send(piece);
        since_status += piece.size();
        if (ok && enq && since_status >= p_.buffer.bytes / 2) {
          since_status = 0;
          ok = ask_status();
          if (ok && *status == gpgl::Status::NoMedia) {
            link.fail("the cutter reports no media loaded (the sheet came out mid-job?)");
            ok = false;
          }
        }
      }
      take_events();
      if (ok) {
        pr.paths_sent = i + 1;
        link.report();
      }
    }
    if (ok) ok = link.send(p_.end);
    // Done means the cutter says ready with everything run, twice in a row: the status is
    // one unchecked byte, and one flipped bit turns "1" (moving) into "0" (ready).
    int ready_in_a_row = 0;
    while (ok) {
      ok = ask_status();
      if (!ok) break;
      if (*status == gpgl::Status::Ready && ++ready_in_a_row < 2) {
        link.poll(Clock::now() + std::chrono::milliseconds(20));
        continue;
      }
      if (*status != gpgl::Status::Ready) ready_in_a_row = 0;
      if (*status == gpgl::Status::Ready) {
        pr.bytes_acked = pr.bytes_sent;
        pr.paths_acked = pr.paths_total;
        link.report();
        break;
      }
      if (*status == gpgl::Status::NoMedia) {
        link.fail("the cutter reports no media loaded (the sheet came out mid-job?)");
        ok = false;
        break;
      }
      link.poll(Clock::now() + std::chrono::milliseconds(20));
      link.alive();  // "moving" is a sign of life
    }
    if (control.cancelled()) {
      const std::string stop = gpgl::encode(gpgl::Command{gpgl::Op::Init, {}}) + gpgl::encode(gpgl::Command{gpgl::Op::Home, {}});
      (void)t.write(std::string_view(stop), Clock::now() + std::chrono::seconds(1));
    }
    return link.finish(t0);
  }

private:
  const CutterProfile& p_;
};

}  // namespace

std::unique_ptr<Driver> make_gpgl_driver(const CutterProfile& profile) { return std::make_unique<GpglDriver>(profile); }

}  // namespace coverit::devices
