#include "devices/protocol/hpgl.hpp"

#include <array>

#include "devices/protocol/numbers.hpp"

namespace coverit::devices::hpgl {
namespace {

struct OpName {
  Op op;
  const char* name;
};
constexpr std::array<OpName, 12> kNames = {{{Op::IN, "IN"}, {Op::SP, "SP"}, {Op::VS, "VS"}, {Op::FS, "FS"},
                                            {Op::PU, "PU"}, {Op::PD, "PD"}, {Op::PA, "PA"}, {Op::PR, "PR"},
                                            {Op::OS, "OS"}, {Op::OE, "OE"}, {Op::OA, "OA"}, {Op::OH, "OH"}}};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

}  // namespace

std::string_view mnemonic(Op op) {
  switch (op) {
    case Op::EscB: return "\x1b.B";
    case Op::EscO: return "\x1b.O";
    case Op::EscE: return "\x1b.E";
    default: break;
  }
  for (const auto& n : kNames)
    if (n.op == op) return n.name;
  return "";
}

std::string encode(const Command& c) {
  std::string out(mnemonic(c.op));
  if (c.op == Op::EscB || c.op == Op::EscO || c.op == Op::EscE) return out;
  for (std::size_t i = 0; i < c.args.size(); ++i) {
    if (i) out += ',';
    append_int(out, c.args[i]);
  }
  out += ';';
  return out;
}

std::string encode(const std::vector<Command>& cs) {
  std::string out;
  for (const Command& c : cs) out += encode(c);
  return out;
}

Command pen_up(DevicePoint p) { return Command{Op::PU, {p.x, p.y}}; }

Command pen_down(const std::vector<DevicePoint>& pts) {
  Command c{Op::PD, {}};
  c.args.reserve(pts.size() * 2);
  for (const DevicePoint& p : pts) {
    c.args.push_back(p.x);
    c.args.push_back(p.y);
  }
  return c;
}

std::vector<Event> ReplyDecoder::feed(std::string_view bytes) {
  std::vector<Event> out;
  for (char ch : bytes) {
    if (ch == kXon) {
      out.push_back({Event::Kind::Xon, {}});
    } else if (ch == kXoff) {
      out.push_back({Event::Kind::Xoff, {}});
    } else if (ch == '\r') {
      out.push_back({Event::Kind::Reply, line_});
      line_.clear();
    } else if (ch == '\n') {
      continue;
    } else {
      line_ += ch;
      if (line_.size() > 256) {
        out.push_back({Event::Kind::Reply, line_});
        line_.clear();
      }
    }
  }
  return out;
}

std::optional<long> parse_number(std::string_view reply) { return parse_long(reply); }

std::optional<Position> parse_position(std::string_view reply) {
  std::vector<long> v;
  std::size_t start = 0;
  while (start <= reply.size()) {
    const std::size_t comma = reply.find(',', start);
    const std::string_view part = reply.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    auto n = parse_long(part);
    if (!n) return std::nullopt;
    v.push_back(*n);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (v.size() == 3 && (v[2] == 0 || v[2] == 1)) return Position{v[0], v[1], static_cast<int>(v[2])};
  if (v.size() == 4) return Position{v[0], v[1], 0};
  return std::nullopt;
}

std::string error_text(long n) {
  switch (n) {
    case 0: return "no error";
    case 1: return "instruction not recognized";
    case 2: return "wrong number of parameters";
    case 3: return "out-of-range parameter";
    case 5: return "unknown character set";
    case 6: return "position overflow";
    case 7: return "buffer overflow (polygon or downloadable characters)";
    case 10: return "output instruction received while another output was pending";
    case 11: return "invalid byte after ESC.";
    case 12: return "invalid byte in a device-control instruction";
    case 13: return "device-control parameter out of range";
    case 14: return "too many device-control parameters";
    case 15: return "framing, parity or overrun error on the line";
    case 16: return "input buffer overflowed";
    case 17: return "no media loaded";
    default: return "device error " + std::to_string(n);
  }
}

Parsed parse_command(std::string_view buf) {
  Parsed r;
  std::size_t i = 0;
  while (i < buf.size() && (is_space(buf[i]) || buf[i] == ';')) ++i;
  if (i == buf.size()) {
    r.consumed = 0;
    return r;  // incomplete (nothing but separators: left for later)
  }
  if (buf[i] == '\x1b') {
    if (buf.size() - i < 3) return r;
    r.consumed = i + 3;
    if (buf[i + 1] != '.') {
      r.status = Parsed::Status::Error;
      r.error = 11;
      return r;
    }
    switch (buf[i + 2]) {
      case 'B': r.command.op = Op::EscB; break;
      case 'O': r.command.op = Op::EscO; break;
      case 'E': r.command.op = Op::EscE; break;
      default:
        r.status = Parsed::Status::Error;
        r.error = 12;
        return r;
    }
    r.status = Parsed::Status::Ok;
    return r;
  }
  const std::size_t end = buf.find(';', i);
  if (end == std::string_view::npos) {
    if (buf.size() - i > 4096) {  // garbage without a terminator: give up on it
      r.status = Parsed::Status::Error;
      r.error = 1;
      r.consumed = buf.size();
    }
    return r;
  }
  r.consumed = end + 1;
  const std::string_view text = buf.substr(i, end - i);
  if (text.size() < 2) {
    r.status = Parsed::Status::Error;
    r.error = 1;
    return r;
  }
  const std::string_view name = text.substr(0, 2);
  bool known = false;
  for (const auto& n : kNames)
    if (name == n.name) {
      r.command.op = n.op;
      known = true;
    }
  if (!known) {
    r.status = Parsed::Status::Error;
    r.error = 1;
    return r;
  }
  std::string_view rest = trim(text.substr(2));
  while (!rest.empty()) {
    std::size_t sep = rest.find_first_of(", ");
    const std::string_view tok = rest.substr(0, sep);
    auto v = parse_long(tok);
    if (!v) {
      r.status = Parsed::Status::Error;
      r.error = 3;
      return r;
    }
    r.command.args.push_back(*v);
    if (sep == std::string_view::npos) break;
    rest = trim(rest.substr(sep + 1));
    if (rest.empty()) {  // trailing comma
      r.status = Parsed::Status::Error;
      r.error = 2;
      return r;
    }
  }
  const std::size_t n = r.command.args.size();
  bool count_ok = true;
  switch (r.command.op) {
    case Op::IN: case Op::OS: case Op::OE: case Op::OA: case Op::OH: count_ok = n == 0; break;
    case Op::SP: case Op::VS: case Op::FS: count_ok = n <= 1; break;
    default: count_ok = n % 2 == 0; break;
  }
  if (!count_ok) {
    r.status = Parsed::Status::Error;
    r.error = 2;
    return r;
  }
  r.status = Parsed::Status::Ok;
  return r;
}

}  // namespace coverit::devices::hpgl
