#include "devices/protocol/gpgl.hpp"

#include "devices/protocol/numbers.hpp"

namespace coverit::devices::gpgl {
namespace {

struct Name {
  Op op;
  const char* text;
};
// Longest first so that "FX" is not read as "F".
constexpr Name kNames[] = {{Op::Force, "FX"}, {Op::BladeOffset, "FC"}, {Op::Orientation, "FN"}, {Op::Firmware, "FG"},
                           {Op::TB, "TB"},    {Op::Speed, "!"},        {Op::Move, "M"},         {Op::Draw, "D"},
                           {Op::Home, "H"},   {Op::Tool, "J"}};

const char* text_of(Op op) {
  for (const Name& n : kNames)
    if (n.op == op) return n.text;
  return "";
}

}  // namespace

std::string encode(const Command& c) {
  if (c.op == Op::Init) return std::string{kEsc, '\x04'};
  if (c.op == Op::Status) return std::string{kEsc, '\x05'};
  std::string out = text_of(c.op);
  for (std::size_t i = 0; i < c.args.size(); ++i) {
    if (i) out += ',';
    append_int(out, c.args[i]);
  }
  out += kEtx;
  return out;
}

std::string encode(const std::vector<Command>& cs) {
  std::string out;
  for (const Command& c : cs) out += encode(c);
  return out;
}

std::string to_string(Status s) {
  switch (s) {
    case Status::Ready: return "ready";
    case Status::Moving: return "moving";
    case Status::NoMedia: return "no media loaded";
    case Status::Paused: return "paused";
  }
  return "unknown";
}

std::vector<Event> ReplyDecoder::feed(std::string_view bytes) {
  std::vector<Event> out;
  for (char ch : bytes) {
    if (ch == kEtx || line_.size() >= 256) {
      Event e;
      const std::string_view t = trim(line_);
      if (t.size() == 1 && t[0] >= '0' && t[0] <= '3') {
        e.kind = Event::Kind::Status;
        e.status = static_cast<Status>(t[0] - '0');
      }
      e.text = std::string(t);
      out.push_back(std::move(e));
      line_.clear();
      if (ch == kEtx) continue;
    }
    line_ += ch;
  }
  return out;
}

Parsed parse_command(std::string_view buf) {
  Parsed r;
  std::size_t i = 0;
  while (i < buf.size() && (buf[i] == ' ' || buf[i] == '\r' || buf[i] == '\n' || buf[i] == kEtx)) ++i;
  if (i == buf.size()) return r;
  if (buf[i] == kEsc) {
    if (buf.size() - i < 2) return r;
    r.consumed = i + 2;
    if (buf[i + 1] == '\x04') r.command.op = Op::Init;
    else if (buf[i + 1] == '\x05') r.command.op = Op::Status;
    else {
      r.status = Parsed::Status::Error;
      r.error = "unknown escape";
      return r;
    }
    r.status = Parsed::Status::Ok;
    return r;
  }
  const std::size_t end = buf.find(kEtx, i);
  if (end == std::string_view::npos) {
    if (buf.size() - i > 4096) {
      r.status = Parsed::Status::Error;
      r.error = "no ETX";
      r.consumed = buf.size();
    }
    return r;
  }
  r.consumed = end + 1;
  const std::string_view text = buf.substr(i, end - i);
  const Name* found = nullptr;
  for (const Name& n : kNames)
    if (text.substr(0, std::string_view(n.text).size()) == n.text) {
      found = &n;
      break;
    }
  if (!found) {
    r.status = Parsed::Status::Error;
    r.error = "unknown command '" + std::string(text.substr(0, 8)) + "'";
    return r;
  }
  r.command.op = found->op;
  std::string_view rest = trim(text.substr(std::string_view(found->text).size()));
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    auto v = parse_long(rest.substr(0, comma));
    if (!v) {
      r.status = Parsed::Status::Error;
      r.error = "bad number in '" + std::string(text) + "'";
      return r;
    }
    r.command.args.push_back(*v);
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
    if (trim(rest).empty()) {
      r.status = Parsed::Status::Error;
      r.error = "trailing comma";
      return r;
    }
  }
  const std::size_t n = r.command.args.size();
  bool ok = true;
  switch (r.command.op) {
    case Op::Move: ok = n == 2; break;
    case Op::Draw: ok = n >= 2 && n % 2 == 0; break;
    case Op::Home: case Op::Firmware: ok = n == 0; break;
    case Op::Speed: case Op::Force: case Op::Tool: case Op::Orientation: ok = n == 1; break;
    default: break;
  }
  if (!ok) {
    r.status = Parsed::Status::Error;
    r.error = "wrong number of parameters in '" + std::string(text) + "'";
    return r;
  }
  r.status = Parsed::Status::Ok;
  return r;
}

}  // namespace coverit::devices::gpgl
