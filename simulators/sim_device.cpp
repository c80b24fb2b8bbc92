#include "simulators/sim_device.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace coverit::simulators {
namespace {

void num(std::string& out, double v) {
  char buf[32];
  double r = std::round(v * 1000) / 1000;
  if (r == 0) r = 0;
  auto res = std::to_chars(buf, buf + sizeof buf, r);
  out.append(buf, res.ptr);
}

void json_polylines(std::string& out, const std::vector<PolylineMm>& ps) {
  out += '[';
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (i) out += ',';
    out += '[';
    for (std::size_t j = 0; j < ps[i].size(); ++j) {
      if (j) out += ',';
      out += '[';
      num(out, ps[i][j].x);
      out += ',';
      num(out, ps[i][j].y);
      out += ']';
    }
    out += ']';
  }
  out += ']';
}

}  // namespace

std::string Recording::to_json() const {
  std::string out = "{\"units\":\"mm\",\"cuts\":";
  json_polylines(out, cuts);
  out += ",\"tip\":";
  json_polylines(out, tip);
  out += ",\"tools\":[";
  for (std::size_t i = 0; i < tools.size(); ++i) {
    if (i) out += ',';
    out += std::to_string(tools[i]);
  }
  out += ']';
  out += "}\n";
  return out;
}

std::string Recording::to_svg(double width_mm, double height_mm) const {
  std::string out = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"";
  num(out, width_mm);
  out += "mm\" height=\"";
  num(out, height_mm);
  out += "mm\" viewBox=\"0 0 ";
  num(out, width_mm);
  out += ' ';
  num(out, height_mm);
  out += "\">\n";
  auto draw = [&](const std::vector<PolylineMm>& ps, const char* colour) {
    for (const PolylineMm& p : ps) {
      out += "  <polyline fill=\"none\" stroke=\"";
      out += colour;
      out += "\" stroke-width=\"0.2\" points=\"";
      for (std::size_t j = 0; j < p.size(); ++j) {
        if (j) out += ' ';
        num(out, p[j].x);
        out += ',';
        num(out, p[j].y);
      }
      out += "\"/>\n";
    }
  };
  draw(cuts, "black");
  draw(tip, "red");
  out += "</svg>\n";
  return out;
}

std::unique_ptr<Interpreter> make_interpreter(const std::string& protocol) {
  if (protocol == "hpgl") return make_hpgl_interpreter();
  if (protocol == "gpgl") return make_gpgl_interpreter();
  if (protocol == "grbl") return make_grbl_interpreter();
  return nullptr;
}

SimDevice::SimDevice(const CutterProfile& profile, SimOptions options)
    : profile_(profile), opt_(options), interp_(make_interpreter(profile.protocol)), rng_(options.faults.seed) {
  capacity_ = opt_.buffer_bytes ? opt_.buffer_bytes : profile_.buffer.bytes;
  if (opt_.buffer_bytes && profile_.buffer.fill == devices::FlowControl::XonXoff) {
    profile_.buffer.xoff_at = std::min(profile_.buffer.xoff_at, capacity_ / 2);
    profile_.buffer.xon_at = std::min(profile_.buffer.xon_at, capacity_ / 4);
  }
  if (profile_.protocol == "grbl" && opt_.faults.ignore_flow_control) capacity_ /= 2;
  if (opt_.speed_factor <= 0) opt_.speed_factor = 1;
  const double a = opt_.initial_blade_deg * M_PI / 180.0;
  blade_ = {std::cos(a), std::sin(a)};
}

void SimDevice::clear_buffer() {
  buffer_.clear();
  motions_.clear();
}

std::size_t SimDevice::accepts() const {
  if (stalled_ || disconnected_) return 0;
  if (opt_.backpressure && !opt_.faults.ignore_flow_control) return capacity_ > buffer_.size() ? capacity_ - buffer_.size() : 0;
  return std::numeric_limits<std::size_t>::max();
}

