#include "core/flatten/distortion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace coverit {

double TriangleDistortion::l2() const {
  if (flipped || sigma_min <= 0) return std::numeric_limits<double>::infinity();
  return std::sqrt(0.5 * (1.0 / (sigma_max * sigma_max) + 1.0 / (sigma_min * sigma_min)));
}

double TriangleDistortion::linf() const {
  if (flipped || sigma_min <= 0) return std::numeric_limits<double>::infinity();
  return 1.0 / sigma_min;
}

TriangleDistortion triangle_distortion(const Vec3& a, const Vec3& b, const Vec3& c, Vec2 p, Vec2 q, Vec2 r) {
  TriangleDistortion d;
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 n = cross(e1, e2);
  const double twice_area = norm(n);
  d.area_3d = 0.5 * twice_area;
  d.area_2d = 0.5 * cross(q - p, r - p);
  const double l1 = norm(e1);
  if (twice_area <= 0 || l1 <= 0) {  // degenerate in 3D: no meaningful map
    d.sigma_max = d.sigma_min = 1;
    return d;
  }
  // The 3D triangle in its own orthonormal frame: A=(0,0), B=(l1,0), C=(cx,cy), cy > 0.
  const Vec3 ex = e1 / l1;
  const Vec3 ey = cross(n, e1) / (twice_area * l1);
  const double cx = dot(e2, ex), cy = dot(e2, ey);
  // J [B-A, C-A] = [q-p, r-p]; inverse of [[l1, cx],[0, cy]] is [[1/l1, -cx/(l1 cy)],[0, 1/cy]].
  const Vec2 u = q - p, v = r - p;
  const double j00 = u.x / l1, j10 = u.y / l1;
  const double j01 = (v.x - j00 * cx) / cy, j11 = (v.y - j10 * cx) / cy;
  // Closed-form singular values of a 2×2 matrix.
  const double E = 0.5 * (j00 + j11), F = 0.5 * (j00 - j11);
  const double G = 0.5 * (j10 + j01), H = 0.5 * (j10 - j01);
  const double Q = std::hypot(E, H), R = std::hypot(F, G);
  d.sigma_max = Q + R;
  d.sigma_min = Q - R;  // signed: < 0 when the orientation is reversed
  d.flipped = d.sigma_min <= 0 || d.area_2d <= 0;
  d.sigma_min = std::abs(d.sigma_min);
  return d;
}

ChartDistortion chart_distortion(const std::vector<Vec3>& xyz, const std::vector<Triangle>& faces,
                                 const std::vector<Vec2>& uv, std::vector<TriangleDistortion>* per_triangle) {
  ChartDistortion c;
  if (per_triangle) per_triangle->resize(faces.size());
  double sum_l2sq = 0, worst = 0;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const Triangle& t = faces[f];
    const TriangleDistortion d =
        triangle_distortion(xyz[t[0]], xyz[t[1]], xyz[t[2]], uv[t[0]], uv[t[1]], uv[t[2]]);
    if (per_triangle) (*per_triangle)[f] = d;
    c.area_3d += d.area_3d;
    c.area_2d += d.area_2d;
    if (d.area_3d <= 0) continue;
    if (d.flipped) {
      ++c.flipped;
      if (worst != std::numeric_limits<double>::infinity()) c.worst_triangle = f;
      worst = std::numeric_limits<double>::infinity();
      continue;
    }
    const double gmax = 1.0 / d.sigma_min, gmin = 1.0 / d.sigma_max;  // singular values of 2D→3D
    sum_l2sq += 0.5 * (gmax * gmax + gmin * gmin) * d.area_3d;
    if (gmax > worst) {
      worst = gmax;
      c.worst_triangle = f;
    }
  }
  c.area_ratio = c.area_3d > 0 ? c.area_2d / c.area_3d : 1;
  c.l2_stretch = c.flipped ? std::numeric_limits<double>::infinity()
                           : (c.area_3d > 0 ? std::sqrt(sum_l2sq / c.area_3d) : 1);
  c.linf_stretch = worst > 0 ? worst : 1;
  return c;
}

}  // namespace coverit
