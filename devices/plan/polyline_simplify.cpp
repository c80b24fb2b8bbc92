#include "devices/plan/polyline_simplify.hpp"

#include <algorithm>
#include <cmath>

namespace coverit::devices {
namespace {

double seg_distance(PointMm p, PointMm a, PointMm b) {
  const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
  const double t = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
  return std::hypot(a.x + t * dx - p.x, a.y + t * dy - p.y);
}

void dp(const PolylineMm& p, std::size_t i, std::size_t j, double tol, std::vector<char>& keep) {
  if (j <= i + 1) return;
  double worst = -1;
  std::size_t at = i;
  for (std::size_t k = i + 1; k < j; ++k)
    if (const double d = seg_distance(p[k], p[i], p[j]); d > worst) worst = d, at = k;
  if (worst > tol) {
    keep[at] = 1;
    dp(p, i, at, tol, keep);
    dp(p, at, j, tol, keep);
  }
}

}  // namespace

double turn_angle(PointMm a, PointMm b, PointMm c) {
  const double ux = b.x - a.x, uy = b.y - a.y, vx = c.x - b.x, vy = c.y - b.y;
  return std::atan2(ux * vy - uy * vx, ux * vx + uy * vy);
}

PolylineMm simplify_polyline(const PolylineMm& in, const SimplifyOptions& o) {
  // Drop repeated points first.
  PolylineMm p;
  for (const PointMm& q : in)
    if (p.empty() || std::hypot(q.x - p.back().x, q.y - p.back().y) > 1e-9) p.push_back(q);
  if (p.size() < 3) return p;
  const bool closed = p.size() > 3 && std::hypot(p.front().x - p.back().x, p.front().y - p.back().y) < 1e-9;
  std::vector<char> keep(p.size(), 0);
  for (std::size_t k : {std::size_t{0}, p.size() - 1}) keep.at(k) = 1;
  const double corner = o.keep_corner_deg * M_PI / 180.0;
  for (std::size_t i = 1; i + 1 < p.size(); ++i)
    if (std::abs(turn_angle(p[i - 1], p[i], p[i + 1])) > corner) keep[i] = 1;
  if (closed) keep[p.size() / 2] = 1;  // a closed loop needs a split point away from its ends
  std::size_t last = 0;
  for (std::size_t k = 1; k < p.size(); ++k)
    if (keep[k]) {
      dp(p, last, k, o.tolerance_mm, keep);
      last = k;
    }
  PolylineMm out;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (keep[k]) out.push_back(p[k]);
  return out;
}

}  // namespace coverit::devices
