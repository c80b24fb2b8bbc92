#include "simulators/marlin_sim.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>

#include "devices/driver/gcode_program.hpp"
#include "devices/protocol/marlin.hpp"

namespace coverit::simulators {

namespace mp = devices::marlin;
using Tp = MarlinClock::time_point;
using std::chrono::duration;
using std::chrono::duration_cast;

namespace {

std::string fmt(double v, int digits = 2) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, digits);
  return std::string(buf, r.ptr);
}

Tp::duration secs(double s) { return duration_cast<Tp::duration>(duration<double>(std::max(0.0, s))); }

// Letter and number of a command ("G1 X2" -> 'G', 1); number -1 when none.
std::pair<char, int> code_of(std::string_view c) {
  if (c.empty()) return {0, -1};
  char l = c[0];
  if (l >= 'a' && l <= 'z') l = static_cast<char>(l - 32);
  int v = -1;
  const char* b = c.data() + 1;
  const char* e = c.data() + c.size();
  auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc()) v = -1;
  // "M862.3" and the like: a sub-code; keep the main number.
  (void)p;
  return {l, v};
}

}  // namespace

struct MarlinSim::Impl {
  MarlinSim& self;
  devices::PrinterProfile profile;
  MarlinSimOptions opt;
  std::mt19937_64 rng;
  bool advanced_ok, emergency_parser, ok_after_resend;
  double byte_s;  // seconds per byte on the wire (0: instant)
  Tp::duration half_latency;

  std::deque<std::pair<Tp, char>> wire_in, wire_out;
  Tp last_in{}, last_out{};
  bool in_line_corrupted = false, out_line_corrupted = false;
  std::string rx;
  std::string emergency_line;  // the line arriving, as the emergency parser sees it
  std::optional<Tp> booting_until;
  std::optional<Tp> stall_until;
  Tp stall_started{};
  long last_n = 0;

  struct Cmd {
    long n = -1;
    std::string text;
  };
  std::deque<Cmd> queue;
  bool running = false;  // the queue's head started and waits (dwell, heating, homing)
  Tp run_until{};
  Tp next_busy{}, next_temp_report{};
  bool faults_checked = false;  // for the head command

  struct Block {
    long n;
    double x, y, z, e;
    double seconds;
  };
  std::deque<Block> planner;
  Tp head_end{};
  Tp planner_blocked_since{};
  bool planner_blocked = false;

  double x = 0, y = 0, z = 0, e = 0;
  bool absolute = true, e_absolute = true;
  double feed = 1500;  // mm/min
  double nozzle = 21, nozzle_target = 0, bed = 21, bed_target = 0;
  Tp last_heat{};
  bool heat_started = false;
  double autoreport_s = 0;
  Tp next_autoreport{};

  Impl(MarlinSim& s, const devices::PrinterProfile& p, MarlinSimOptions o)
      : self(s), profile(p), opt(o), rng(o.faults.seed) {
    advanced_ok = opt.advanced_ok.value_or(p.firmware.advanced_ok);
    emergency_parser = opt.emergency_parser.value_or(p.firmware.emergency_parser);
    ok_after_resend = opt.ok_after_resend.value_or(p.firmware.ok_after_resend);
    byte_s = opt.baud > 0 ? 10.0 / opt.baud : 0;
    half_latency = secs(opt.latency_ms / 2000.0);
  }

  double scaled(double sim_seconds) const { return sim_seconds / std::max(1e-6, opt.speed_factor); }

  std::string firmware_name() const {
    if (profile.vendor.find("Prusa") != std::string::npos) return "Prusa-Firmware 3.13.3 based on Marlin";
    if (profile.firmware.flavour == "marlin2") return "Marlin 2.1.2.1";
    return "Marlin 1.1.6";
  }

  void fault(std::string_view kind) const {
    if (opt.faults.on_fault) opt.faults.on_fault(kind);
  }
  bool chance(double p) { return p > 0 && std::uniform_real_distribution<double>(0, 1)(rng) < p; }
  char corrupt(char c) {
    const int delta = std::uniform_int_distribution<int>(1, 255)(rng);
    return static_cast<char>((static_cast<unsigned char>(c) + delta) & 0xff);
  }

