#pragma once
// Angle-weighted unit vertex normals (Thürmer and Wüthrich), for the print stages.
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/mesh/mesh.hpp"

namespace coverit::detail {

/// One unit normal per vertex (zero for vertices used by no non-degenerate face).
inline std::vector<Vec3> angle_weighted_normals(const Mesh& m) {
  std::vector<Vec3> n(m.vertices.size(), Vec3{});
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const Triangle& t = m.faces[f];
    const Vec3 fn = normalized(face_area_vector(m, f));
    if (squared_norm(fn) == 0) continue;
    for (int i = 0; i < 3; ++i) {
      const Vec3 e1 = normalized(m.vertices[t[(i + 1) % 3]] - m.vertices[t[i]]);
      const Vec3 e2 = normalized(m.vertices[t[(i + 2) % 3]] - m.vertices[t[i]]);
      n[t[i]] += fn * std::acos(std::clamp(dot(e1, e2), -1.0, 1.0));
    }
  }
  for (Vec3& v : n) v = normalized(v);
  return n;
}

}  // namespace coverit::detail
