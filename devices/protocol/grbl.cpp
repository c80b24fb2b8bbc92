#include "devices/protocol/grbl.hpp"

#include <cctype>

#include "devices/protocol/numbers.hpp"

namespace coverit::devices::grbl {
namespace {

void word(std::string& out, char letter, const std::optional<double>& v) {
  if (!v) return;
  out += ' ';
  out += letter;
  append_fixed(out, *v, 3);
}

std::optional<int> int_after(std::string_view line, std::string_view prefix) {
  if (line.substr(0, prefix.size()) != prefix) return std::nullopt;
  auto v = parse_long(line.substr(prefix.size()));
  if (!v || *v < 0 || *v > 1000) return std::nullopt;
  return static_cast<int>(*v);
}

bool parse_triple(std::string_view s, double& a, double& b, double& c) {
  const std::size_t c1 = s.find(',');
  if (c1 == std::string_view::npos) return false;
  const std::size_t c2 = s.find(',', c1 + 1);
  auto x = parse_double(s.substr(0, c1));
  auto y = parse_double(s.substr(c1 + 1, c2 == std::string_view::npos ? std::string_view::npos : c2 - c1 - 1));
  std::optional<double> z = 0.0;
  if (c2 != std::string_view::npos) z = parse_double(s.substr(c2 + 1));
  if (!x || !y || !z) return false;
  a = *x;
  b = *y;
  c = *z;
  return true;
}

}  // namespace

std::string encode(const Line& l) {
  std::string out = l.code;
  word(out, 'X', l.x);
  word(out, 'Y', l.y);
  word(out, 'Z', l.z);
  word(out, 'F', l.f);
  word(out, 'S', l.s);
  word(out, 'P', l.p);
  out += '\n';
  return out;
}

std::vector<Event> ReplyDecoder::feed(std::string_view bytes) {
  std::vector<Event> out;
  for (char ch : bytes) {
    if (ch == '\r') continue;
    if (ch == '\n') {
      if (!line_.empty()) out.push_back(parse_reply(line_));
      line_.clear();
      continue;
    }
    line_ += ch;
    if (line_.size() > 512) {
      out.push_back(parse_reply(line_));
      line_.clear();
    }
  }
  return out;
}

Event parse_reply(std::string_view line) {
  Event e;
  e.text = std::string(line);
  if (line == "ok") {
    e.kind = Event::Kind::Ok;
  } else if (auto n = int_after(line, "error:")) {
    e.kind = Event::Kind::Error;
    e.code = *n;
  } else if (auto a = int_after(line, "ALARM:")) {
    e.kind = Event::Kind::Alarm;
    e.code = *a;
  } else if (line.size() >= 2 && line.front() == '<' && line.back() == '>') {
    std::string_view body = line.substr(1, line.size() - 2);
    std::size_t bar = body.find('|');
    e.status.state = std::string(body.substr(0, bar));
    const std::size_t colon = e.status.state.find(':');  // "Hold:0"
    if (colon != std::string::npos) e.status.state.resize(colon);
    if (e.status.state.empty()) return Event{Event::Kind::Malformed, 0, {}, std::string(line)};
    bool have_pos = false;
    while (bar != std::string_view::npos) {
      body = body.substr(bar + 1);
      bar = body.find('|');
      const std::string_view field = body.substr(0, bar);
      if (field.substr(0, 5) == "MPos:" || field.substr(0, 5) == "WPos:") {
        if (!parse_triple(field.substr(5), e.status.x, e.status.y, e.status.z)) return Event{Event::Kind::Malformed, 0, {}, std::string(line)};
        have_pos = true;
      } else if (field.substr(0, 3) == "Bf:") {
        const std::string_view v = field.substr(3);
        const std::size_t comma = v.find(',');
        auto blocks = parse_long(v.substr(0, comma));
        auto bytes = comma == std::string_view::npos ? std::nullopt : parse_long(v.substr(comma + 1));
        if (!blocks || !bytes) return Event{Event::Kind::Malformed, 0, {}, std::string(line)};
        e.status.planner_free = static_cast<int>(*blocks);
        e.status.rx_free = static_cast<int>(*bytes);
      }
    }
    if (!have_pos) return Event{Event::Kind::Malformed, 0, {}, std::string(line)};
    e.kind = Event::Kind::Status;
  } else if (line.substr(0, 5) == "Grbl ") {
    e.kind = Event::Kind::Welcome;
  } else if (line.front() == '[' && line.back() == ']') {
    e.kind = Event::Kind::Message;
  } else {
    e.kind = Event::Kind::Malformed;
  }
  return e;
}

std::string error_text(int code) {
  switch (code) {
    case 1: return "G-code words consist of a letter and a value; letter not found";
    case 2: return "numeric value format is not valid or missing an expected value";
    case 9: return "G-code locked out during alarm or jog state";
    case 11: return "max characters per line exceeded";
    case 15: return "jog target exceeds machine travel";
    case 20: return "unsupported or invalid g-code command";
    case 22: return "feed rate has not yet been set or is undefined";
    case 33: return "motion command target is invalid";
    default: return "error " + std::to_string(code);
  }
}

std::string alarm_text(int code) {
  switch (code) {
    case 1: return "hard limit triggered";
    case 2: return "motion target exceeds machine travel (soft limit)";
    case 3: return "reset while in motion; position lost";
    case 9: return "homing failed: could not find limit switch";
    default: return "alarm " + std::to_string(code);
  }
}

Parsed parse_line(std::string_view text) {
  Parsed r;
  // strip ';' and '(...)' comments and spaces
  std::string s;
  bool paren = false;
  for (char c : text) {
    if (paren) {
      if (c == ')') paren = false;
      continue;
    }
    if (c == '(') {
      paren = true;
      continue;
    }
    if (c == ';') break;
    if (c == ' ' || c == '\t' || c == '\r') continue;
    s += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  if (s.empty()) {
    r.ok = true;
    r.empty = true;
    return r;
  }
  std::size_t i = 0;
  while (i < s.size()) {
    const char letter = s[i++];
    if (letter < 'A' || letter > 'Z') {
      r.error = 1;
      return r;
    }
    std::size_t j = i;
    while (j < s.size() && (std::isdigit(static_cast<unsigned char>(s[j])) || s[j] == '.' || s[j] == '-' || s[j] == '+')) ++j;
    auto v = parse_double(std::string_view(s).substr(i, j - i));
    if (!v) {
      r.error = 2;
      return r;
    }
    i = j;
    auto set = [&](std::optional<double>& slot) {
      if (slot) return false;
      slot = *v;
      return true;
    };
    bool ok = true;
    switch (letter) {
      case 'G': case 'M': {
        if (!r.line.code.empty()) {  // one modal command per line in this subset
          r.error = 20;
          return r;
        }
        std::string code(1, letter);
        append_fixed(code, *v, 1);
        r.line.code = code;
        break;
      }
      case 'X': ok = set(r.line.x); break;
      case 'Y': ok = set(r.line.y); break;
      case 'Z': ok = set(r.line.z); break;
      case 'F': ok = set(r.line.f); break;
      case 'S': ok = set(r.line.s); break;
      case 'P': ok = set(r.line.p); break;
      default: r.error = 20; return r;
    }
    if (!ok) {
      r.error = 25;  // repeated word
      return r;
    }
  }
  r.ok = true;
  return r;
}

}  // namespace coverit::devices::grbl
