// The layout.svg of `coverit cover` as cut input: layer "cut" holds the outlines, layer
// "marking" the pen lines (notches, scale bar), layer "label" the <text> of patch numbers
// and seam names. Markings and labels go to the innermost outline that holds them (or the
// nearest within 5 mm); the rest are loose (still drawn with the pen).
#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <optional>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/common/error.hpp"
#include "devices/plan/layout_input.hpp"

namespace coverit::devices {
namespace {

double number_prefix(std::string_view s, bool* ok) {
  while (!s.empty() && (s.front() == ' ' || s.front() == ',')) s.remove_prefix(1);
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  *ok = r.ec == std::errc() && std::isfinite(v);
  return v;
}

constexpr double kCurveToleranceMm = 0.01;  // Bezier curves are flattened to this, mm (in user units x scale ~ mm)

double chord_distance(PointMm p, PointMm a, PointMm b) {
  const double dx = b.x - a.x, dy = b.y - a.y, l = std::hypot(dx, dy);
  if (l < 1e-12) return std::hypot(p.x - a.x, p.y - a.y);
  return std::abs((p.x - a.x) * dy - (p.y - a.y) * dx) / l;
}

/// Cubic Bezier a, b, c, e flattened by subdivision until the control points lie within
/// tol of the chord; appends the points after a.
void flatten_cubic(PolylineMm& out, PointMm a, PointMm b, PointMm c, PointMm e, double tol, int depth = 0) {
  if (depth >= 16 || std::max(chord_distance(b, a, e), chord_distance(c, a, e)) <= tol) {
    out.push_back(e);
    return;
  }
  auto mid = [](PointMm p, PointMm q) { return PointMm{(p.x + q.x) / 2, (p.y + q.y) / 2}; };
  const PointMm ab = mid(a, b), bc = mid(b, c), ce = mid(c, e), abc = mid(ab, bc), bce = mid(bc, ce), m = mid(abc, bce);
  flatten_cubic(out, a, ab, abc, m, tol, depth + 1);
  flatten_cubic(out, m, bce, ce, e, tol, depth + 1);
}

/// Parses an SVG path of M/L/H/V/Z and Bezier curves C/Q (absolute or relative, curves
/// flattened to kCurveToleranceMm) into polylines.
std::vector<PolylineMm> parse_path(std::string_view d, const std::string& file, int line) {
  std::vector<PolylineMm> out;
  PointMm cur{}, start{};
  char cmd = 0;
  std::size_t i = 0;
  auto skip = [&] {
    while (i < d.size() && (d[i] == ' ' || d[i] == ',' || d[i] == '\n' || d[i] == '\t' || d[i] == '\r')) ++i;
  };
  auto num = [&]() -> double {
    skip();
    double v = 0;
    const auto r = std::from_chars(d.data() + i, d.data() + d.size(), v);
    if (r.ec != std::errc() || !std::isfinite(v)) throw UserError(file, static_cast<std::size_t>(line), "<path>: bad number in d");
    i = static_cast<std::size_t>(r.ptr - d.data());
    return v;
  };
  while (true) {
    skip();
    if (i >= d.size()) break;
    const char c = d[i];
    if (std::isalpha(static_cast<unsigned char>(c))) {
      cmd = c;
      ++i;
      if (cmd == 'Z' || cmd == 'z') {
        if (!out.empty() && !out.back().empty() && !(out.back().back() == start)) out.back().push_back(start);
        cur = start;
        continue;
      }
      if (std::string_view("MmLlHhVvCcQq").find(cmd) == std::string_view::npos)
        throw UserError(file, static_cast<std::size_t>(line), std::string("<path>: command '") + cmd + "' is not supported (M, L, H, V, C, Q, Z only)");
    } else if (cmd == 0) {
      throw UserError(file, static_cast<std::size_t>(line), "<path>: d must start with a command");
    }
    const bool rel = std::islower(static_cast<unsigned char>(cmd));
    switch (std::toupper(static_cast<unsigned char>(cmd))) {
      case 'M': {
        const double x = num(), y = num();
        cur = rel ? PointMm{cur.x + x, cur.y + y} : PointMm{x, y};
        start = cur;
        out.push_back({cur});
        cmd = rel ? 'l' : 'L';  // further pairs are line-tos
        break;
      }
      case 'L': {
        const double x = num(), y = num();
        cur = rel ? PointMm{cur.x + x, cur.y + y} : PointMm{x, y};
        if (out.empty()) out.push_back({});
        out.back().push_back(cur);
        break;
      }
      case 'H': {
        const double x = num();
        cur.x = rel ? cur.x + x : x;
        if (out.empty()) out.push_back({});
        out.back().push_back(cur);
        break;
      }
      case 'V': {
        const double y = num();
        cur.y = rel ? cur.y + y : y;
        if (out.empty()) out.push_back({});
        out.back().push_back(cur);
        break;
      }
      case 'C':
      case 'Q': {
        const bool cubic = std::toupper(static_cast<unsigned char>(cmd)) == 'C';
        PointMm q[3];
        for (int k = 0; k < (cubic ? 3 : 2); ++k) {
          const double x = num(), y = num();
          q[k] = rel ? PointMm{cur.x + x, cur.y + y} : PointMm{x, y};
        }
        if (out.empty()) out.push_back({cur});
        if (cubic) {
          flatten_cubic(out.back(), cur, q[0], q[1], q[2], kCurveToleranceMm);
          cur = q[2];
        } else {  // the quadratic as a cubic
          const PointMm c1{cur.x + 2.0 / 3 * (q[0].x - cur.x), cur.y + 2.0 / 3 * (q[0].y - cur.y)};
          const PointMm c2{q[1].x + 2.0 / 3 * (q[0].x - q[1].x), q[1].y + 2.0 / 3 * (q[0].y - q[1].y)};
          flatten_cubic(out.back(), cur, c1, c2, q[1], kCurveToleranceMm);
          cur = q[1];
        }
        break;
      }
      default: break;
    }
  }
  return out;
}

bool inside(const PolylineMm& poly, PointMm p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const PointMm a = poly[i], b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

double area(const PolylineMm& poly) {
  double s = 0;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) s += poly[j].x * poly[i].y - poly[i].x * poly[j].y;
  return std::abs(s) / 2;
}

double distance_to(const PolylineMm& poly, PointMm p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < poly.size(); ++i) {
    const PointMm a = poly[i - 1], b = poly[i];
    const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
    const double t = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(a.x + t * dx - p.x, a.y + t * dy - p.y));
  }
  return best;
}

