// Ambient-occlusion visibility per face: the fraction of cosine-distributed hemisphere
// rays from the face centroid that leave the model (CGAL AABB tree, exact-enough
// inexact kernel). Only this file includes the CGAL AABB headers.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/common/progress.hpp"
#include "core/segment/face_graph.hpp"

namespace coverit {

namespace {
using K = CGAL::Simple_cartesian<double>;
using Tri = K::Triangle_3;
using Iterator = std::vector<Tri>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
}  // namespace

std::vector<double> compute_openness(const Mesh& mesh, const FaceGraph& g, int rays, const ProgressFn& progress) {
  std::vector<Tri> tris;
  tris.reserve(mesh.faces.size());
  auto P = [&](VertexIndex v) { return K::Point_3(mesh.vertices[v].x, mesh.vertices[v].y, mesh.vertices[v].z); };
  for (const Triangle& t : mesh.faces) tris.emplace_back(P(t[0]), P(t[1]), P(t[2]));
  Tree tree(tris.begin(), tris.end());
  tree.accelerate_distance_queries();
  const BoundingBox bb = bounding_box(mesh);
  const double eps = 1e-5 * norm(bb.size());
  const int n = std::max(1, rays);
  // Fixed cosine-weighted directions in the local frame (Fibonacci spiral on the disk).
  std::vector<Vec3> local(n);
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double r = std::sqrt((i + 0.5) / n);
    const double phi = golden * i;
    local[i] = {r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0, 1.0 - r * r))};
  }
  std::vector<double> open(g.num_faces(), 1.0);
  for (std::size_t f = 0; f < g.num_faces(); ++f) {
    if (f % 1024 == 0) report_progress(progress, "ambient occlusion", static_cast<double>(f) / g.num_faces());
    const Vec3 nz = g.normal[f];
    if (squared_norm(nz) == 0) continue;
    const Vec3 helper = std::abs(nz.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 tx = normalized(cross(helper, nz));
    const Vec3 ty = cross(nz, tx);
    const Vec3 o = g.centroid[f] + nz * eps;
    int free = 0;
    for (const Vec3& l : local) {
      const Vec3 d = tx * l.x + ty * l.y + nz * l.z;
      const K::Ray_3 ray(K::Point_3(o.x, o.y, o.z), K::Vector_3(d.x, d.y, d.z));
      if (!tree.do_intersect(ray)) ++free;
    }
    open[f] = static_cast<double>(free) / n;
  }
  report_progress(progress, "ambient occlusion", 1.0);
  return open;
}

}  // namespace coverit