  void reply(std::string_view text, Tp now) {
    for (char c : text) {
      Tp due = std::max(now + half_latency, last_out) + secs(byte_s);
      last_out = due;
      char b = c;
      if (!out_line_corrupted && chance(opt.faults.corrupt_to_host)) {
        b = corrupt(c);
        out_line_corrupted = true;
        ++self.stats_.corrupted_out;
        fault("corrupt_to_host");
      }
      if (c == '\n') out_line_corrupted = false;
      wire_out.emplace_back(due, b);
    }
  }
  void line(std::string_view text, Tp now) {
    reply(text, now);
    reply("\n", now);
  }

  void reset(Tp now) {
    ++self.stats_.resets;
    rx.clear();
    emergency_line.clear();
    queue.clear();
    planner.clear();
    running = false;
    planner_blocked = false;
    faults_checked = false;
    last_n = 0;
    x = y = z = e = 0;
    absolute = e_absolute = true;
    feed = 1500;
    nozzle_target = bed_target = 0;
    autoreport_s = 0;
    self.killed_ = false;
    booting_until = now + secs(std::max(0.02, scaled(profile.serial.boot_s)));
  }

  void banner(Tp now) {
    line("start", now);
    line("echo:" + firmware_name(), now);
    line("echo: Last Updated: 2023-01-01 | Author: (coverit-sim)", now);
    line("echo:Free Memory: 2817  PlannerBufferBytes: 1168", now);
  }

  void kill(Tp now) {
    line(std::string("Error:") + std::string(mp::kErrKilled), now);
    queue.clear();
    planner.clear();
    running = false;
    nozzle_target = bed_target = 0;
    self.killed_ = true;
  }

  std::string temps() const {
    return "T:" + fmt(nozzle) + " /" + fmt(nozzle_target) + " B:" + fmt(bed) + " /" + fmt(bed_target) + " @:0 B@:0";
  }

  void ok(const Cmd& c, Tp now) {
    if (c.n >= 0) {
      auto it = opt.faults.lose_ok_for.find(c.n);
      if (it != opt.faults.lose_ok_for.end()) {
        opt.faults.lose_ok_for.erase(it);
        ++self.stats_.oks_lost;
        fault("lose_ok");
        return;
      }
    }
    std::string s = "ok";
    if (advanced_ok) {
      if (c.n >= 0) s += " N" + std::to_string(c.n);
      s += " P" + std::to_string(std::max(0, profile.firmware.planner_blocks - static_cast<int>(planner.size())));
      s += " B" + std::to_string(std::max(0, profile.firmware.command_buffer - static_cast<int>(queue.size())));
    }
    line(s, now);
  }

  // `garbled`: the first byte of the "Error:" and "Resend:" lines changes on the wire.
  void line_error(std::string_view msg, Tp now, bool garbled = false) {
    ++self.stats_.line_errors;
    const std::string_view lead = garbled ? "\x7f" : "";
    line(std::string(lead) + (garbled ? "rror:" : "Error:") + std::string(msg) + std::to_string(last_n), now);
    rx.clear();  // Marlin drains the RX ring
    emergency_line.clear();
    line(std::string(lead) + (garbled ? "esend: " : "Resend: ") + std::to_string(last_n + 1), now);
    if (ok_after_resend) line("ok", now);
  }

  // An emergency command at the start of a line (after an optional N<digits>).
  static std::string emergency_word(std::string_view l) {
    std::size_t i = 0;
    while (i < l.size() && l[i] == ' ') ++i;
    if (i < l.size() && l[i] == 'N') {
      ++i;
      while (i < l.size() && (std::isdigit(static_cast<unsigned char>(l[i])) || l[i] == '-')) ++i;
      while (i < l.size() && l[i] == ' ') ++i;
    }
    std::string w;
    while (i < l.size() && l[i] != ' ' && l[i] != '*' && l[i] != ';') w += l[i++];
    return w;
  }

