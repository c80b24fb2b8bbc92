// HP-GL cutters (generic serial, Graphtec in HP-GL mode, Roland CAMM-GL): PU/PD in device
// units, an OA after every polyline (the reply proves the polyline ran and where the knife
// ended), OE and ESC.E at the end for device errors, and a last OA so that "done" means
// the buffer is empty. Flow control: XON/XOFF with pacing to the line rate, ESC.B polling,
// or the transport's own (USB).
#include <cmath>
#include <deque>

#include "devices/driver/link.hpp"
#include "devices/protocol/hpgl.hpp"
#include "devices/protocol/numbers.hpp"

namespace coverit::devices {
namespace {

using detail::Link;

std::string point_text(DevicePoint p) {
  std::string s = "(";
  append_int(s, p.x);
  s += ',';
  append_int(s, p.y);
  return s + ")";
}

class HpglDriver final : public Driver {
public:
  explicit HpglDriver(const CutterProfile& p) : p_(p) {}

  JobResult run(const ToolPath& path, Transport& t, JobControl& control, const RunOptions& o) override {
    const auto t0 = Clock::now();
    std::deque<std::string> replies;
    hpgl::ReplyDecoder dec;
    Link link(t, control, o, [&](std::string_view in) {
      for (const hpgl::Event& e : dec.feed(in)) {
        if (e.kind == hpgl::Event::Kind::Xoff) link.set_xoff(true);
        else if (e.kind == hpgl::Event::Kind::Xon) link.set_xoff(false);
        else replies.push_back(e.text);
      }
    });
    if (const std::string bad = check_tool_path(p_, path); !bad.empty()) {
      link.fail(bad);
      return link.finish(t0);
    }
    const Tool& tool = *p_.find_tool(path.tool);
    const double upm = p_.units_per_mm;
    auto dev = [&](PointMm sheet) {
      const PointMm q = to_device_axes(p_, sheet);
      return DevicePoint{to_device_units(q.x, upm), to_device_units(q.y, upm)};
    };

    // Commands per polyline, each short enough to fit the device buffer whole.
    const std::size_t max_cmd = std::max<std::size_t>(24, std::min<std::size_t>(256, p_.buffer.bytes / 4));
    std::vector<std::string> chunks;
    std::vector<DevicePoint> ends;
    for (const PolylineMm& pl : path.polylines) {
      std::string s;
      if (pl.empty()) continue;
      s += hpgl::encode(hpgl::pen_up(dev(pl.front())));
      std::string pd = "PD";
      for (std::size_t i = 1; i < pl.size(); ++i) {
        std::string pt;
        const DevicePoint d = dev(pl[i]);
        append_int(pt, d.x);
        pt += ',';
        append_int(pt, d.y);
        if (pd.size() > 2 && pd.size() + pt.size() + 2 > max_cmd) {
          s += pd + ";";
          pd = "PD";
        }
        if (pd.size() > 2) pd += ',';
        pd += pt;
      }
      s += pl.size() > 1 ? pd + ";" : std::string("PD;");
      s += "PU;";
      if (o.verify_paths) s += "OA;";
      chunks.push_back(std::move(s));
      ends.push_back(dev(pl.back()));
    }
    std::string header = p_.init;
    header += "SP" + std::to_string(tool.slot) + ";";
    std::string v;
    if (p_.speed.unit == "cm/s") {
      append_int(v, std::lround(path.speed.value_or(p_.speed.default_value)));
      header += "VS" + v + ";";
    }
    std::string f;
    append_int(f, std::lround(path.force.value_or(p_.force.default_value)));
    header += "FS" + f + ";";
    const std::string footer = p_.end;
    JobProgress& pr = link.progress();
    pr.paths_total = chunks.size();
    pr.bytes_total = header.size() + footer.size() + 3;
    std::vector<std::size_t> end_offset;
    for (const auto& c : chunks) {
      pr.bytes_total += c.size();
      end_offset.push_back((end_offset.empty() ? header.size() : end_offset.back()) + c.size());
    }

    const bool xonxoff = p_.buffer.fill == FlowControl::XonXoff;
    const bool escb = p_.buffer.fill == FlowControl::EscB;
    if (xonxoff && p_.serial) link.set_pacing(p_.serial->baud / 10.0, 16);

    std::size_t acked = 0;  // OA replies matched
    std::optional<long> number_reply;
    // Replies come in order: OA answers (x,y,pen) for polylines, single numbers for
    // ESC.B / OE / ESC.E (only one such question is outstanding at a time).
    auto take_replies = [&]() {
      while (!replies.empty() && !link.failed()) {
        const std::string r = replies.front();
        replies.pop_front();
        if (r.find(',') != std::string::npos) {
          auto pos = hpgl::parse_position(r);
          if (!pos) {
            link.fail("malformed position reply '" + detail::printable(r) + "' from the cutter");
            return;
          }
          if (acked < ends.size()) {
            if (pos->x != ends[acked].x || pos->y != ends[acked].y) {
              link.fail("after polyline " + std::to_string(acked + 1) + " the cutter is at " + point_text({pos->x, pos->y}) +
                        ", expected " + point_text(ends[acked]) + ": bytes were lost or changed on the line");
              return;
            }
            ++acked;
            pr.paths_acked = acked;
            pr.bytes_acked = end_offset[acked - 1];
            link.report();
          } else {
            final_oa_ = true;
          }
        } else {
          auto n = hpgl::parse_number(r);
          if (!n) {
            link.fail("malformed reply '" + detail::printable(r) + "' from the cutter");
            return;
          }
          number_reply = n;
        }
      }
    };
    auto send = [&](std::string_view s) {
      std::size_t done = 0;
      while (done < s.size()) {
        std::size_t n = s.size() - done;
        if (escb) {
          number_reply.reset();
          if (!link.send(hpgl::encode(hpgl::Command{hpgl::Op::EscB, {}}))) return false;
          if (!link.wait_for([&] { take_replies(); return number_reply.has_value() || link.failed(); }, "the ESC.B buffer-space answer")) return false;
          const long room = *number_reply;
          number_reply.reset();
          if (room <= 0) {
            link.poll(Clock::now() + std::chrono::milliseconds(5));
            continue;
          }
          n = std::min<std::size_t>(n, static_cast<std::size_t>(room));
        } else {
          n = std::min<std::size_t>(n, 64);
        }
        if (!link.send(s.substr(done, n))) return false;
        done += n;
        take_replies();
        if (link.failed()) return false;
      }
      return true;
    };

    bool ok = send(header);
    for (std::size_t i = 0; ok && i < chunks.size(); ++i) {
      ok = send(chunks[i]);
      if (ok) {
        pr.paths_sent = i + 1;
        link.report();
      }
    }
    if (ok && o.verify_paths)
      ok = link.wait_for([&] { take_replies(); return acked == ends.size() || link.failed(); }, "the position after the last polyline");
    if (ok) {
      number_reply.reset();
      ok = send("OE;") && link.wait_for([&] { take_replies(); return number_reply.has_value() || link.failed(); }, "the OE error answer");
      if (ok && *number_reply != 0) {
        link.fail("the cutter reported HP-GL error " + std::to_string(*number_reply) + " (" + hpgl::error_text(*number_reply) + ")");
        ok = false;
      }
    }
    if (ok) {
      number_reply.reset();
      ok = send(hpgl::encode(hpgl::Command{hpgl::Op::EscE, {}})) &&
           link.wait_for([&] { take_replies(); return number_reply.has_value() || link.failed(); }, "the ESC.E error answer");
      if (ok && *number_reply != 0) {
        link.fail("the cutter reported device error " + std::to_string(*number_reply) + " (" + hpgl::error_text(*number_reply) + ")");
        ok = false;
      }
    }
    if (ok) {
      final_oa_ = false;
      acked = ends.size();  // any further OA is the final one
      ok = send(footer + "OA;") && link.wait_for([&] { take_replies(); return final_oa_ || link.failed(); }, "the end of the job");
      if (ok) {
        pr.bytes_acked = pr.bytes_sent;
        pr.paths_acked = pr.paths_total;
        link.report();
      }
    }
    if (control.cancelled()) {
      // Tool up and home; what the device still holds is its own.
      (void)t.write(std::string_view("PU;PU0,0;"), Clock::now() + std::chrono::seconds(1));
    }
    return link.finish(t0);
  }

private:
  const CutterProfile& p_;
  bool final_oa_ = false;
};

}  // namespace

std::unique_ptr<Driver> make_hpgl_driver(const CutterProfile& profile) { return std::make_unique<HpglDriver>(profile); }

}  // namespace coverit::devices
