// Ray casting with CGAL's AABB tree (first intersection), for groove measurement.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <vector>

#include "core/mesh/validate.hpp"
#include "core/print/detail/ray_cast.hpp"

namespace coverit::detail {

namespace {
using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;
using Tri = K::Triangle_3;
using TriIt = std::vector<Tri>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, TriIt>;
using Traits = CGAL::AABB_traits<K, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;
}  // namespace

struct RayCaster::Impl {
  std::vector<Tri> triangles;
  Tree tree;
};

RayCaster::RayCaster(const Mesh& m) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.triangles.reserve(m.faces.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    if (is_degenerate_face(m, f)) continue;
    const Triangle& t = m.faces[f];
    auto p = [&](int i) { return Point(m.vertices[t[i]].x, m.vertices[t[i]].y, m.vertices[t[i]].z); };
    d.triangles.emplace_back(p(0), p(1), p(2));
  }
  if (!d.triangles.empty()) {
    d.tree.insert(d.triangles.begin(), d.triangles.end());
    d.tree.build();
  }
}

RayCaster::~RayCaster() = default;

std::optional<double> RayCaster::first_hit(const Vec3& o, const Vec3& dir, double max_distance) const {
  const Impl& d = *impl_;
  if (d.triangles.empty()) return std::nullopt;
  // A segment bounds the search (and avoids the ray's unbounded box).
  const Vec3 e = o + dir * max_distance;
  const K::Segment_3 seg(Point(o.x, o.y, o.z), Point(e.x, e.y, e.z));
  std::optional<double> best;
  std::vector<Tree::Intersection_and_primitive_id<K::Segment_3>::Type> hits;
  d.tree.all_intersections(seg, std::back_inserter(hits));
  for (const auto& h : hits) {
    double t = -1;
    if (const Point* hit = boost::get<Point>(&h.first)) {
      t = (hit->x() - o.x) * dir.x + (hit->y() - o.y) * dir.y + (hit->z() - o.z) * dir.z;
    } else if (const K::Segment_3* s = boost::get<K::Segment_3>(&h.first)) {
      for (const Point& p : {s->source(), s->target()}) {
        const double u = (p.x() - o.x) * dir.x + (p.y() - o.y) * dir.y + (p.z() - o.z) * dir.z;
        if (t < 0 || u < t) t = u;
      }
    }
    if (t >= 0 && (!best || t < *best)) best = t;
  }
  return best;
}

}  // namespace coverit::detail