  void deliver_input(Tp now) {
    while (!wire_in.empty() && wire_in.front().first <= now) {
      const char c = wire_in.front().second;
      wire_in.pop_front();
      if (booting_until || self.disconnected_) continue;  // the bootloader drops what comes
      if (rx.size() >= static_cast<std::size_t>(profile.firmware.rx_buffer_bytes)) {
        ++self.stats_.overflows;
        continue;
      }
      rx += c;
      ++self.stats_.received;
      self.stats_.max_rx_fill = std::max(self.stats_.max_rx_fill, rx.size());
      if (emergency_parser && !self.killed_) {
        if (c == '\n' || c == '\r') {
          const std::string w = emergency_word(emergency_line);
          emergency_line.clear();
          if (w == "M112") kill(now);
        } else if (emergency_line.size() < 96) {
          emergency_line += c;
        }
      }
    }
  }

  // Marlin's get_serial_commands: complete lines from the RX ring into the queue.
  void parse_lines(Tp now) {
    while (queue.size() < static_cast<std::size_t>(profile.firmware.command_buffer)) {
      std::size_t eol = rx.find_first_of("\r\n");
      if (eol == std::string::npos) {
        if (rx.size() >= static_cast<std::size_t>(profile.firmware.rx_buffer_bytes)) {
          rx.clear();  // a line longer than the ring: Marlin skips it (MAX_CMD_SIZE overflow)
        }
        return;
      }
      std::string l = rx.substr(0, eol);
      rx.erase(0, eol + 1);
      if (const auto sc = l.find(';'); sc != std::string::npos) l.erase(sc);
      std::size_t b = l.find_first_not_of(' ');
      if (b == std::string::npos) continue;
      l.erase(0, b);
      while (!l.empty() && l.back() == ' ') l.pop_back();
      if (l.empty()) continue;
      Cmd cmd;
      if (l[0] == 'N') {
        const bool m110 = l.find("M110") != std::string::npos;
        std::size_t npos = 0;
        if (m110) {
          const auto n2 = l.find('N', 4);
          if (n2 != std::string::npos) npos = n2;
        }
        const long n = std::strtol(l.c_str() + npos + 1, nullptr, 10);
        if (n != last_n + 1 && !m110) {
          line_error(mp::kErrLineNo, now);
          return;
        }
        if (!m110 && opt.faults.garble_with_reply.erase(n)) {
          fault("garble_with_reply");
          line_error(mp::kErrChecksum, now, true);
          return;
        }
        const auto star = l.rfind('*');
        if (star == std::string::npos) {
          line_error(mp::kErrNoChecksum, now);
          return;
        }
        const long want = std::strtol(l.c_str() + star + 1, nullptr, 10);
        if (want != mp::checksum(std::string_view(l).substr(0, star))) {
          line_error(mp::kErrChecksum, now);
          return;
        }
        last_n = n;
        std::size_t i = 1;
        while (i < star && (std::isdigit(static_cast<unsigned char>(l[i])) || l[i] == '-')) ++i;
        while (i < star && l[i] == ' ') ++i;
        cmd.n = std::strtol(l.c_str() + 1, nullptr, 10);
        cmd.text = l.substr(i, star - i);
        while (!cmd.text.empty() && cmd.text.back() == ' ') cmd.text.pop_back();
      } else {
        if (const auto star = l.find('*'); star != std::string::npos) l.erase(star);
        cmd.text = l;
      }
      if (!emergency_parser) {
        const auto [L, num] = code_of(cmd.text);
        if (L == 'M' && num == 112) {
          kill(now);
          return;
        }
      }
      if (cmd.text.empty()) continue;
      queue.push_back(std::move(cmd));
      self.stats_.max_queue = std::max(self.stats_.max_queue, queue.size());
    }
  }

  void drain_planner(Tp now) {
    while (!planner.empty() && head_end <= now) {
      const Block& b = planner.front();
      self.moves_.push_back({b.n, b.x, b.y, b.z, b.e});
      planner.pop_front();
      if (!planner.empty()) head_end += secs(scaled(planner.front().seconds));
    }
  }

