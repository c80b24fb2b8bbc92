#include "core/flatten/outline.hpp"

#include <clipper.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace coverit {
namespace {

constexpr double kClipperScale = 1e4;  // 0.1 µm

double polygon_area(const std::vector<Vec2>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) a += cross(p[i], p[(i + 1) % p.size()]);
  return 0.5 * a;
}

double point_segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double l2 = dot(ab, ab);
  const double t = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return norm(p - (a + ab * t));
}

// The point at arc length s along polyline pts, with the direction of its segment.
std::pair<Vec2, Vec2> along(const std::vector<Vec2>& pts, double s) {
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double l = norm(pts[i + 1] - pts[i]);
    if (s <= l || i + 2 == pts.size()) {
      const double t = l > 0 ? std::clamp(s / l, 0.0, 1.0) : 0.0;
      return {pts[i] + (pts[i + 1] - pts[i]) * t, normalized(pts[i + 1] - pts[i])};
    }
    s -= l;
  }
  return {pts.empty() ? Vec2{} : pts.front(), Vec2{1, 0}};
}

double length(const std::vector<Vec2>& pts) {
  double l = 0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) l += norm(pts[i + 1] - pts[i]);
  return l;
}

}  // namespace

std::vector<Vec2> offset_polygon(const std::vector<Vec2>& poly, double d_mm, bool round, double arc_tolerance_mm) {
  ClipperLib::Path path;
  path.reserve(poly.size());
  for (const Vec2& p : poly)
    path.emplace_back(static_cast<ClipperLib::cInt>(std::llround(p.x * kClipperScale)),
                      static_cast<ClipperLib::cInt>(std::llround(p.y * kClipperScale)));
  if (!ClipperLib::Orientation(path)) ClipperLib::ReversePath(path);
  ClipperLib::ClipperOffset co(2.0, arc_tolerance_mm * kClipperScale);
  co.AddPath(path, round ? ClipperLib::jtRound : ClipperLib::jtMiter, ClipperLib::etClosedPolygon);
  ClipperLib::Paths out;
  co.Execute(out, d_mm * kClipperScale);
  std::vector<Vec2> best;
  double best_area = 0;
  for (const ClipperLib::Path& q : out) {
    const double a = std::abs(ClipperLib::Area(q));
    if (a <= best_area) continue;
    best_area = a;
    best.clear();
    for (const ClipperLib::IntPoint& ip : q)
      best.push_back({static_cast<double>(ip.X) / kClipperScale, static_cast<double>(ip.Y) / kClipperScale});
  }
  if (polygon_area(best) < 0) std::reverse(best.begin(), best.end());
  return best;
}

std::vector<PatchOutline> patch_outlines(const FlattenResult& r, const OutlineOptions& o) {
  std::vector<PatchOutline> out(r.patches.size());
  for (std::size_t p = 0; p < r.patches.size(); ++p) {
    const Patch& pt = r.patches[p];
    PatchOutline& ol = out[p];
    ol.patch = pt.id;
    std::vector<Vec2> poly;
    poly.reserve(pt.boundary.size());
    for (VertexIndex v : pt.boundary) poly.push_back(pt.uv[v]);
    if (o.seam_allowance_mm > 0) {
      ol.cut = offset_polygon(poly, o.seam_allowance_mm, o.round_allowance, o.arc_tolerance_mm);
      ol.fold = poly;
    } else {
      ol.cut = poly;
    }
    // Patch label: the triangle centroid farthest from the outline.
    double best = -1;
    for (const Triangle& t : pt.triangles) {
      const Vec2 c = (pt.uv[t[0]] + pt.uv[t[1]] + pt.uv[t[2]]) / 3.0;
      double d = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < poly.size() && d > best; ++i)
        d = std::min(d, point_segment_distance(c, poly[i], poly[(i + 1) % poly.size()]));
      if (d > best) {
        best = d;
        ol.label_pos = c;
      }
    }
    ol.label_height_mm = std::max(0.5, std::min(o.label_height_mm, 0.6 * best));
    if (pt.grain.x != 0 || pt.grain.y != 0) {
      const double len = std::clamp(1.6 * best, 4.0, 40.0);
      const Vec2 base = ol.label_pos + Vec2{ol.label_height_mm * 1.2, 0};
      const Vec2 tail = base - pt.grain * (0.5 * len), head = base + pt.grain * (0.5 * len);
      const double h = std::min(3.0, 0.25 * len);
      const Vec2 side = perp(pt.grain) * (0.5 * h);
      ol.grain_arrow = {{tail, head}, {head - pt.grain * h + side, head, head - pt.grain * h - side}};
    }
    // Notches and seam labels.
    for (const Seam& s : r.seams) {
      const bool is_a = s.patch_a == pt.id, is_b = s.patch_b == pt.id;
      if (!is_a && !is_b) continue;
      const std::vector<std::size_t>& edges = is_a ? s.edges_a : s.edges_b;
      std::vector<Vec2> line;  // in the seam's direction
      const std::size_t n = pt.boundary.size();
      for (std::size_t e : edges) {
        const Vec2 from = pt.uv[pt.boundary[e]], to = pt.uv[pt.boundary[(e + 1) % n]];
        if (is_a) {
          if (line.empty()) line.push_back(from);
          line.push_back(to);
        } else {
          if (line.empty()) line.push_back(to);
          line.push_back(from);
        }
      }
      const double L = length(line);
      if (L <= 0) continue;
      const int count = std::max(1, static_cast<int>(std::floor(L / o.notch_spacing_mm)));
      const double inward_sign = is_a ? 1.0 : -1.0;  // interior is left of a CCW walk
      for (int k = 1; k <= count; ++k) {
        const auto [q, d] = along(line, L * k / (count + 1));
        const Vec2 in = perp(d) * inward_sign;
        ol.notches.push_back({q - in * (o.seam_allowance_mm > 0 ? o.seam_allowance_mm : 0.0), q + in * o.notch_length_mm});
      }
      const auto [q, d] = along(line, 0.5 * L / (count + 1));  // between the start and the first notch
      const Vec2 in = perp(d) * inward_sign;
      SeamLabel lab;
      lab.seam = s.id;
      lab.pos = q + in * (o.notch_length_mm + o.seam_label_height_mm);
      Vec2 dir = d * inward_sign;  // readable from inside the patch
      lab.angle_rad = std::atan2(dir.y, dir.x);
      lab.text = "S" + std::to_string(s.id) + ">" + std::to_string(is_a ? s.patch_b : s.patch_a);
      ol.seam_labels.push_back(lab);
    }
    Vec2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    Vec2 hi{-lo.x, -lo.y};
    for (const Vec2& q : ol.cut) {
      lo = {std::min(lo.x, q.x), std::min(lo.y, q.y)};
      hi = {std::max(hi.x, q.x), std::max(hi.y, q.y)};
    }
    ol.min = lo;
    ol.max = hi;
  }
  return out;
}

}  // namespace coverit
