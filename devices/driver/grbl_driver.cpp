// GRBL machines: G21/G90, the tool on Z (or M3/M5), G0 to each polyline's start, G1 along
// it; character counting keeps the unanswered lines within the 128-byte RX buffer; every
// `ok` acknowledges a line (and, at a polyline's last line, the polyline); error:N and
// ALARM:N fail the job. Done when all lines are answered and '?' reports Idle with the
// planner empty at the expected position.
#include <cmath>
#include <deque>

#include "devices/driver/link.hpp"
#include "devices/protocol/grbl.hpp"

namespace coverit::devices {
namespace {

using detail::Link;

class GrblDriver final : public Driver {
public:
  explicit GrblDriver(const CutterProfile& p) : p_(p) {}

  JobResult run(const ToolPath& path, Transport& t, JobControl& control, const RunOptions& o) override {
    const auto t0 = Clock::now();
    grbl::ReplyDecoder dec;
    std::deque<grbl::Event> events;
    Link link(t, control, o, [&](std::string_view in) {
      for (auto& e : dec.feed(in)) events.push_back(std::move(e));
    });
    if (const std::string bad = check_tool_path(p_, path); !bad.empty()) {
      link.fail(bad);
      return link.finish(t0);
    }
    const GrblTool& g = p_.grbl;
    const double feed = path.speed.value_or(p_.speed.default_value);
    const double force = path.force.value_or(p_.force.default_value);
    struct Out {
      std::string text;
      std::size_t path_done = 0;  // 1-based polyline finished by this line (0: none)
    };
    std::vector<Out> lines;
    auto add = [&](const grbl::Line& l, std::size_t path_done = 0) { lines.push_back({grbl::encode(l), path_done}); };
    std::size_t start = 0;
    while (start < p_.init.size()) {
      const std::size_t nl = p_.init.find('\n', start);
      const std::string l = p_.init.substr(start, nl == std::string::npos ? std::string::npos : nl - start);
      if (!l.empty()) lines.push_back({l + "\n", 0});
      if (nl == std::string::npos) break;
      start = nl + 1;
    }
    auto tool_up = [&] {
      if (g.z_axis) add({"G0", {}, {}, g.z_up_mm, {}, {}, {}});
      else add({"M5", {}, {}, {}, {}, {}, {}});
      if (g.dwell_ms) add({"G4", {}, {}, {}, {}, {}, g.dwell_ms / 1000.0});
    };
    auto tool_down = [&] {
      if (g.z_axis) add({"G1", {}, {}, g.z_down_mm, feed, {}, {}});
      else add({"M3", {}, {}, {}, {}, force, {}});
      if (g.dwell_ms) add({"G4", {}, {}, {}, {}, {}, g.dwell_ms / 1000.0});
    };
    tool_up();
    std::size_t npaths = 0;
    for (const PolylineMm& pl : path.polylines) {
      if (pl.empty()) continue;
      ++npaths;
      const PointMm first = to_device_axes(p_, pl.front());
      add({"G0", first.x, first.y, {}, {}, {}, {}});
      tool_down();
      for (std::size_t i = 1; i < pl.size(); ++i) {
        const PointMm q = to_device_axes(p_, pl[i]);
        add({"G1", q.x, q.y, {}, feed, {}, {}});
      }
      tool_up();
      lines.back().path_done = npaths;
    }
    start = 0;
    while (start < p_.end.size()) {
      const std::size_t nl = p_.end.find('\n', start);
      const std::string l = p_.end.substr(start, nl == std::string::npos ? std::string::npos : nl - start);
      if (!l.empty()) lines.push_back({l + "\n", 0});
      if (nl == std::string::npos) break;
      start = nl + 1;
    }
    // Where the machine must be at the end: the end sequence's last XY, else the last point.
    std::optional<PointMm> expect_end;
    {
      PointMm pos{};
      bool any = false;
      for (const Out& l : lines) {
        const auto pl = grbl::parse_line(std::string_view(l.text).substr(0, l.text.size() - 1));
        if (pl.ok && (pl.line.x || pl.line.y)) {
          pos = {pl.line.x.value_or(pos.x), pl.line.y.value_or(pos.y)};
          any = true;
        }
      }
      if (any) expect_end = pos;
    }

    JobProgress& pr = link.progress();
    pr.paths_total = npaths;
    for (const Out& l : lines) pr.bytes_total += l.text.size();

    const std::size_t rx = p_.buffer.bytes;
    std::deque<std::size_t> in_flight;  // indexes of lines sent and not yet answered
    std::size_t in_rx = 0;
    std::optional<grbl::Status> status;
    auto take_events = [&] {
      while (!events.empty() && !link.failed()) {
        const grbl::Event e = events.front();
        events.pop_front();
        switch (e.kind) {
          case grbl::Event::Kind::Ok: {
            if (in_flight.empty()) {
              link.fail("the machine answered 'ok' to a line that was never sent");
              return;
            }
            const std::size_t i = in_flight.front();
            in_flight.pop_front();
            in_rx -= lines[i].text.size();
            pr.bytes_acked += lines[i].text.size();
            if (lines[i].path_done) pr.paths_acked = lines[i].path_done;
            link.report();
            break;
          }
          case grbl::Event::Kind::Error: {
            const std::size_t i = in_flight.empty() ? 0 : in_flight.front();
            std::string l = lines[i].text;
            l.pop_back();
            link.fail("GRBL rejected line " + std::to_string(i + 1) + " '" + l + "': error " + std::to_string(e.code) + " (" +
                      grbl::error_text(e.code) + ")");
            return;
          }
          case grbl::Event::Kind::Alarm:
            link.fail("GRBL alarm " + std::to_string(e.code) + " (" + grbl::alarm_text(e.code) + ")");
            return;
          case grbl::Event::Kind::Status: status = e.status; break;
          case grbl::Event::Kind::Welcome:
            if (pr.bytes_sent > 0) {
              link.fail("GRBL reset itself during the job");
              return;
            }
            break;
          case grbl::Event::Kind::Message: break;
          case grbl::Event::Kind::Malformed:
            link.fail("malformed reply '" + detail::printable(e.text) + "' from GRBL");
            return;
        }
      }
    };

    bool ok = true;
    for (std::size_t i = 0; ok && i < lines.size(); ++i) {
      const std::size_t len = lines[i].text.size();
      ok = link.wait_for([&] { take_events(); return in_rx + len <= rx || link.failed(); }, "'ok' from GRBL (a line was lost?)");
      if (!ok) break;
      if (control.paused()) {
        (void)t.write(std::string_view("!"), Clock::now() + std::chrono::seconds(1));
        ok = link.wait_for([&] { take_events(); link.alive(); return !control.paused() || control.cancelled(); }, "resume");
        (void)t.write(std::string_view("~"), Clock::now() + std::chrono::seconds(1));
        if (!ok) break;
      }
      ok = link.send(lines[i].text);
      if (!ok) break;
      in_flight.push_back(i);
      in_rx += len;
      if (lines[i].path_done) pr.paths_sent = lines[i].path_done;
      take_events();
    }
    if (ok) ok = link.wait_for([&] { take_events(); return in_flight.empty() || link.failed(); }, "'ok' for the last lines (a line was lost?)");
    const int blocks = p_.buffer.planner_blocks;
    while (ok) {
      status.reset();
      ok = link.send(std::string_view("?")) &&
           link.wait_for([&] { take_events(); return status.has_value() || link.failed(); }, "the '?' status report");
      if (!ok) break;
      const bool empty = !status->planner_free || *status->planner_free >= blocks;
      if (status->state == "Idle" && empty) {
        if (expect_end && (std::abs(status->x - expect_end->x) > 0.0015 || std::abs(status->y - expect_end->y) > 0.0015)) {
          link.fail("the machine ended at (" + std::to_string(status->x) + ", " + std::to_string(status->y) +
                    ") instead of the job's end point: bytes were lost or changed on the line");
          ok = false;
        }
        break;
      }
      if (status->state == "Alarm") {
        link.fail("GRBL is in alarm state");
        ok = false;
        break;
      }
      link.poll(Clock::now() + std::chrono::milliseconds(20));
      link.alive();
    }
    if (control.cancelled()) {
      // Feed hold, soft reset (drops the buffer), then lift the tool and go home.
      (void)t.write(std::string_view("!"), Clock::now() + std::chrono::seconds(1));
      (void)t.write(std::string_view("\x18"), Clock::now() + std::chrono::seconds(1));
      std::string lift = g.z_axis ? grbl::encode({"G0", {}, {}, g.z_up_mm, {}, {}, {}}) : grbl::encode({"M5", {}, {}, {}, {}, {}, {}});
      lift += grbl::encode({"G0", 0.0, 0.0, {}, {}, {}, {}});
      (void)t.write(std::string_view(lift), Clock::now() + std::chrono::seconds(1));
    }
    return link.finish(t0);
  }

private:
  const CutterProfile& p_;
};

}  // namespace

std::unique_ptr<Driver> make_grbl_driver(const CutterProfile& profile) { return std::make_unique<GrblDriver>(profile); }

}  // namespace coverit::devices