  void heat(Tp now) {
    if (!heat_started) {
      last_heat = now;
      heat_started = true;
      return;
    }
    const double dt = duration<double>(now - last_heat).count() * opt.speed_factor;
    last_heat = now;
    auto ramp = [&](double& cur, double target) {
      const double goal = std::max(21.0, target);
      const double step = opt.heat_c_per_s * dt;
      if (cur < goal) cur = std::min(goal, cur + step);
      else cur = std::max(goal, cur - step);
    };
    ramp(nozzle, nozzle_target);
    ramp(bed, bed_target);
  }

  bool planner_empty() const { return planner.empty(); }

  void start_wait(Tp now, double sim_seconds) {
    running = true;
    run_until = now + secs(scaled(sim_seconds));
    next_busy = now + secs(scaled(profile.firmware.keepalive_s));
    next_temp_report = now + secs(scaled(1));
  }

  // Runs the queue's head; true when it finished (its ok is then sent).
  bool run(Cmd& c, Tp now) {
    const std::string& t = c.text;
    const auto [L, num] = code_of(t);
    double v = 0;
    if (L == 'G' && (num == 0 || num == 1)) {
      if (planner.size() >= static_cast<std::size_t>(profile.firmware.planner_blocks)) return false;
      double nx = x, ny = y, nz = z, ne = e;
      auto axis = [&](char a, double cur, double& out) {
        if (devices::gcode_word(t, a, &v)) out = absolute ? v : cur + v;
      };
      axis('X', x, nx);
      axis('Y', y, ny);
      axis('Z', z, nz);
      if (devices::gcode_word(t, 'E', &v)) ne = (absolute && e_absolute) ? v : e + v;
      if (devices::gcode_word(t, 'F', &v) && v > 0) feed = v;
      const double dist = std::sqrt((nx - x) * (nx - x) + (ny - y) * (ny - y) + (nz - z) * (nz - z));
      const double len = dist > 0 ? dist : std::abs(ne - e);
      const double mm_s = std::min(feed / 60.0, profile.max_feed_mm_s);
      const double seconds = mm_s > 0 ? len / mm_s : 0;
      if (planner.empty()) head_end = now + secs(scaled(seconds));
      planner.push_back({c.n, nx, ny, nz, ne, seconds});
      self.stats_.max_planner = std::max(self.stats_.max_planner, planner.size());
      x = nx, y = ny, z = nz, e = ne;
      return true;
    }
    if (L == 'G' && num == 4) {
      if (!running) {
        if (!planner_empty()) return false;
        double s = 0;
        if (devices::gcode_word(t, 'P', &v)) s = v / 1000;
        if (devices::gcode_word(t, 'S', &v)) s = v;
        start_wait(now, s);
      }
      return now >= run_until;
    }
    if (L == 'G' && (num == 28 || num == 29 || num == 80)) {
      if (!running) {
        if (!planner_empty()) return false;
        start_wait(now, num == 28 ? 3 : 8);
      }
      if (now < run_until) return false;
      if (num == 28) {
        const bool ax = devices::gcode_word(t, 'X', nullptr), ay = devices::gcode_word(t, 'Y', nullptr),
                   az = devices::gcode_word(t, 'Z', nullptr);
        const bool all = !ax && !ay && !az;
        if (all || ax) x = 0;
        if (all || ay) y = 0;
        if (all || az) z = 0;
        self.moves_.push_back({c.n, x, y, z, e});
      }
      return true;
    }
    if (L == 'G' && num == 90) absolute = e_absolute = true;
    else if (L == 'G' && num == 91) absolute = e_absolute = false;
    else if (L == 'M' && num == 82) e_absolute = true;
    else if (L == 'M' && num == 83) e_absolute = false;
    else if (L == 'G' && num == 92) {
      const bool any = devices::gcode_word(t, 'X', nullptr) || devices::gcode_word(t, 'Y', nullptr) ||
                       devices::gcode_word(t, 'Z', nullptr) || devices::gcode_word(t, 'E', nullptr);
      if (!any) x = y = z = e = 0;
      if (devices::gcode_word(t, 'X', &v)) x = v;
      if (devices::gcode_word(t, 'Y', &v)) y = v;
      if (devices::gcode_word(t, 'Z', &v)) z = v;
      if (devices::gcode_word(t, 'E', &v)) e = v;
    } else if (L == 'G' && num == 21) {
    } else if (L == 'M' && (num == 104 || num == 140)) {
      if (devices::gcode_word(t, 'S', &v)) (num == 104 ? nozzle_target : bed_target) = v;
    } else if (L == 'M' && (num == 109 || num == 190)) {
      if (!running) {
        double target = num == 109 ? nozzle_target : bed_target;
        if (devices::gcode_word(t, 'S', &v) || devices::gcode_word(t, 'R', &v)) target = v;
        (num == 109 ? nozzle_target : bed_target) = target;
        start_wait(now, 0);
      }
      const double cur = num == 109 ? nozzle : bed, target = num == 109 ? nozzle_target : bed_target;
      if (std::abs(cur - std::max(21.0, target)) > 1) {
        if (now >= next_temp_report) {
          line(" " + temps() + " W:?", now);
          next_temp_report = now + secs(scaled(1));
        }
        return false;
      }
    } else if (L == 'M' && num == 105) {
      line("ok " + temps(), now);
      c.n = -2;  // "ok" already sent
    } else if (L == 'M' && num == 155) {
      autoreport_s = devices::gcode_word(t, 'S', &v) ? v : 0;
      next_autoreport = now + secs(scaled(autoreport_s));
    } else if (L == 'M' && (num == 106 || num == 107)) {
    } else if (L == 'M' && num == 110) {
      double n = 0;
      if (devices::gcode_word(t, 'N', &n)) last_n = static_cast<long>(n);
    } else if (L == 'M' && num == 114) {
      line("X:" + fmt(x) + " Y:" + fmt(y) + " Z:" + fmt(z) + " E:" + fmt(e) + " Count X:0 Y:0 Z:0", now);
    } else if (L == 'M' && num == 115) {
      line("FIRMWARE_NAME:" + firmware_name() + " SOURCE_CODE_URL:github.com/MarlinFirmware/Marlin PROTOCOL_VERSION:1.0 MACHINE_TYPE:" +
               profile.model + " EXTRUDER_COUNT:1 UUID:cede2a2f-41a2-4748-9b12-c55c62f367ff",
           now);
      for (const char* cap : {"SERIAL_XON_XOFF", "EEPROM", "AUTOREPORT_TEMP", "EMERGENCY_PARSER", "PROMPT_SUPPORT"}) {
        bool on = std::find(profile.firmware.capabilities.begin(), profile.firmware.capabilities.end(), cap) !=
                  profile.firmware.capabilities.end();
        if (std::string_view(cap) == "EMERGENCY_PARSER") on = emergency_parser;
        line(std::string("Cap:") + cap + (on ? ":1" : ":0"), now);
      }
    } else if (L == 'M' && num == 400) {
      if (!planner_empty()) return false;
    } else if (L == 'M' && (num == 84 || num == 18 || num == 117 || num == 73 || num == 108 || num == 201 || num == 203 ||
                            num == 204 || num == 205 || num == 220 || num == 221 || num == 900 || num == 862 || num == 999 ||
                            num == 17 || num == 302 || num == 907)) {
    } else {
      line("echo:" + std::string(mp::kUnknownCommand) + t + "\"", now);
    }
    return true;
  }

