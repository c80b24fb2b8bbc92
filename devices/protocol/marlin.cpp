#include "devices/protocol/marlin.hpp"

#include <charconv>
#include <cctype>

namespace coverit::devices::marlin {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

std::optional<long> parse_long(std::string_view s) {
  s = trim(s);
  long v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p == s.data()) return std::nullopt;
  return v;
}

std::optional<double> parse_double(std::string_view s, std::size_t* used) {
  double v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p == s.data()) return std::nullopt;
  *used = static_cast<std::size_t>(p - s.data());
  return v;
}

// "T:210.0 /210.0 B:60.0 /60.0 T0:210 /210 @:0 B@:0 W:?" -> sensors with values.
// Returns false when the text holds no temperature at all.
bool parse_temperatures(std::string_view s, std::vector<Temperature>& out) {
  std::size_t i = 0;
  while (i < s.size()) {
    const std::size_t colon = s.find(':', i);
    if (colon == std::string_view::npos) break;
    std::size_t b = colon;
    while (b > i && (std::isalnum(static_cast<unsigned char>(s[b - 1])) || s[b - 1] == '@')) --b;
    const std::string_view name = s.substr(b, colon - b);
    std::size_t used = 0;
    auto cur = parse_double(s.substr(colon + 1), &used);
    std::size_t next = colon + 1 + used;
    const bool sensor = !name.empty() && (name[0] == 'T' || name[0] == 'B' || name[0] == 'C' || name[0] == 'P') &&
                        name.find('@') == std::string_view::npos;
    if (cur && sensor) {
      Temperature t;
      t.sensor = std::string(name);
      t.current = *cur;
      std::size_t k = next;
      while (k < s.size() && s[k] == ' ') ++k;
      if (k < s.size() && s[k] == '/') {
        std::size_t u2 = 0;
        if (auto tgt = parse_double(s.substr(k + 1), &u2)) {
          t.target = *tgt;
          next = k + 1 + u2;
        }
      }
      out.push_back(t);
    }
    i = std::max(next, colon + 1);
  }
  return !out.empty();
}

}  // namespace

std::uint8_t checksum(std::string_view s) {
  std::uint8_t c = 0;
  for (char ch : s) c = static_cast<std::uint8_t>(c ^ static_cast<std::uint8_t>(ch));
  return c;
}

std::string numbered_line(long n, std::string_view command) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, n);
  std::string body = "N";
  body.append(buf, r.ptr);
  body += ' ';
  body += command;
  const std::uint8_t c = checksum(body);
  r = std::to_chars(buf, buf + sizeof buf, static_cast<unsigned>(c));
  body += '*';
  body.append(buf, r.ptr);
  body += '\n';
  return body;
}

std::string strip_comment(std::string_view line) {
  std::string out;
  bool paren = false;
  for (char c : line) {
    if (paren) {
      if (c == ')') paren = false;
      continue;
    }
    if (c == ';' || c == '\n') break;
    if (c == '(') {
      paren = true;
      continue;
    }
    out += c;
  }
  return std::string(trim(out));
}

std::string firmware_field(std::string_view line, std::string_view key) {
  const std::string k = std::string(key) + ":";
  const auto at = line.find(k);
  if (at == std::string_view::npos) return {};
  std::string_view rest = line.substr(at + k.size());
  // The value runs to the next " UPPER_CASE:" field.
  for (std::size_t i = 0; i < rest.size(); ++i) {
    if (rest[i] != ' ') continue;
    std::size_t j = i + 1;
    while (j < rest.size() && (std::isupper(static_cast<unsigned char>(rest[j])) || rest[j] == '_')) ++j;
    if (j > i + 1 && j < rest.size() && rest[j] == ':') return std::string(trim(rest.substr(0, i)));
  }
  return std::string(trim(rest));
}

