// CGAL ARAP parameterization of one chart (the only place this algorithm's headers are compiled).
#define CGAL_EIGEN3_ENABLED 1
// CGAL's triangulation code (used by ARAP's MVC post-processor) trips GCC's
// -Wnull-dereference at -O2 inside CGAL headers; not ours to fix.
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/ARAP_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include "core/flatten/cgal_param.hpp"

namespace coverit {
namespace {
using K = CGAL::Simple_cartesian<double>;
using SM = CGAL::Surface_mesh<K::Point_3>;
namespace SMP = CGAL::Surface_mesh_parameterization;
}  // namespace

CgalParamResult cgal_arap(const std::vector<Vec3>& xyz, const std::vector<Triangle>& faces, int iterations) {
  CgalParamResult r;
  SM sm;
  for (const Vec3& p : xyz) sm.add_vertex(K::Point_3(p.x, p.y, p.z));
  for (const Triangle& t : faces) {
    if (sm.add_face(SM::Vertex_index(t[0]), SM::Vertex_index(t[1]), SM::Vertex_index(t[2])) == SM::null_face()) {
      r.error = "chart is not a manifold surface (CGAL refused a face)";
      return r;
    }
  }
  SM::Halfedge_index border = SM::null_halfedge();
  for (SM::Halfedge_index h : sm.halfedges())
    if (sm.is_border(h)) {
      border = h;
      break;
    }
  if (border == SM::null_halfedge()) {
    r.error = "chart has no boundary";
    return r;
  }
  auto uvmap = sm.add_property_map<SM::Vertex_index, K::Point_2>("v:uv").first;
  using Border = SMP::Two_vertices_parameterizer_3<SM>;
  using Arap = SMP::ARAP_parameterizer_3<SM, Border>;
  Arap param(Border(), Arap::Solver_traits(), 1000.0, static_cast<unsigned>(iterations > 0 ? iterations : 1));
  const SMP::Error_code err = SMP::parameterize(sm, param, border, uvmap);
  if (err != SMP::OK) {
    r.error = std::string("CGAL ARAP failed: ") + SMP::get_error_message(err);
    return r;
  }
  r.uv.resize(xyz.size());
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    const K::Point_2& q = uvmap[SM::Vertex_index(static_cast<SM::size_type>(i))];
    r.uv[i] = {q.x(), q.y()};
  }
  r.ok = true;
  return r;
}

}  // namespace coverit