  void keepalive(Tp now) {
    const bool busy = running || planner_blocked;
    if (!busy) return;
    if (now >= next_busy) {
      line("echo:" + std::string(mp::kBusyProcessing), now);
      next_busy = now + secs(scaled(profile.firmware.keepalive_s));
    }
  }

  void execute(Tp now) {
    while (!queue.empty() && !self.killed_ && !self.disconnected_ && !booting_until && !stall_until) {
      Cmd& c = queue.front();
      if (!faults_checked) {
        faults_checked = true;
        auto& f = opt.faults;
        if (c.n >= 0 && f.stall_at_line && *f.stall_at_line == c.n) {
          f.stall_at_line.reset();
          stall_until = now + secs(f.stall_s);
          stall_started = now;
          fault("stall");
          return;
        }
        if (c.n >= 0 && f.disconnect_at_line && *f.disconnect_at_line == c.n) {
          f.disconnect_at_line.reset();
          self.disconnected_ = true;
          fault("disconnect");
          return;
        }
        if (c.n >= 0 && f.reset_at_line && *f.reset_at_line == c.n) {
          f.reset_at_line.reset();
          fault("reset");
          reset(now);
          return;
        }
      }
      const bool was_running = running;
      const bool done = run(c, now);
      if (!done) {
        const auto [L, num] = code_of(c.text);
        if (L == 'G' && (num == 0 || num == 1) && !planner_blocked) {
          planner_blocked = true;
          next_busy = now + secs(scaled(profile.firmware.keepalive_s));
        }
        if (!was_running && running) next_busy = now + secs(scaled(profile.firmware.keepalive_s));
        return;
      }
      planner_blocked = false;
      running = false;
      faults_checked = false;
      ++self.stats_.commands;
      if (c.n >= 0) self.executed_lines_.push_back(c.n);
      if (c.n != -2) ok(c, now);
      queue.pop_front();
    }
  }

