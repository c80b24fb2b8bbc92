#include "core/mesh/mesh.hpp"

#include <algorithm>

namespace coverit {

BoundingBox bounding_box(const Mesh& m) {
  BoundingBox b;
  if (m.vertices.empty()) return b;
  b.min = b.max = m.vertices.front();
  for (const Vec3& v : m.vertices) {
    for (int i = 0; i < 3; ++i) {
      b.min[i] = std::min(b.min[i], v[i]);
      b.max[i] = std::max(b.max[i], v[i]);
    }
  }
  b.empty = false;
  return b;
}

Vec3 face_area_vector(const Mesh& m, std::size_t f) {
  const Triangle& t = m.faces[f];
  const Vec3& a = m.vertices[t[0]];
  return cross(m.vertices[t[1]] - a, m.vertices[t[2]] - a);
}

double face_area(const Mesh& m, std::size_t f) { return 0.5 * norm(face_area_vector(m, f)); }

double surface_area(const Mesh& m) {
  double a = 0;
  for (std::size_t f = 0; f < m.faces.size(); ++f) a += face_area(m, f);
  return a;
}

double signed_volume(const Mesh& m) {
  double v6 = 0;
  for (const Triangle& t : m.faces)
    v6 += dot(m.vertices[t[0]], cross(m.vertices[t[1]], m.vertices[t[2]]));
  return v6 / 6.0;
}

void scale(Mesh& m, double s) {
  for (Vec3& v : m.vertices) v = v * s;
}

}  // namespace coverit
