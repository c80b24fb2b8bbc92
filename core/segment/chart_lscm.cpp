// CGAL LSCM per chart. Only this file includes CGAL's parameterization headers.
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include "core/segment/chart_lscm.hpp"

namespace coverit {

namespace {
using K = CGAL::Simple_cartesian<double>;
using SM = CGAL::Surface_mesh<K::Point_3>;
namespace SMP = CGAL::Surface_mesh_parameterization;
}  // namespace

bool lscm_flatten(const Mesh& chart, std::vector<Uv>& uv, std::string& error) {
  SM sm;
  std::vector<SM::Vertex_index> vi;
  vi.reserve(chart.vertices.size());
  for (const Vec3& p : chart.vertices) vi.push_back(sm.add_vertex(K::Point_3(p.x, p.y, p.z)));
  for (const Triangle& t : chart.faces)
    if (sm.add_face(vi[t[0]], vi[t[1]], vi[t[2]]) == SM::null_face()) {
      error = "chart is not a manifold surface";
      return false;
    }
  const auto border = CGAL::Polygon_mesh_processing::longest_border(sm);
  if (border.first == SM::null_halfedge()) {
    error = "chart has no border";
    return false;
  }
  auto uvmap = sm.add_property_map<SM::Vertex_index, K::Point_2>("v:uv", K::Point_2(0, 0)).first;
  const SMP::Error_code err = SMP::parameterize(sm, SMP::LSCM_parameterizer_3<SM>(), border.first, uvmap);
  if (err != SMP::OK) {
    error = SMP::get_error_message(err);
    return false;
  }
  uv.resize(chart.vertices.size());
  for (std::size_t i = 0; i < vi.size(); ++i) uv[i] = {uvmap[vi[i]].x(), uvmap[vi[i]].y()};
  return true;
}

}  // namespace coverit
