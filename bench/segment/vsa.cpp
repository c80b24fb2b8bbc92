// CGAL Variational Shape Approximation (L21) as the benchmark's baseline. Only this file
// includes the VSA headers.
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_approximation/approximate_triangle_mesh.h>

#include "bench/segment/vsa.hpp"

namespace coverit::bench {

std::vector<std::uint32_t> vsa_charts(const Mesh& m, std::size_t charts) {
  using K = CGAL::Simple_cartesian<double>;
  using SM = CGAL::Surface_mesh<K::Point_3>;
  SM sm;
  std::vector<SM::Vertex_index> vi;
  for (const Vec3& p : m.vertices) vi.push_back(sm.add_vertex(K::Point_3(p.x, p.y, p.z)));
  std::vector<SM::Face_index> fi;
  for (const Triangle& t : m.faces) fi.push_back(sm.add_face(vi[t[0]], vi[t[1]], vi[t[2]]));
  auto fpm = sm.add_property_map<SM::Face_index, std::size_t>("f:proxy", 0).first;
  CGAL::Surface_mesh_approximation::approximate_triangle_mesh(
      sm, CGAL::parameters::max_number_of_proxies(charts).face_proxy_map(fpm));
  std::vector<std::uint32_t> out(m.faces.size(), 0);
  for (std::size_t f = 0; f < fi.size(); ++f)
    out[f] = fi[f] == SM::null_face() ? 0 : static_cast<std::uint32_t>(fpm[fi[f]]);
  return out;
}

}  // namespace coverit::bench
