// Simplification: reaches the face count, keeps closed meshes closed and manifold, keeps
// the boundary of open meshes and hard edges, respects a Hausdorff bound, reports the
// Hausdorff distance; the CGAL baseline runs on the same input.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/print/primitives.hpp"
#include "core/print/simplify.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;

namespace {
Mesh bunny_100mm() {
  LoadOptions lo;
  lo.size_mm = 100;
  return load_mesh(test::mesh_path("bunny.obj"), lo).mesh;
}

/// Boundary edges as position pairs (sorted), to compare meshes with other indices.
std::set<std::pair<std::array<double, 3>, std::array<double, 3>>> boundary(const Mesh& m) {
  std::map<std::pair<VertexIndex, VertexIndex>, int> directed;
  for (const Triangle& t : m.faces)
    for (int i = 0; i < 3; ++i) directed[{t[i], t[(i + 1) % 3]}]++;
  std::set<std::pair<std::array<double, 3>, std::array<double, 3>>> out;
  for (const auto& [e, n] : directed)
    if (!directed.count({e.second, e.first})) {
      std::array<double, 3> a{m.vertices[e.first].x, m.vertices[e.first].y, m.vertices[e.first].z};
      std::array<double, 3> b{m.vertices[e.second].x, m.vertices[e.second].y, m.vertices[e.second].z};
      out.insert({std::min(a, b), std::max(a, b)});
    }
  return out;
}
}  // namespace

TEST(Simplify, BunnyToAThousandFacesStaysClosedAndManifold) {
  const Mesh bunny = bunny_100mm();
  SimplifyOptions o;
  o.target_faces = 1000;
  const SimplifyResult r = simplify(bunny, o);
  EXPECT_TRUE(r.reached_target);
  EXPECT_LE(r.mesh.faces.size(), 1000u);
  EXPECT_GE(r.mesh.faces.size(), 998u);
  EXPECT_TRUE(r.report.closed);
  EXPECT_TRUE(r.report.manifold);
  EXPECT_TRUE(r.report.consistently_oriented);
  EXPECT_EQ(r.report.genus, 0);
  EXPECT_EQ(r.report.self_intersections.value_or(1), 0u);
  EXPECT_EQ(r.report.degenerate_faces, 0u);
  // Hausdorff reported and small: under 4 % of the 100 mm model (CGAL edge collapse: ~1.2 %).
  EXPECT_GT(r.hausdorff.max_mm(), 0);
  EXPECT_LT(r.hausdorff.max_mm(), 4.0);
  EXPECT_LT(r.hausdorff.mean_a_to_b_mm, 0.5);
}

TEST(Simplify, KeepsTheBoundaryOfAnOpenMesh) {
  Mesh s = icosphere(30, 4);
  // Open it: drop every face above z = 20 (a cap), leaving one boundary loop.
  std::vector<Triangle> kept;
  for (const Triangle& t : s.faces)
    if (s.vertices[t[0]].z < 20 || s.vertices[t[1]].z < 20 || s.vertices[t[2]].z < 20) kept.push_back(t);
  s.faces = kept;
  const auto before = boundary(s);
  ASSERT_FALSE(before.empty());
  SimplifyOptions o;
  o.target_faces = 600;
  const SimplifyResult r = simplify(s, o);
  EXPECT_LE(r.mesh.faces.size(), 600u);
  EXPECT_EQ(boundary(r.mesh), before);
  EXPECT_EQ(r.report.boundary_loops, 1u);
  EXPECT_TRUE(r.report.manifold);
  EXPECT_EQ(r.report.self_intersections.value_or(1), 0u);
}

TEST(Simplify, KeepsHardEdges) {
  const Mesh s = icosphere(30, 3);
  SimplifyOptions o;
  o.target_faces = 200;
  o.hard_edges = {{s.faces[0][0], s.faces[0][1]}, {s.faces[100][1], s.faces[100][2]}};
  const SimplifyResult r = simplify(s, o);
  auto has_edge = [&](Vec3 a, Vec3 b) {
    for (const Triangle& t : r.mesh.faces)
      for (int i = 0; i < 3; ++i)
        if (r.mesh.vertices[t[i]] == a && r.mesh.vertices[t[(i + 1) % 3]] == b) return true;
    return false;
  };
  for (const auto& e : o.hard_edges) {
    EXPECT_TRUE(has_edge(s.vertices[e[0]], s.vertices[e[1]]) || has_edge(s.vertices[e[1]], s.vertices[e[0]]));
  }
}

TEST(Simplify, HausdorffBoundStopsEarly) {
  const Mesh bunny = bunny_100mm();
  SimplifyOptions o;
  o.max_hausdorff_mm = 0.5;
  const SimplifyResult r = simplify(bunny, o);
  EXPECT_LT(r.mesh.faces.size(), bunny.faces.size() * 3 / 4);
  EXPECT_FALSE(r.reached_target && r.mesh.faces.size() < 100);
  EXPECT_LE(r.estimated_error_mm, 0.5);
  // The bound holds for the input's vertices; points inside its faces may exceed it a little.
  EXPECT_LE(r.hausdorff.a_to_b_mm, 0.6);
  EXPECT_TRUE(r.report.closed);
  EXPECT_TRUE(r.report.manifold);
}

TEST(Simplify, EdgeCollapseBaselineRunsOnTheSameInput) {
  const Mesh bunny = bunny_100mm();
  EdgeCollapseOptions o;
  o.target_faces = 1000;
  const SimplifyResult r = simplify_edge_collapse(bunny, o);
  EXPECT_LE(r.mesh.faces.size(), 1000u);
  EXPECT_TRUE(r.report.closed);
  EXPECT_GT(r.hausdorff.max_mm(), 0);
}

TEST(Simplify, BadOptionsNameTheOption) {
  const Mesh s = icosphere(10, 2);
  auto expect_names = [&](const SimplifyOptions& o, const char* field) {
    try {
      simplify(s, o);
      ADD_FAILURE() << field;
    } catch (const UserError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expect_names(SimplifyOptions{}, "target_faces");
  SimplifyOptions o;
  o.target_faces = 10;
  o.max_hausdorff_mm = -1;
  expect_names(o, "max_hausdorff_mm");
  o.max_hausdorff_mm = 0;
  o.max_normal_deviation_deg = 95;
  expect_names(o, "max_normal_deviation_deg");
  o.max_normal_deviation_deg = 45;
  o.hard_edges = {{0, 100000}};
  expect_names(o, "hard_edges");
}
