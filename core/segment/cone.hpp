#pragma once
// The developability proxy of a chart (D-Charts): a cone with unit axis N and half-angle
// θ. A face with unit normal n fits it with error F_dev = (N·n − cos θ)² (0 on the cone,
// unitless). Planes (θ = 0) and cylinders (θ = 90°) are cones too.
//
// Area-weighted least squares: for fixed N the best cos θ is N·n̄ (n̄ the area-weighted
// mean normal), so the error is NᵀMN with M the area-weighted covariance of the normals,
// and the best axis is M's eigenvector of the smallest eigenvalue: the fit is closed form
// from the running sums below, O(1) to update and refit as faces join or leave.
#include <array>

#include "core/common/vec3.hpp"

namespace coverit {

struct Cone {
  Vec3 axis{0, 0, 1};    ///< unit
  double cos_angle = 1;  ///< cos θ
  /// Area-weighted mean F_dev of the faces the cone was fitted to.
  double mean_error = 0;

  double error(const Vec3& n) const {
    const double d = dot(axis, n) - cos_angle;
    return d * d;
  }
};

/// Σa, Σa·n, Σa·n·nᵀ over a set of faces (a = area, n = unit normal).
struct ConeSums {
  double s0 = 0;
  Vec3 s1{};
  std::array<double, 6> s2{};  ///< xx, yy, zz, xy, xz, yz

  void add(const Vec3& n, double a) {
    s0 += a;
    s1 += n * a;
    s2[0] += a * n.x * n.x; s2[1] += a * n.y * n.y; s2[2] += a * n.z * n.z;
    s2[3] += a * n.x * n.y; s2[4] += a * n.x * n.z; s2[5] += a * n.y * n.z;
  }
  void add(const ConeSums& o) {
    s0 += o.s0;
    s1 += o.s1;
    for (int i = 0; i < 6; ++i) s2[i] += o.s2[i];
  }
};

/// Best cone for the sums. With no area, the cone of `fallback_normal` (a plane).
Cone fit_cone(const ConeSums& s, const Vec3& fallback_normal = {0, 0, 1});

}  // namespace coverit
