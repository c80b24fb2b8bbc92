#include "core/flatten/simple_polygon.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/common/error.hpp"

namespace coverit {
namespace {

struct IP {
  std::int64_t x, y;
  bool operator==(const IP&) const = default;
};

// Sign of the orientation of (a, b, c): exact, |coordinates| ≤ 2^31 so products fit.
int orient(IP a, IP b, IP c) {
  const std::int64_t d = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  return (d > 0) - (d < 0);
}
// c on the closed segment ab, given collinear.
bool on_segment(IP a, IP b, IP c) {
  return std::min(a.x, b.x) <= c.x && c.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= c.y &&
         c.y <= std::max(a.y, b.y);
}
bool segments_meet(IP a, IP b, IP c, IP d) {
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;  // proper crossing
  if (o1 == 0 && on_segment(a, b, c)) return true;
  if (o2 == 0 && on_segment(a, b, d)) return true;
  if (o3 == 0 && on_segment(c, d, a)) return true;
  if (o4 == 0 && on_segment(c, d, b)) return true;
  return false;
}

}  // namespace

SimplicityReport check_simple_polygon(const std::vector<Vec2>& poly, const SimplicityOptions& o) {
  SimplicityReport r;
  const std::size_t n = poly.size();
  if (n < 3) {
    r.simple = false;
    return r;
  }
  std::vector<IP> p(n);
  const double limit = 1e9;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = std::round(poly[i].x / o.grid_mm), y = std::round(poly[i].y / o.grid_mm);
    if (!(std::abs(x) <= limit && std::abs(y) <= limit))
      throw InternalError("simplicity check: coordinate outside the exact range");
    p[i] = {static_cast<std::int64_t>(x), static_cast<std::int64_t>(y)};
  }
  // Sweep over edges sorted by their smallest x.
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  auto minx = [&](std::size_t i) { return std::min(p[i].x, p[(i + 1) % n].x); };
  auto maxx = [&](std::size_t i) { return std::max(p[i].x, p[(i + 1) % n].x); };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return minx(a) < minx(b); });
  auto record = [&](std::size_t i, std::size_t j) {
    if (r.intersecting_pairs == 0) {
      r.first_edge = std::min(i, j);
      r.second_edge = std::max(i, j);
    }
    ++r.intersecting_pairs;
    r.simple = false;
  };
  for (std::size_t oi = 0; oi < n; ++oi) {
    const std::size_t i = order[oi];
    const IP a = p[i], b = p[(i + 1) % n];
    const std::int64_t ymin = std::min(a.y, b.y), ymax = std::max(a.y, b.y), xmax = maxx(i);
    for (std::size_t oj = oi + 1; oj < n; ++oj) {
      const std::size_t j = order[oj];
      if (minx(j) > xmax) break;
      const IP c = p[j], d = p[(j + 1) % n];
      if (std::max(c.y, d.y) < ymin || std::min(c.y, d.y) > ymax) continue;
      const bool next = (i + 1) % n == j, prev = (j + 1) % n == i;
      if (next || prev) {
        // Neighbours share one corner and may only meet there.
        const IP shared = next ? b : a;
        const IP far_i = next ? a : b, far_j = next ? d : c;
        if (far_i == shared || far_j == shared) {  // zero-length edge
          record(i, j);
          continue;
        }
        if (orient(far_i, shared, far_j) == 0 && on_segment(shared, far_i, far_j)) record(i, j);  // fold back
        else if (orient(far_i, shared, far_j) == 0 && on_segment(shared, far_j, far_i)) record(i, j);
        continue;
      }
      if (segments_meet(a, b, c, d)) record(i, j);
    }
  }
  return r;
}

}  // namespace coverit
