#include "devices/plan/svg_input.hpp"

#include <tinyxml2.h>

#include <cctype>
#include <fstream>
#include <sstream>

#include "core/common/error.hpp"
#include "devices/protocol/numbers.hpp"

namespace coverit::devices {
namespace {

struct Tokens {
  std::string_view s;
  std::size_t i = 0;
  void skip() {
    while (i < s.size() && (std::isspace(static_cast<unsigned char>(s[i])) || s[i] == ',')) ++i;
  }
  bool at_command() {
    skip();
    return i < s.size() && std::isalpha(static_cast<unsigned char>(s[i])) && s[i] != 'e' && s[i] != 'E';
  }
  bool done() {
    skip();
    return i >= s.size();
  }
  std::optional<double> number() {
    skip();
    std::size_t j = i;
    if (j < s.size() && (s[j] == '-' || s[j] == '+')) ++j;
    bool dot = false;
    while (j < s.size() && (std::isdigit(static_cast<unsigned char>(s[j])) || (s[j] == '.' && !dot))) {
      if (s[j] == '.') dot = true;
      ++j;
    }
    if (j < s.size() && (s[j] == 'e' || s[j] == 'E')) {
      ++j;
      if (j < s.size() && (s[j] == '-' || s[j] == '+')) ++j;
      while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
    }
    auto v = parse_double(s.substr(i, j - i));
    if (v) i = j;
    return v;
  }
};

void parse_points(const char* pts, bool close, double k, std::vector<PolylineMm>& out, const std::string& file, int line) {
  Tokens t{pts ? pts : ""};
  PolylineMm p;
  while (!t.done()) {
    auto x = t.number();
    auto y = t.number();
    if (!x || !y) throw UserError(file, static_cast<std::size_t>(line), "bad number in points=\"...\"");
    p.push_back({*x * k, *y * k});
  }
  if (close && p.size() > 1 && !(p.front() == p.back())) p.push_back(p.front());
  if (p.size() > 1) out.push_back(std::move(p));
}

void parse_path(const char* d, double k, std::vector<PolylineMm>& out, const std::string& file, int line) {
  Tokens t{d ? d : ""};
  PolylineMm cur;
  PointMm pos{}, start{};
  char cmd = 0;
  auto flush = [&] {
    if (cur.size() > 1) out.push_back(cur);
    cur.clear();
  };
  auto fail = [&](const std::string& m) { throw UserError(file, static_cast<std::size_t>(line), "<path d>: " + m); };
  while (!t.done()) {
    if (t.at_command()) cmd = t.s[t.i++];
    else if (cmd == 0) fail("must start with M");
    const bool rel = std::islower(static_cast<unsigned char>(cmd));
    switch (std::toupper(static_cast<unsigned char>(cmd))) {
      case 'M': case 'L': {
        auto x = t.number();
        auto y = t.number();
        if (!x || !y) fail(std::string("bad number after ") + cmd);
        PointMm q = rel ? PointMm{pos.x + *x, pos.y + *y} : PointMm{*x, *y};
        if (std::toupper(static_cast<unsigned char>(cmd)) == 'M') {
          flush();
          start = q;
          cur.push_back(q);
          cmd = rel ? 'l' : 'L';  // further pairs are line-tos
        } else {
          if (cur.empty()) cur.push_back(pos);
          cur.push_back(q);
        }
        pos = q;
        break;
      }
      case 'H': case 'V': {
        auto v = t.number();
        if (!v) fail(std::string("bad number after ") + cmd);
        PointMm q = pos;
        if (std::toupper(static_cast<unsigned char>(cmd)) == 'H') q.x = rel ? pos.x + *v : *v;
        else q.y = rel ? pos.y + *v : *v;
        if (cur.empty()) cur.push_back(pos);
        cur.push_back(q);
        pos = q;
        break;
      }
      case 'Z':
        if (!cur.empty() && !(cur.back() == start)) cur.push_back(start);
        flush();
        pos = start;
        cmd = 0;
        break;
      default: fail(std::string("command '") + cmd + "' is not supported (only M, L, H, V, Z: flatten curves first)");
    }
  }
  flush();
  (void)k;
}

double length_mm(const char* v) {
  if (!v) return 0;
  std::string s = v;
  double scale = 1;
  if (s.size() > 2 && s.substr(s.size() - 2) == "mm") s.resize(s.size() - 2);
  else if (s.size() > 2 && s.substr(s.size() - 2) == "cm") { s.resize(s.size() - 2); scale = 10; }
  else if (s.size() > 2 && s.substr(s.size() - 2) == "in") { s.resize(s.size() - 2); scale = 25.4; }
  else return 0;
  auto d = parse_double(s);
  return d ? *d * scale : 0;
}

void walk(const tinyxml2::XMLElement* e, double k, std::vector<PolylineMm>& out, const std::string& file) {
  for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    const std::string n = c->Name();
    const std::size_t first = out.size();
    if (n == "path") parse_path(c->Attribute("d"), k, out, file, c->GetLineNum());
    else if (n == "polyline") parse_points(c->Attribute("points"), false, 1, out, file, c->GetLineNum());
    else if (n == "polygon") parse_points(c->Attribute("points"), true, 1, out, file, c->GetLineNum());
    else if (c->Attribute("transform")) throw UserError(file, static_cast<std::size_t>(c->GetLineNum()), "transform=\"...\" is not supported");
    else walk(c, k, out, file);
    if (c->Attribute("transform") && (n == "path" || n == "polyline" || n == "polygon"))
      throw UserError(file, static_cast<std::size_t>(c->GetLineNum()), "transform=\"...\" is not supported");
    if (n == "path")
      for (std::size_t i = first; i < out.size(); ++i)
        for (PointMm& q : out[i]) q = {q.x * k, q.y * k};
    else if (n == "polyline" || n == "polygon")
      for (std::size_t i = first; i < out.size(); ++i)
        for (PointMm& q : out[i]) q = {q.x * k, q.y * k};
  }
}

}  // namespace

std::vector<PolylineMm> parse_svg_polylines(const std::string& text, const std::string& file) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
    throw UserError(file, static_cast<std::size_t>(std::max(1, doc.ErrorLineNum())), std::string("not well-formed XML: ") + doc.ErrorStr());
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string_view(root->Name()) != "svg") throw UserError(file, 1, "not an SVG file (root is not <svg>)");
  double k = 1;
  const double w = length_mm(root->Attribute("width"));
  if (w > 0 && root->Attribute("viewBox")) {
    Tokens t{root->Attribute("viewBox")};
    auto x0 = t.number(), y0 = t.number(), vw = t.number();
    if (x0 && y0 && vw && *vw > 0) k = w / *vw;
  }
  std::vector<PolylineMm> out;
  walk(root, k, out, file);
  return out;
}

std::vector<PolylineMm> read_svg_polylines(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UserError(file.string(), 0, "cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_svg_polylines(ss.str(), file.string());
}

}  // namespace coverit::devices
