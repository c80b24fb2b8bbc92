#include <charconv>

#include "core/export/drawing.hpp"

namespace coverit {

DrawLayer* Drawing::layer(const std::string& name) {
  for (DrawLayer& l : layers)
    if (l.name == name) return &l;
  return nullptr;
}

namespace {
void num(std::string& s, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 3);
  std::string_view t(buf, static_cast<std::size_t>(r.ptr - buf));
  while (t.find('.') != std::string_view::npos && (t.back() == '0' || t.back() == '.')) {
    const bool dot = t.back() == '.';
    t.remove_suffix(1);
    if (dot) break;
  }
  if (t == "-0") t = "0";
  s.append(t);
}
void escape(std::string& s, const std::string& t) {
  for (char c : t) {
    if (c == '<') s += "&lt;";
    else if (c == '>') s += "&gt;";
    else if (c == '&') s += "&amp;";
    else if (c == '"') s += "&quot;";
    else s += c;
  }
}
void colour(std::string& s, std::uint32_t rgb) {
  static const char* hex = "0123456789abcdef";
  s += '#';
  for (int i = 20; i >= 0; i -= 4) s += hex[(rgb >> i) & 0xF];
}
}  // namespace

std::string write_svg(const Drawing& d) {
  std::string s;
  s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\" version=\"1.1\" width=\"";
  num(s, d.width_mm);
  s += "mm\" height=\"";
  num(s, d.height_mm);
  s += "mm\" viewBox=\"0 0 ";
  num(s, d.width_mm);
  s += ' ';
  num(s, d.height_mm);
  s += "\">\n";
  const double H = d.height_mm;
  for (const DrawLayer& l : d.layers) {
    s += "<g id=\"";
    escape(s, l.name);
    s += "\" inkscape:groupmode=\"layer\" inkscape:label=\"";
    escape(s, l.name);
    s += "\" fill=\"none\" stroke=\"";
    colour(s, l.rgb);
    s += "\" stroke-width=\"";
    num(s, l.stroke_mm);
    s += "\">\n";
    for (const DrawPath& p : l.paths) {
      if (p.points.empty()) continue;
      s += "<path d=\"";
      for (std::size_t i = 0; i < p.points.size(); ++i) {
        s += i == 0 ? "M" : " L";
        num(s, p.points[i].x);
        s += ' ';
        num(s, H - p.points[i].y);
      }
      if (p.closed) s += " Z";
      s += "\"/>\n";
    }
    for (const DrawText& t : l.texts) {
      s += "<text x=\"";
      num(s, t.pos.x);
      s += "\" y=\"";
      num(s, H - t.pos.y);
      s += "\" font-family=\"sans-serif\" font-size=\"";
      num(s, t.height_mm * 1.4);
      s += "\" text-anchor=\"middle\" dominant-baseline=\"central\" stroke=\"none\" fill=\"";
      colour(s, l.rgb);
      s += '"';
      if (t.angle_rad != 0) {
        s += " transform=\"rotate(";
        num(s, -t.angle_rad * 57.29577951308232);
        s += ' ';
        num(s, t.pos.x);
        s += ' ';
        num(s, H - t.pos.y);
        s += ")\"";
      }
      s += '>';
      escape(s, t.text);
      s += "</text>\n";
    }
    s += "</g>\n";
  }
  s += "</svg>\n";
  return s;
}

}  // namespace coverit
