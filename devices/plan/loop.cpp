#include "devices/plan/loop.hpp"

#include <cmath>

#include "devices/plan/polyline_simplify.hpp"

namespace coverit::devices {

double polyline_length(const PolylineMm& p) {
  double s = 0;
  for (std::size_t i = 1; i < p.size(); ++i) s += std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
  return s;
}

std::vector<std::size_t> loop_corners(const PolylineMm& c, double corner_deg, bool convex_only) {
  std::vector<std::size_t> out;
  if (c.size() < 4) return out;
  const std::size_t m = c.size() - 1;  // distinct vertices
  double area2 = 0;
  for (std::size_t i = 0; i < m; ++i) area2 += c[i].x * c[i + 1].y - c[i + 1].x * c[i].y;
  const double thr = corner_deg * M_PI / 180.0;
  for (std::size_t i = 0; i < m; ++i) {
    const double t = turn_angle(c[(i + m - 1) % m], c[i], c[(i + 1) % m]);
    if (std::abs(t) <= thr) continue;
    if (convex_only && t * area2 < 0) continue;
    out.push_back(i);
  }
  return out;
}

PolylineMm loop_cut_path(const PolylineMm& c, std::size_t start, const LoopOptions& o) {
  PolylineMm out;
  if (c.size() < 2) return c;
  const std::size_t m = c.size() - 1;
  start %= m;
  auto v = [&](std::size_t k) { return c[(start + k) % m]; };
  if (o.lead_in_mm > 0) {
    const PointMm a = v(0), b = v(1);
    const double l = std::hypot(b.x - a.x, b.y - a.y);
    if (l > 0) out.push_back({a.x - (b.x - a.x) / l * o.lead_in_mm, a.y - (b.y - a.y) / l * o.lead_in_mm});
  }
  const int passes = std::max(1, o.passes);
  for (int p = 0; p < passes; ++p)
    for (std::size_t k = 0; k < m; ++k) out.push_back(v(k));
  out.push_back(v(0));
  double left = o.overcut_mm;
  for (std::size_t k = 0; left > 1e-9; ++k) {
    const PointMm a = v(k), b = v(k + 1);
    const double l = std::hypot(b.x - a.x, b.y - a.y);
    if (l >= left) {
      out.push_back({a.x + (b.x - a.x) * left / l, a.y + (b.y - a.y) * left / l});
      break;
    }
    out.push_back(b);
    left -= l;
    if (k > 10 * m) break;  // degenerate loop of zero length
  }
  return out;
}

}  // namespace coverit::devices