std::vector<Reply> parse_reply(std::string_view raw) {
  std::vector<Reply> out;
  std::string_view s = trim(raw);
  if (s.empty()) return out;
  Reply r;
  auto ok_with_fields = [&](std::string_view rest) {
    Reply ok;
    ok.kind = ReplyKind::Ok;
    rest = trim(rest);
    Reply temps;
    temps.kind = ReplyKind::Temperatures;
    if (rest.find(':') != std::string_view::npos) {
      if (parse_temperatures(rest, temps.temperatures)) {
        out.push_back(ok);
        out.push_back(temps);
        return;
      }
    }
    // ADVANCED_OK: "N12 P15 B3"
    std::size_t i = 0;
    while (i < rest.size()) {
      while (i < rest.size() && rest[i] == ' ') ++i;
      if (i >= rest.size()) break;
      const char key = rest[i];
      std::size_t j = i + 1;
      while (j < rest.size() && rest[j] != ' ') ++j;
      auto v = parse_long(rest.substr(i + 1, j - i - 1));
      if (v) {
        if (key == 'N') ok.line = *v;
        else if (key == 'P') ok.planner_free = static_cast<int>(*v);
        else if (key == 'B') ok.buffer_free = static_cast<int>(*v);
      }
      i = j;
    }
    out.push_back(ok);
  };
  if (s == "ok" || starts_with(s, "ok ") || starts_with(s, "ok\t")) {
    ok_with_fields(s.substr(2));
    return out;
  }
  if (starts_with(s, "Resend:") || starts_with(s, "rs ") || starts_with(s, "rs:")) {
    r.kind = ReplyKind::Resend;
    std::string_view num = s.substr(s[0] == 'R' ? 7 : 3);
    num = trim(num);
    if (!num.empty() && num[0] == 'N') num.remove_prefix(1);
    r.line = parse_long(num);
    if (!r.line) r.kind = ReplyKind::Other, r.text = std::string(s);
    out.push_back(r);
    return out;
  }
  if (starts_with(s, "echo:busy:") || starts_with(s, "busy:")) {
    r.kind = ReplyKind::Busy;
    r.text = std::string(trim(s.substr(s.find(':', s[0] == 'e' ? 5 : 0) + 1)));
    out.push_back(r);
    return out;
  }
  if (s == "wait") {
    r.kind = ReplyKind::Wait;
    out.push_back(r);
    return out;
  }
  if (s == "start") {
    r.kind = ReplyKind::Start;
    out.push_back(r);
    return out;
  }
  if (starts_with(s, "echo:")) {
    r.kind = ReplyKind::Echo;
    r.text = std::string(s.substr(5));
    out.push_back(r);
    return out;
  }
  if (starts_with(s, "Error:") || starts_with(s, "!!")) {
    r.kind = ReplyKind::Error;
    r.text = std::string(s.substr(s[0] == 'E' ? 6 : 2));
    if (const auto at = s.find("Last Line:"); at != std::string_view::npos) r.line = parse_long(s.substr(at + 10));
    out.push_back(r);
    return out;
  }
  if (starts_with(s, "FIRMWARE_NAME:")) {
    r.kind = ReplyKind::Firmware;
    r.text = firmware_field(s, "FIRMWARE_NAME");
    out.push_back(r);
    return out;
  }
  if (starts_with(s, "Cap:")) {
    const std::string_view rest = s.substr(4);
    const auto c = rest.rfind(':');
    r.kind = ReplyKind::Capability;
    r.text = std::string(rest.substr(0, c));
    r.enabled = c != std::string_view::npos && trim(rest.substr(c + 1)) == "1";
    out.push_back(r);
    return out;
  }
  // A temperature report, maybe with an "ok" glued to its end ("... W:?ok", "... B@:0 ok").
  bool glued_ok = false;
  std::string_view body = s;
  if (body.size() > 2 && body.substr(body.size() - 2) == "ok") {
    glued_ok = true;
    body.remove_suffix(2);
  }
  if (starts_with(body, "T:") || starts_with(body, "T0:") || starts_with(body, "B:")) {
    Reply t;
    t.kind = ReplyKind::Temperatures;
    if (parse_temperatures(body, t.temperatures)) {
      out.push_back(t);
      if (glued_ok) out.push_back(Reply{ReplyKind::Ok, {}, {}, {}, {}, false, {}});
      return out;
    }
  }
  r.kind = ReplyKind::Other;
  r.text = std::string(s);
  out.push_back(r);
  return out;
}

std::vector<Reply> ReplyDecoder::feed(std::string_view bytes) {
  std::vector<Reply> out;
  for (char c : bytes) {
    if (c == '\n') {
      auto msgs = parse_reply(partial_);
      for (auto& m : msgs) out.push_back(std::move(m));
      partial_.clear();
    } else if (partial_.size() < 4096) {
      partial_ += c;
    }
  }
  return out;
}

}  // namespace coverit::devices::marlin
