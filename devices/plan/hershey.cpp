#include "devices/plan/hershey.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/common/error.hpp"

namespace coverit::devices {

HersheyFont parse_hershey_font(std::string_view text, const std::string& file) {
  HersheyFont font;
  font.file = file;
  std::size_t i = 0, line = 1;
  int code = 32;
  auto at_end = [&] { return i >= text.size(); };
  // Next character of glyph data, skipping line breaks (glyphs may wrap).
  auto next_char = [&]() -> int {
    while (!at_end() && (text[i] == '\n' || text[i] == '\r')) {
      if (text[i] == '\n') ++line;
      ++i;
    }
    if (at_end()) return -1;
    return static_cast<unsigned char>(text[i++]);
  };
  while (true) {
    while (!at_end() && (text[i] == '\n' || text[i] == '\r' || text[i] == ' ')) {
      if (text[i] == '\n') ++line;
      // a glyph number is right-aligned in 5 columns: only skip blanks up to it
      if (text[i] == ' ') break;
      ++i;
    }
    if (at_end()) break;
    if (i + 8 > text.size()) throw UserError(file, line, "truncated glyph header");
    const std::string_view head = text.substr(i, 8);
    i += 8;
    auto field = [&](std::string_view f, const char* what) {
      while (!f.empty() && f.front() == ' ') f.remove_prefix(1);
      int v = 0;
      const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
      if (f.empty() || r.ec != std::errc() || r.ptr != f.data() + f.size()) throw UserError(file, line, std::string("bad ") + what + " '" + std::string(f) + "'");
      return v;
    };
    (void)field(head.substr(0, 5), "glyph number");
    const int pairs = field(head.substr(5, 3), "coordinate count");
    if (pairs < 1 || pairs > 1000) throw UserError(file, line, "coordinate count " + std::to_string(pairs) + " is out of range [1, 1000]");
    HersheyGlyph g;
    std::vector<std::pair<int, int>> stroke;
    for (int k = 0; k < pairs; ++k) {
      const int a = next_char(), b = next_char();
      if (a < 0 || b < 0) throw UserError(file, line, "glyph " + std::to_string(code) + " ends early");
      if (a < ' ' || a > '~' || b < ' ' || b > '~') throw UserError(file, line, "glyph " + std::to_string(code) + ": byte out of range");
      if (k == 0) {
        g.left = a - 'R';
        g.right = b - 'R';
      } else if (a == ' ' && b == 'R') {
        if (!stroke.empty()) g.strokes.push_back(std::move(stroke));
        stroke.clear();
      } else {
        stroke.emplace_back(a - 'R', b - 'R');
      }
    }
    if (!stroke.empty()) g.strokes.push_back(std::move(stroke));
    if (code <= 126) font.glyphs[static_cast<char>(code)] = std::move(g);
    ++code;
    // the rest of the line (normally nothing)
    while (!at_end() && text[i] != '\n') {
      if (text[i] != '\r' && text[i] != ' ') throw UserError(file, line, "unexpected data after glyph " + std::to_string(code - 1));
      ++i;
    }
  }
  if (font.glyphs.empty()) throw UserError(file, 0, "no glyphs (not a Hershey .jhf font)");
  return font;
}

HersheyFont load_hershey_font(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw UserError(file.string(), 0, "cannot open the Hershey font (install Debian's hershey-fonts-data: scripts/setup.sh)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_hershey_font(ss.str(), file.string());
}

std::filesystem::path default_hershey_font() {
  if (const char* env = std::getenv("COVERIT_HERSHEY_FONT"); env && *env) return env;
  return "/usr/share/hershey-fonts/futural.jhf";
}

std::vector<PolylineMm> text_strokes(const HersheyFont& font, std::string_view text, PointMm centre, const TextOptions& o,
                                     std::size_t* missing) {
  const double s = o.height_mm / 21.0;  // Roman caps span 21 units (-12..9)
  const double a = o.rotation_deg * M_PI / 180.0;
  const PointMm b{std::cos(a), std::sin(a)};   // baseline, sheet frame (y down)
  const PointMm d{-std::sin(a), std::cos(a)};  // glyph "down"
  double width = 0;
  for (char c : text)
    if (auto it = font.glyphs.find(c); it != font.glyphs.end()) width += it->second.right - it->second.left;
  std::vector<PolylineMm> out;
  double pen = -width / 2;
  const double mid = -1.5;  // middle of the caps, font units
  for (char c : text) {
    auto it = font.glyphs.find(c);
    if (it == font.glyphs.end()) {
      if (missing) ++*missing;
      continue;
    }
    const HersheyGlyph& g = it->second;
    for (const auto& st : g.strokes) {
      PolylineMm p;
      for (const auto& [gx, gy] : st) {
        const double u = (pen + gx - g.left) * s, v = (gy - mid) * s;
        p.push_back({centre.x + b.x * u + d.x * v, centre.y + b.y * u + d.y * v});
      }
      if (p.size() == 1) p.push_back(p.front());
      out.push_back(std::move(p));
    }
    pen += g.right - g.left;
  }
  return out;
}

}  // namespace coverit::devices
