// Point-to-mesh distance with CGAL's AABB tree, and the inside/outside sign from
// angle-weighted pseudo-normals. The one file of core/print/ building an AABB tree.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/mesh/validate.hpp"
#include "core/print/detail/surface_distance.hpp"

namespace coverit::detail {

namespace {
using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;
using Tri = K::Triangle_3;
using TriIt = std::vector<Tri>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, TriIt>;
using Traits = CGAL::AABB_traits<K, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

Point to_point(const Vec3& v) { return {v.x, v.y, v.z}; }
Vec3 to_vec(const Point& p) { return {p.x(), p.y(), p.z()}; }

std::uint64_t edge_key(VertexIndex a, VertexIndex b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

/// Distance from p to the segment ab.
double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = squared_norm(ab);
  double s = l2 > 0 ? dot(p - a, ab) / l2 : 0.0;
  s = std::clamp(s, 0.0, 1.0);
  return norm(p - (a + ab * s));
}
}  // namespace

struct SurfaceDistance::Impl {
  std::vector<Tri> triangles;
  std::vector<std::size_t> face_of;   // triangle index → mesh face
  std::vector<Triangle> corners;      // triangle index → its vertex indices
  std::vector<Vec3> positions;
  std::vector<Vec3> face_normal;      // per triangle, unit
  std::vector<Vec3> vertex_normal;    // per vertex, angle-weighted (not normalized)
  std::unordered_map<std::uint64_t, Vec3> edge_normal;  // sum of the adjacent face normals
  std::vector<std::size_t> tri_of_face;  // mesh face → triangle index (or npos)
  std::vector<std::uint8_t> distrusted;  // per triangle: decide the sign by ray parity
  Tree tree;
};

SurfaceDistance::SurfaceDistance(const Mesh& m) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.positions = m.vertices;
  d.vertex_normal.assign(m.vertices.size(), Vec3{});
  d.tri_of_face.assign(m.faces.size(), static_cast<std::size_t>(-1));
  d.edge_normal.reserve(m.faces.size() * 2);
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    if (is_degenerate_face(m, f)) continue;
    const Triangle& t = m.faces[f];
    const Vec3 n = normalized(face_area_vector(m, f));
    d.tri_of_face[f] = d.triangles.size();
    d.triangles.emplace_back(to_point(m.vertices[t[0]]), to_point(m.vertices[t[1]]), to_point(m.vertices[t[2]]));
    d.face_of.push_back(f);
    d.corners.push_back(t);
    d.face_normal.push_back(n);
    for (int i = 0; i < 3; ++i) {
      const Vec3& p = m.vertices[t[i]];
      const Vec3 e1 = normalized(m.vertices[t[(i + 1) % 3]] - p);
      const Vec3 e2 = normalized(m.vertices[t[(i + 2) % 3]] - p);
      const double angle = std::acos(std::clamp(dot(e1, e2), -1.0, 1.0));
      d.vertex_normal[t[i]] += n * angle;
      d.edge_normal[edge_key(t[i], t[(i + 1) % 3])] += n;
    }
  }
  if (!d.triangles.empty()) {
    d.tree.insert(d.triangles.begin(), d.triangles.end());
    d.tree.build();
    d.tree.accelerate_distance_queries();
  }
}

SurfaceDistance::~SurfaceDistance() = default;

bool SurfaceDistance::empty() const { return impl_->triangles.empty(); }

void SurfaceDistance::distrust_faces(const std::vector<std::size_t>& faces) {
  Impl& d = *impl_;
  d.distrusted.assign(d.triangles.size(), 0);
  for (std::size_t f : faces)
    if (f < d.tri_of_face.size() && d.tri_of_face[f] != static_cast<std::size_t>(-1)) d.distrusted[d.tri_of_face[f]] = 1;
}

int SurfaceDistance::ray_side(const Vec3& p) const {
  const Impl& d = *impl_;
  // Directions away from the axes and from each other, so that rays rarely graze edges.
  static constexpr double kDir[3][3] = {{0.5773, 0.5917, 0.5628}, {-0.6209, 0.3441, 0.7043}, {0.2113, -0.8812, 0.4229}};
  int inside = 0;
  const Point o = to_point(p);
  for (const auto& dir : kDir) {
    const K::Ray_3 ray(o, K::Vector_3(dir[0], dir[1], dir[2]));
    if (d.tree.number_of_intersected_primitives(ray) % 2 == 1) ++inside;
  }
  return inside >= 2 ? -1 : 1;
}

SurfaceDistance::Hit SurfaceDistance::closest(const Vec3& p, Hint* hint) const {
  const Impl& d = *impl_;
  const Point q = to_point(p);
  Tree::Point_and_primitive_id pp;
  if (hint && hint->valid) {
    const TriIt it = d.triangles.begin() + static_cast<std::ptrdiff_t>(d.tri_of_face[hint->hit.face]);
    pp = d.tree.closest_point_and_primitive(q, Tree::Point_and_primitive_id(to_point(hint->hit.point), it));
  } else {
    pp = d.tree.closest_point_and_primitive(q);
  }
  Hit h;
  h.point = to_vec(pp.first);
  h.face = d.face_of[static_cast<std::size_t>(pp.second - d.triangles.begin())];
  h.distance = norm(p - h.point);
  if (hint) {
    hint->valid = true;
    hint->hit = h;
  }
  return h;
}

int SurfaceDistance::side(const Vec3& p, const Hit& hit) const {
  const Impl& d = *impl_;
  const std::size_t ti = d.tri_of_face[hit.face];
  if (!d.distrusted.empty() && d.distrusted[ti]) return hit.distance > 0 ? ray_side(p) : 0;
  const Triangle& t = d.corners[ti];
  const Vec3 a = d.positions[t[0]], b = d.positions[t[1]], c = d.positions[t[2]];
  const double scale = std::max({norm(b - a), norm(c - b), norm(a - c)});
  const double eps = 1e-7 * scale;
  const Vec3& x = hit.point;
  Vec3 n = d.face_normal[ti];
  // The feature the closest point lies on: a corner, an edge, or the face itself.
  bool found = false;
  for (int i = 0; i < 3 && !found; ++i)
    if (norm(x - d.positions[t[i]]) <= eps) {
      n = d.vertex_normal[t[i]];
      found = true;
    }
  for (int i = 0; i < 3 && !found; ++i)
    if (segment_distance(x, d.positions[t[i]], d.positions[t[(i + 1) % 3]]) <= eps) {
      const auto it = d.edge_normal.find(edge_key(t[i], t[(i + 1) % 3]));
      if (it != d.edge_normal.end()) n = it->second;
      found = true;
    }
  const double s = dot(p - x, n);
  return s > 0 ? 1 : (s < 0 ? -1 : 0);
}

double SurfaceDistance::signed_distance(const Vec3& p, Hint* hint, Hit* out) const {
  const Hit h = closest(p, hint);
  if (out) *out = h;
  return side(p, h) < 0 ? -h.distance : h.distance;
}

}  // namespace coverit::detail
