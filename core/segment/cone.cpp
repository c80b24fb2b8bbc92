#include "core/segment/cone.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace coverit {

Cone fit_cone(const ConeSums& s, const Vec3& fallback_normal) {
  Cone c;
  if (!(s.s0 > 0)) {
    c.axis = normalized(fallback_normal);
    if (squared_norm(c.axis) == 0) c.axis = {0, 0, 1};
    return c;
  }
  const Vec3 m = s.s1 / s.s0;  // mean normal
  Eigen::Matrix3d M;
  M(0, 0) = s.s2[0] / s.s0 - m.x * m.x;
  M(1, 1) = s.s2[1] / s.s0 - m.y * m.y;
  M(2, 2) = s.s2[2] / s.s0 - m.z * m.z;
  M(0, 1) = M(1, 0) = s.s2[3] / s.s0 - m.x * m.y;
  M(0, 2) = M(2, 0) = s.s2[4] / s.s0 - m.x * m.z;
  M(1, 2) = M(2, 1) = s.s2[5] / s.s0 - m.y * m.z;
  // Break ties towards the plane of the mean normal: among axes fitting equally well
  // (two faces fit a plane and a cylinder along their edge alike), prefer the plane.
  const Eigen::Matrix3d M0 = M;
  const double mn = norm(m);
  if (mn > 0) {
    const Eigen::Vector3d u(m.x / mn, m.y / mn, m.z / mn);
    M += 1e-9 * (Eigen::Matrix3d::Identity() - u * u.transpose());
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
  const Eigen::Vector3d v = es.eigenvectors().col(0);
  Vec3 axis{v.x(), v.y(), v.z()};
  axis = normalized(axis);
  // All normals (nearly) equal: the plane of the mean normal, not an arbitrary cylinder.
  if (squared_norm(axis) == 0 || es.eigenvalues()(2) < 1e-10) axis = normalized(m);
  // Orient the axis along the mean normal so that θ ≤ 90° (either sign is the same cone).
  if (dot(axis, m) < 0) axis = axis * -1.0;
  c.axis = axis;
  c.cos_angle = std::clamp(dot(axis, m), -1.0, 1.0);
  const Eigen::Vector3d a(axis.x, axis.y, axis.z);
  c.mean_error = std::max(0.0, static_cast<double>(a.dot(M0 * a)));
  return c;
}

}  // namespace coverit