/// The part a point belongs to: the innermost outline holding it, else the nearest within 5 mm.
std::optional<std::size_t> owner(const LayoutSheet& s, PointMm p) {
  std::optional<std::size_t> best;
  double best_area = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < s.outlines.size(); ++k)
    if (inside(s.outlines[k], p) && area(s.outlines[k]) < best_area) best = k, best_area = area(s.outlines[k]);
  if (best) return best;
  double best_d = 5.0;
  for (std::size_t k = 0; k < s.outlines.size(); ++k)
    if (const double d = distance_to(s.outlines[k], p); d < best_d) best = k, best_d = d;
  return best;
}

double length_attr(const tinyxml2::XMLElement* e, const char* name, double dflt) {
  const char* v = e->Attribute(name);
  if (!v) return dflt;
  bool ok = false;
  const double x = number_prefix(v, &ok);
  return ok ? x : dflt;
}

}  // namespace

bool is_layout_svg(const std::string& text) { return text.find("<svg") != std::string::npos && text.find("id=\"cut\"") != std::string::npos; }

LayoutSheet parse_layout_svg(const std::string& text, const std::string& file) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
    throw UserError(file, static_cast<std::size_t>(std::max(doc.ErrorLineNum(), 1)), std::string("not well-formed SVG: ") + (doc.ErrorStr() ? doc.ErrorStr() : "?"));
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string_view(root->Name()) != "svg") throw UserError(file, 1, "the root element must be <svg>");
  // Scale: width="..mm" over the viewBox width; one user unit is one mm otherwise.
  double scale = 1, vb_w = 0, vb_h = 0;
  if (const char* vb = root->Attribute("viewBox")) {
    std::istringstream in(vb);
    in.imbue(std::locale::classic());
    double x0 = 0, y0 = 0;
    in >> x0 >> y0 >> vb_w >> vb_h;
    const char* w = root->Attribute("width");
    if (w && std::string_view(w).ends_with("mm") && vb_w > 0) {
      bool ok = false;
      const double wmm = number_prefix(w, &ok);
      if (ok) scale = wmm / vb_w;
    }
  }
  LayoutSheet s;
  s.width_mm = vb_w * scale;
  s.length_mm = vb_h * scale;
  if (!(s.width_mm > 0 && s.length_mm > 0)) {
    s.width_mm = length_attr(root, "width", 0);
    s.length_mm = length_attr(root, "height", 0);
  }
  if (!(s.width_mm > 0 && s.length_mm > 0)) throw UserError(file, static_cast<std::size_t>(root->GetLineNum()), "<svg>: needs a viewBox or width and height");
  auto scaled = [&](PolylineMm p) {
    for (PointMm& q : p) q = {q.x * scale, q.y * scale};
    return p;
  };
  const tinyxml2::XMLElement* layers[3] = {nullptr, nullptr, nullptr};
  for (const tinyxml2::XMLElement* g = root->FirstChildElement("g"); g; g = g->NextSiblingElement("g")) {
    const char* id = g->Attribute("id");
    if (!id) continue;
    const std::string_view v = id;
    if (v == "cut") layers[0] = g;
    else if (v == "marking") layers[1] = g;
    else if (v == "label") layers[2] = g;
  }
  if (!layers[0]) throw UserError(file, static_cast<std::size_t>(root->GetLineNum()), "no <g id=\"cut\"> layer (not a Cover-it layout.svg)");
  for (const tinyxml2::XMLElement* e = layers[0]->FirstChildElement("path"); e; e = e->NextSiblingElement("path")) {
    const char* d = e->Attribute("d");
    if (!d) throw UserError(file, static_cast<std::size_t>(e->GetLineNum()), "<path> without d");
    for (PolylineMm& p : parse_path(d, file, e->GetLineNum())) {
      if (p.size() < 3) throw UserError(file, static_cast<std::size_t>(e->GetLineNum()), "<path> in layer cut: an outline needs at least 3 points");
      if (!(p.front() == p.back())) p.push_back(p.front());
      s.part_ids.push_back(std::to_string(s.outlines.size()));
      s.outlines.push_back(scaled(std::move(p)));
    }
  }
  s.markings.resize(s.outlines.size());
  s.labels.resize(s.outlines.size());
  if (layers[1])
    for (const tinyxml2::XMLElement* e = layers[1]->FirstChildElement("path"); e; e = e->NextSiblingElement("path")) {
      const char* d = e->Attribute("d");
      if (!d) continue;
      for (PolylineMm& p : parse_path(d, file, e->GetLineNum())) {
        if (p.size() < 2) continue;
        p = scaled(std::move(p));
        const PointMm mid{(p.front().x + p[p.size() / 2].x) / 2, (p.front().y + p[p.size() / 2].y) / 2};
        if (auto k = owner(s, mid)) s.markings[*k].push_back(std::move(p));
        else s.loose_markings.push_back(std::move(p));
      }
    }
  if (layers[2])
    for (const tinyxml2::XMLElement* e = layers[2]->FirstChildElement("text"); e; e = e->NextSiblingElement("text")) {
      LayoutLabel l;
      l.text = e->GetText() ? e->GetText() : "";
      if (l.text.empty()) continue;
      l.at = {length_attr(e, "x", 0) * scale, length_attr(e, "y", 0) * scale};
      l.height_mm = 0.7 * length_attr(e, "font-size", 5) * scale;  // cap height of a sans face
      if (const char* t = e->Attribute("transform"); t && std::string_view(t).rfind("rotate(", 0) == 0) {
        bool ok = false;
        const double a = number_prefix(std::string_view(t).substr(7), &ok);
        if (ok) l.rotation_deg = a;
      }
      if (auto k = owner(s, l.at)) s.labels[*k].push_back(std::move(l));
      else s.loose_labels.push_back(std::move(l));
    }
  return s;
}

LayoutSheet read_layout_svg(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UserError(file.string(), 0, "cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_layout_svg(ss.str(), file.string());
}

}  // namespace coverit::devices
