#include "devices/plan/drag_knife.hpp"

#include <cmath>

namespace coverit::devices {
namespace {

PointMm unit(PointMm a, PointMm b) {
  const double dx = b.x - a.x, dy = b.y - a.y, l = std::hypot(dx, dy);
  return {dx / l, dy / l};
}
PointMm add(PointMm p, PointMm d, double s) { return {p.x + d.x * s, p.y + d.y * s}; }
double signed_angle(PointMm u, PointMm v) { return std::atan2(u.x * v.y - u.y * v.x, u.x * v.x + u.y * v.y); }

/// Arc around c of radius r from direction u turning by theta; points after the start.
void arc(PolylineMm& out, PointMm c, PointMm u, double theta, double r, double tol) {
  const double step = tol < r ? 2 * std::acos(1 - tol / r) : M_PI / 2;
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(theta) / std::max(step, 1e-3))));
  for (int k = 1; k <= n; ++k) {
    const double a = theta * k / n;
    const PointMm d{u.x * std::cos(a) - u.y * std::sin(a), u.x * std::sin(a) + u.y * std::cos(a)};
    out.push_back(add(c, d, r));
  }
}

}  // namespace

DragKnifeResult compensate_drag_knife(const PolylineMm& in, std::optional<PointMm> blade_dir, const DragKnifeOptions& o) {
  DragKnifeResult res;
  PolylineMm tip;
  for (const PointMm& q : in)
    if (tip.empty() || std::hypot(q.x - tip.back().x, q.y - tip.back().y) > 1e-6) tip.push_back(q);
  if (tip.size() < 2) {
    res.holder = tip;
    if (blade_dir) res.blade_dir = *blade_dir;
    return res;
  }
  const double r = o.offset_mm;
  const double thr = o.swivel_threshold_deg * M_PI / 180.0;
  std::vector<PointMm> d(tip.size() - 1);
  for (std::size_t i = 0; i + 1 < tip.size(); ++i) d[i] = unit(tip[i], tip[i + 1]);
  res.blade_dir = d.back();
  if (r <= 0) {
    res.holder = tip;
    return res;
  }
  PolylineMm& h = res.holder;
  if (blade_dir) {
    const PointMm u = *blade_dir;
    h.push_back(add(tip[0], u, r));
    const double th = signed_angle(u, d[0]);
    if (std::abs(th) > 1e-9) {
      arc(h, tip[0], u, th, r, o.arc_tolerance_mm);
      ++res.swivels;
    }
  } else {
    h.push_back(add(tip[0], d[0], r));
  }
  for (std::size_t i = 0; i + 1 < tip.size(); ++i) {
    h.push_back(add(tip[i + 1], d[i], r));
    if (i + 1 < d.size()) {
      const double th = signed_angle(d[i], d[i + 1]);
      if (std::abs(th) > thr) {
        arc(h, tip[i + 1], d[i], th, r, o.arc_tolerance_mm);
        ++res.swivels;
      }
    }
  }
  return res;
}

}  // namespace coverit::devices