void SimDevice::receive(std::string_view bytes, SimClock::time_point now) {
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    const char c = bytes[i];
    if (stalled_ && opt_.faults.stall_s > 0) {
      held_input_.append(bytes.substr(i));  // a timed stall: these come through when it ends
      return;
    }
    if (stalled_ || disconnected_) return;
    const std::size_t seen = stats_.received + stats_.dropped + 1;
    if (opt_.faults.disconnect_after_bytes && seen > *opt_.faults.disconnect_after_bytes) {
      disconnected_ = true;
      fault("disconnect");
      return;
    }
    if (opt_.faults.stall_after_bytes && seen > *opt_.faults.stall_after_bytes) {
      begin_stall(now);
      if (opt_.faults.stall_s > 0) held_input_.append(bytes.substr(i));
      return;
    }
    if (opt_.faults.drop_probability > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < opt_.faults.drop_probability) {
      ++stats_.dropped;
      fault("drop");
      continue;
    }
    ++stats_.received;
    std::string pending;
    const bool handled = interp_->on_arrival(c, *this, pending);
    if (!handled) pending += c;
    for (char b : pending) {
      if (buffer_.size() >= capacity_) {
        ++stats_.overflows;
        interp_->on_overflow(*this);
      } else {
        buffer_ += b;
      }
    }
    stats_.max_fill = std::max(stats_.max_fill, buffer_.size());
    update_xonxoff();
  }
}

void SimDevice::step(SimClock::time_point now) {
  if (stalled_ && !stall_over(now)) return;
  if (disconnected_) return;
  static_assert(std::is_same_v<SimClock, std::chrono::steady_clock>);
  if (!motions_.empty()) {
    if (!motion_started_) {
      motion_started_ = true;
      motion_end_ = now + std::chrono::duration_cast<SimClock::duration>(std::chrono::duration<double>(motions_.front().seconds));
    }
    while (!motions_.empty() && !hold_ && motion_end_ <= now) {
      motions_.erase(motions_.begin());
      if (!motions_.empty())
        motion_end_ += std::chrono::duration_cast<SimClock::duration>(std::chrono::duration<double>(motions_.front().seconds));
      else
        motion_started_ = false;
    }
    if (hold_ && !motions_.empty()) motion_end_ = std::max(motion_end_, now);
  }
  while (!buffer_.empty() && !hold_ && interp_->can_take(*this)) {
    const std::size_t n = interp_->take(buffer_, *this);
    if (n == 0) break;
    buffer_.erase(0, n);
    ++stats_.commands;
    if (!motions_.empty() && !motion_started_) {
      motion_started_ = true;
      motion_end_ = now + std::chrono::duration_cast<SimClock::duration>(std::chrono::duration<double>(motions_.front().seconds));
    }
  }
  update_xonxoff();
}

// --- fault injection -------------------------------------------------------------------

std::string SimDevice::reply_through_faults(std::string_view bytes) {
  const SimFaults& f = opt_.faults;
  auto chance = [&](double p) { return p > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < p; };
  if (bytes.empty() || (f.lose_reply_probability <= 0 && f.corrupt_reply_probability <= 0)) return std::string(bytes);
  if (chance(f.lose_reply_probability)) {
    ++stats_.replies_lost;
    fault("lose_reply");
    return {};
  }
  std::string r(bytes);
  for (char& c : r) {
    if (c == '\x11' || c == '\x13' || !chance(f.corrupt_reply_probability)) continue;
    c = static_cast<char>(static_cast<unsigned char>(c) ^ (1u << std::uniform_int_distribution<int>(0, 7)(rng_)));
    if (c == '\x11' || c == '\x13') c = static_cast<char>(c ^ 0x40);  // never a flow-control byte
    ++stats_.replies_corrupted;
    fault("corrupt_reply");
    break;  // at most one per reply
  }
  return r;
}

void SimDevice::begin_stall(SimClock::time_point now) {
  stalled_ = true;
  stall_began_ = now;
  ++stats_.stalls;
  fault("stall");
  if (opt_.faults.stall_s > 0) {
    stall_until_ = now + std::chrono::duration_cast<SimClock::duration>(std::chrono::duration<double>(opt_.faults.stall_s));
    opt_.faults.stall_after_bytes.reset();  // once per device
  }
}