  void step(Tp now) {
    deliver_input(now);
    if (self.disconnected_) return;
    heat(now);
    if (booting_until && now >= *booting_until) {
      booting_until.reset();
      banner(now);
    }
    if (self.killed_ || booting_until) return;
    if (stall_until) {
      if (now < *stall_until) return;
      if (!planner.empty()) head_end += now - stall_started;
      if (running) run_until += now - stall_started;
      stall_until.reset();
    }
    drain_planner(now);
    parse_lines(now);
    execute(now);
    if (self.killed_) return;
    drain_planner(now);
    keepalive(now);
    if (autoreport_s > 0 && now >= next_autoreport) {
      line(" " + temps(), now);
      next_autoreport = now + secs(scaled(autoreport_s));
    }
  }
};

MarlinSim::MarlinSim(const devices::PrinterProfile& profile, MarlinSimOptions options)
    : impl_(std::make_unique<Impl>(*this, profile, options)) {}
MarlinSim::~MarlinSim() = default;

void MarlinSim::connect(Tp now) {
  if (impl_->opt.dtr_reset || impl_->self.stats_.resets == 0) impl_->reset(now);
}

void MarlinSim::receive(std::string_view bytes, Tp now) {
  Impl& m = *impl_;
  for (char c : bytes) {
    Tp due = std::max(now + m.half_latency, m.last_in) + secs(m.byte_s);
    m.last_in = due;
    char b = c;
    if (!m.in_line_corrupted && m.chance(m.opt.faults.corrupt_to_printer)) {
      b = m.corrupt(c);
      m.in_line_corrupted = true;
      ++stats_.corrupted_in;
      m.fault("corrupt_to_printer");
    }
    if (c == '\n') m.in_line_corrupted = false;
    m.wire_in.emplace_back(due, b);
  }
}

void MarlinSim::step(Tp now) { impl_->step(now); }

std::string MarlinSim::take_output(Tp now) {
  std::string out;
  auto& w = impl_->wire_out;
  while (!w.empty() && w.front().first <= now) {
    out += w.front().second;
    w.pop_front();
  }
  return out;
}

Tp MarlinSim::next_event(Tp now, std::chrono::microseconds cap) const {
  const Impl& m = *impl_;
  Tp t = now + cap;
  if (!m.wire_in.empty()) t = std::min(t, m.wire_in.front().first);
  if (!m.wire_out.empty()) t = std::min(t, m.wire_out.front().first);
  if (!m.planner.empty()) t = std::min(t, m.head_end);
  if (m.running) t = std::min(t, m.run_until);
  if (m.booting_until) t = std::min(t, *m.booting_until);
  return std::max(t, now);
}

bool MarlinSim::idle() const {
  const Impl& m = *impl_;
  return m.queue.empty() && m.planner.empty() && m.wire_in.empty() && m.rx.empty();
}
double MarlinSim::nozzle_c() const { return impl_->nozzle; }
double MarlinSim::bed_c() const { return impl_->bed; }
const devices::PrinterProfile& MarlinSim::profile() const { return impl_->profile; }

}  // namespace coverit::simulators
