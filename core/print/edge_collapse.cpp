// The baseline: CGAL's edge-collapse simplification (Lindstrom-Turk), boundary edges
// constrained so that it keeps the boundary as simplify() does. The one file of
// core/print/ using Surface_mesh_simplification.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Constrained_placement.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <chrono>
#include <vector>

#include "core/common/error.hpp"
#include "core/print/simplify.hpp"

namespace coverit {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SM = CGAL::Surface_mesh<K::Point_3>;
namespace SMS = CGAL::Surface_mesh_simplification;

/// Stops when the mesh has at most `target` faces.
struct FaceCountStop {
  std::size_t target;
  template <typename F, typename Profile>
  bool operator()(const F&, const Profile& profile, std::size_t, std::size_t) const {
    return profile.surface_mesh().number_of_faces() <= target;
  }
};

/// Border edges are constrained (never collapsed, end points never moved).
struct BorderIsConstrained {
  using key_type = SM::Edge_index;
  using value_type = bool;
  using reference = bool;
  using category = boost::readable_property_map_tag;
  const SM* sm;
  friend bool get(const BorderIsConstrained& m, const key_type& e) { return m.sm->is_border(e); }
};
}  // namespace

SimplifyResult simplify_edge_collapse(const Mesh& m, const EdgeCollapseOptions& o) {
  if (o.target_faces < 1) throw UserError("EdgeCollapseOptions.target_faces", 0, "must be at least 1");
  SimplifyResult r;
  r.input_faces = m.faces.size();
  SM sm;
  std::vector<SM::Vertex_index> vs;
  vs.reserve(m.vertices.size());
  for (const Vec3& p : m.vertices) vs.push_back(sm.add_vertex(K::Point_3(p.x, p.y, p.z)));
  for (const Triangle& t : m.faces)
    if (sm.add_face(vs[t[0]], vs[t[1]], vs[t[2]]) == SM::null_face())
      throw UserError("edge collapse needs a manifold, consistently oriented mesh");

  const auto t0 = std::chrono::steady_clock::now();
  const BorderIsConstrained constrained{&sm};
  SMS::Constrained_placement<SMS::LindstromTurk_placement<SM>, BorderIsConstrained> placement(constrained);
  const std::size_t before = sm.number_of_vertices();
  SMS::edge_collapse(sm, FaceCountStop{o.target_faces},
                     CGAL::parameters::edge_is_constrained_map(constrained)
                         .get_cost(SMS::LindstromTurk_cost<SM>())
                         .get_placement(placement));
  r.removed_vertices = before - sm.number_of_vertices();
  sm.collect_garbage();
  r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  std::vector<VertexIndex> index(sm.num_vertices());
  for (SM::Vertex_index v : sm.vertices()) {
    index[v] = VertexIndex(r.mesh.vertices.size());
    const K::Point_3& p = sm.point(v);
    r.mesh.vertices.push_back({p.x(), p.y(), p.z()});
  }
  for (SM::Face_index f : sm.faces()) {
    Triangle t;
    std::size_t i = 0;
    for (SM::Vertex_index v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (i < 3) t[i] = index[v];
      ++i;
    }
    r.mesh.faces.push_back(t);
  }
  r.reached_target = r.mesh.faces.size() <= o.target_faces;
  const auto t1 = std::chrono::steady_clock::now();
  if (o.measure_hausdorff) r.hausdorff = hausdorff_distance(m, r.mesh, o.hausdorff);
  ValidateOptions vo;
  vo.self_intersections = o.check_self_intersections;
  r.report = validate(r.mesh, vo);
  r.measure_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
  return r;
}

}  // namespace coverit