// A timed stall ends: the motion that was running continues where it froze.
bool SimDevice::stall_over(SimClock::time_point now) {
  if (opt_.faults.stall_s <= 0 || now < stall_until_) return false;
  stalled_ = false;
  if (motion_started_) motion_end_ += now - stall_began_;
  std::string held;
  held.swap(held_input_);
  receive(held, now);
  return true;
}

std::string SimDevice::take_output() {
  std::string s;
  s.swap(out_);
  return s;
}

void SimDevice::update_xonxoff() {
  if (profile_.buffer.fill != devices::FlowControl::XonXoff || opt_.faults.ignore_flow_control) return;
  if (!xoff_ && buffer_.size() >= profile_.buffer.xoff_at) {
    out_ += '\x13';
    xoff_ = true;
    ++stats_.xoffs_sent;
  } else if (xoff_ && buffer_.size() <= profile_.buffer.xon_at) {
    out_ += '\x11';
    xoff_ = false;
  }
}

void SimDevice::move_to(PointMm p, bool down) {
  const double dist = std::hypot(p.x - pos_.x, p.y - pos_.y);
  record(pos_, p, down);
  pos_ = p;
  down_ = down;
  const double seconds = dist / (speed_ * opt_.speed_factor);
  motions_.push_back({seconds});
}

void SimDevice::dwell(double seconds) { motions_.push_back({std::max(0.0, seconds) / opt_.speed_factor}); }

void SimDevice::record(PointMm from, PointMm to, bool down) {
  if (!down) {
    pen_polyline_open_ = false;
    tip_open_ = false;
    return;
  }
  if (!pen_polyline_open_) {
    rec_.cuts.push_back({from});
    rec_.tools.push_back(tool_);
    pen_polyline_open_ = true;
  }
  if (!(to == from)) rec_.cuts.back().push_back(to);
  // The trailing tip of a drag knife (GRBL machines carry the knife in a swivel holder):
  // the tip stays `off` behind the holder and moves only along the blade, so for a
  // straight holder move along e the angle phi between e and the blade (tip -> holder)
  // follows tan(phi/2) = tan(phi0/2) exp(-s/off) (a tractrix), solved exactly here.
  const devices::Tool* knife = profile_.find_tool("knife");
  if (profile_.protocol != "grbl") return;
  const double off = opt_.knife_offset_mm.value_or(knife ? knife->blade_offset_mm : 0.0);
  if (off <= 0) return;
  if (!tip_open_) {
    tip_ = {from.x - off * blade_.x, from.y - off * blade_.y};
    rec_.tip.push_back({tip_});
    tip_open_ = true;
  }
  const double len = std::hypot(to.x - from.x, to.y - from.y);
  if (len <= 1e-12) return;
  const PointMm e{(to.x - from.x) / len, (to.y - from.y) / len};
  const double phi0 = std::atan2(e.x * blade_.y - e.y * blade_.x, e.x * blade_.x + e.y * blade_.y);
  const double k = std::tan(phi0 / 2);
  const int steps = std::max(1, static_cast<int>(std::ceil(len / 0.02)));
  PointMm u = blade_;
  for (int i = 1; i <= steps; ++i) {
    const double s = len * i / steps;
    const double phi = std::abs(phi0) > M_PI - 1e-12 ? phi0 : 2 * std::atan(k * std::exp(-s / off));
    u = {e.x * std::cos(phi) - e.y * std::sin(phi), e.x * std::sin(phi) + e.y * std::cos(phi)};
    tip_ = {from.x + e.x * s - off * u.x, from.y + e.y * s - off * u.y};
    const PointMm last = rec_.tip.back().back();
    if (i == steps || std::hypot(tip_.x - last.x, tip_.y - last.y) >= 0.02) rec_.tip.back().push_back(tip_);
  }
  blade_ = u;
}

}  // namespace coverit::simulators
