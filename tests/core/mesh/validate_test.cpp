#include "core/mesh/validate.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "tests/support/test_support.hpp"

namespace coverit {
namespace {

using test::tetrahedron;
using test::unit_cube;

ValidateOptions fast() {
  ValidateOptions o;
  o.self_intersections = false;
  return o;
}

/// Appends b to a, shifting b's vertices by `offset`.
Mesh combined(Mesh a, const Mesh& b, Vec3 offset = {}) {
  const auto base = static_cast<VertexIndex>(a.vertices.size());
  for (const Vec3& v : b.vertices) a.vertices.push_back(v + offset);
  for (Triangle t : b.faces) a.faces.push_back({t[0] + base, t[1] + base, t[2] + base});
  return a;
}

Mesh reversed(Mesh m) {
  for (Triangle& t : m.faces) std::swap(t[1], t[2]);
  return m;
}

/// A torus around z, radii R and r, n × k quads split into triangles, outward.
Mesh torus(int n, int k, double R = 3, double r = 1) {
  Mesh m;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < k; ++j) {
      const double u = 2 * std::numbers::pi * i / n, v = 2 * std::numbers::pi * j / k;
      m.vertices.push_back({(R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u),
                            r * std::sin(v)});
    }
  auto id = [&](int i, int j) { return static_cast<VertexIndex>((i % n) * k + (j % k)); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < k; ++j) {
      const VertexIndex a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      m.faces.push_back({a, b, c});
      m.faces.push_back({a, c, d});
    }
  return m;
}

/// A Möbius strip of n quads (2n triangles): the strip's two sides are one.
Mesh moebius(int n) {
  Mesh m;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    const Vec3 centre{3 * std::cos(t), 3 * std::sin(t), 0};
    const Vec3 across = Vec3{std::cos(t / 2) * std::cos(t), std::cos(t / 2) * std::sin(t), std::sin(t / 2)};
    m.vertices.push_back(centre + across);  // 2i: "top"
    m.vertices.push_back(centre - across);  // 2i+1: "bottom"
  }
  for (int i = 0; i < n; ++i) {
    const auto top = static_cast<VertexIndex>(2 * i), bot = static_cast<VertexIndex>(2 * i + 1);
    // After a full turn the top edge has become the bottom one.
    VertexIndex next_top = static_cast<VertexIndex>(2 * (i + 1)), next_bot = next_top + 1;
    if (i == n - 1) {
      next_top = 1;
      next_bot = 0;
    }
    m.faces.push_back({top, bot, next_bot});
    m.faces.push_back({top, next_bot, next_top});
  }
  return m;
}

Mesh two_triangles(Vec3 a, Vec3 b, Vec3 c, Vec3 d, Vec3 e, Vec3 f) {
  Mesh m;
  m.vertices = {a, b, c, d, e, f};
  m.faces = {{0, 1, 2}, {3, 4, 5}};
  return m;
}

Mesh load_off(const std::string& name) {
  const auto path = test::mesh_path("cgal/" + name);
  return read_off(read_file_bytes(path), path.string()).mesh;
}

// ---- closed, manifold, oriented ----

TEST(Validate, UnitCubeIsClosedGenusZero) {
  const MeshReport r = validate(unit_cube());
  EXPECT_EQ(r.vertices, 8u);
  EXPECT_EQ(r.faces, 12u);
  EXPECT_EQ(r.edges, 18u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.boundary_loops, 0u);
  EXPECT_EQ(r.non_manifold_edges, 0u);
  EXPECT_EQ(r.non_manifold_vertices, 0u);
  EXPECT_EQ(r.isolated_vertices, 0u);
  EXPECT_EQ(r.degenerate_faces, 0u);
  EXPECT_EQ(r.duplicate_faces, 0u);
  EXPECT_EQ(r.orientation_conflicts, 0u);
  EXPECT_TRUE(r.consistently_oriented);
  EXPECT_TRUE(r.orientable);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.manifold);
  ASSERT_TRUE(r.genus.has_value());
  EXPECT_EQ(*r.genus, 0);
  ASSERT_TRUE(r.self_intersections.has_value());
  EXPECT_EQ(*r.self_intersections, 0u);
  ASSERT_TRUE(r.volume_mm3.has_value());
  EXPECT_NEAR(*r.volume_mm3, 1.0, 1e-12);
  EXPECT_NEAR(r.area_mm2, 6.0, 1e-12);
  EXPECT_FALSE(r.bbox.empty);
  EXPECT_EQ(r.bbox.min, (Vec3{0, 0, 0}));
  EXPECT_EQ(r.bbox.max, (Vec3{1, 1, 1}));
}

TEST(Validate, TetrahedronCounts) {
  const MeshReport r = validate(tetrahedron());
  EXPECT_EQ(r.edges, 6u);
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.genus, 0);
  ASSERT_TRUE(r.volume_mm3.has_value());
  EXPECT_NEAR(*r.volume_mm3, 1.0 / 6.0, 1e-12);
}

TEST(Validate, SelfIntersectionsOffGivesNullopt) {
  EXPECT_FALSE(validate(unit_cube(), fast()).self_intersections.has_value());
}

TEST(Validate, EmptyMesh) {
  const MeshReport r = validate(Mesh{});
  EXPECT_EQ(r.faces, 0u);
  EXPECT_EQ(r.components, 0u);
  EXPECT_FALSE(r.closed);
  EXPECT_TRUE(r.bbox.empty);
  EXPECT_FALSE(r.volume_mm3.has_value());
  EXPECT_EQ(r.self_intersections, 0u);
}

TEST(Validate, TorusHasGenusOne) {
  const Mesh t = torus(24, 12);
  const MeshReport r = validate(t);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.manifold);
  EXPECT_TRUE(r.consistently_oriented);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.edges, 3u * 24 * 12);
  EXPECT_EQ(r.genus, 1);
  EXPECT_EQ(r.self_intersections, 0u);
  ASSERT_TRUE(r.volume_mm3.has_value());
  // 2π²Rr² for the smooth torus; the polyhedron is a little smaller.
  const double smooth = 2 * std::numbers::pi * std::numbers::pi * 3;
  EXPECT_GT(*r.volume_mm3, 0.9 * smooth);
  EXPECT_LT(*r.volume_mm3, smooth);
}

TEST(Validate, GenusSumsOverComponents) {
  const Mesh m = combined(combined(torus(16, 8), torus(16, 8), {10, 0, 0}), unit_cube(), {0, 10, 0});
  const MeshReport r = validate(m);
  EXPECT_EQ(r.components, 3u);
  EXPECT_EQ(r.genus, 2);
  EXPECT_TRUE(r.closed);
}

// ---- open meshes, components ----

TEST(Validate, OpenCubeHasOneBoundaryLoop) {
  Mesh m = unit_cube();
  m.faces.erase(m.faces.begin() + 2, m.faces.begin() + 4);  // the top square
  const MeshReport r = validate(m);
  EXPECT_FALSE(r.closed);
  EXPECT_EQ(r.boundary_edges, 4u);
  EXPECT_EQ(r.boundary_loops, 1u);
  EXPECT_EQ(r.edges, 17u);
  EXPECT_TRUE(r.manifold);
  EXPECT_EQ(r.genus, 0);  // a disc: χ = 1 = 2 − 2g − 1
  EXPECT_FALSE(r.volume_mm3.has_value());
}

TEST(Validate, CubeWithTwoHoles) {
  Mesh m = unit_cube();
  // Drop one triangle of the bottom and one of the top: two triangular holes.
  m.faces.erase(m.faces.begin() + 2);
  m.faces.erase(m.faces.begin() + 0);
  const MeshReport r = validate(m);
  EXPECT_EQ(r.boundary_edges, 6u);
  EXPECT_EQ(r.boundary_loops, 2u);
  EXPECT_EQ(r.genus, 0);  // an annulus
}

TEST(Validate, SingleTriangle) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 2}};
  const MeshReport r = validate(m);
  EXPECT_EQ(r.boundary_edges, 3u);
  EXPECT_EQ(r.boundary_loops, 1u);
  EXPECT_EQ(r.genus, 0);
  EXPECT_NEAR(r.area_mm2, 0.5, 1e-15);
}

TEST(Validate, TwoCubesAreTwoComponents) {
  const MeshReport r = validate(combined(unit_cube(), unit_cube(), {2, 0, 0}));
  EXPECT_EQ(r.components, 2u);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.manifold);
  EXPECT_EQ(r.genus, 0);
  ASSERT_TRUE(r.volume_mm3.has_value());
  EXPECT_NEAR(*r.volume_mm3, 2.0, 1e-12);
  EXPECT_EQ(r.self_intersections, 0u);
  EXPECT_EQ(r.bbox.max, (Vec3{3, 1, 1}));
}

// ---- non-manifold ----

TEST(Validate, ThreeFacesOnAnEdgeIsNonManifold) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
  m.faces = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  const MeshReport r = validate(m);
  EXPECT_EQ(r.non_manifold_edges, 1u);
  EXPECT_FALSE(r.manifold);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.edges, 7u);
  EXPECT_EQ(r.boundary_edges, 6u);
  // Around 0 and 1 the three faces meet only through the non-manifold edge: three fans.
  EXPECT_EQ(r.non_manifold_vertices, 2u);
  EXPECT_FALSE(r.genus.has_value());
}

TEST(Validate, CubeWithAFinIsNonManifoldAndHasNoVolume) {
  Mesh m = unit_cube();
  m.vertices.push_back({0.5, -1, -1});
  m.faces.push_back({0, 1, 8});  // a fin on the edge 0–1
  const MeshReport r = validate(m);
  EXPECT_EQ(r.non_manifold_edges, 1u);
  EXPECT_FALSE(r.manifold);
  EXPECT_FALSE(r.closed);
  EXPECT_EQ(r.boundary_edges, 2u);
  EXPECT_FALSE(r.volume_mm3.has_value());
  EXPECT_FALSE(r.genus.has_value());
}

TEST(Validate, BowTieVertexIsNonManifold) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  m.faces = {{0, 1, 2}, {0, 3, 4}};
  const MeshReport r = validate(m);
  EXPECT_EQ(r.non_manifold_vertices, 1u);
  EXPECT_EQ(r.non_manifold_edges, 0u);
  EXPECT_FALSE(r.manifold);
  EXPECT_EQ(r.components, 2u);  // connected through a vertex only, not an edge
  EXPECT_EQ(r.boundary_loops, 2u);
  EXPECT_FALSE(r.genus.has_value());
  EXPECT_EQ(r.self_intersections, 0u);
}

TEST(Validate, TwoCubesSharingAVertex) {
  const MeshReport r = validate(combined(unit_cube(), unit_cube(), {1, 1, 1}));
  // Separate vertices at the same position are not shared: still manifold.
  EXPECT_TRUE(r.manifold);
  EXPECT_EQ(r.components, 2u);

  // Now make the corner one vertex (6 of the first cube = 0 of the second).
  Mesh m = combined(unit_cube(), unit_cube(), {1, 1, 1});
  for (Triangle& t : m.faces)
    for (VertexIndex& v : t)
      if (v == 8) v = 6;
  const MeshReport s = validate(m);
  EXPECT_EQ(s.non_manifold_vertices, 1u);
  EXPECT_EQ(s.isolated_vertices, 1u);  // the old vertex 8
  EXPECT_TRUE(s.closed);
  EXPECT_FALSE(s.manifold);
  EXPECT_FALSE(s.volume_mm3.has_value());
  EXPECT_EQ(s.self_intersections, 0u);  // they touch in their shared vertex only
}

TEST(Validate, ClosedFanAroundAVertexIsManifold) {
  // An octahedron: every vertex has one closed fan of four faces.
  Mesh m;
  m.vertices = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.faces = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  const MeshReport r = validate(m);
  EXPECT_TRUE(r.manifold);
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.edges, 12u);
  EXPECT_EQ(r.genus, 0);
  ASSERT_TRUE(r.volume_mm3.has_value());
  EXPECT_NEAR(*r.volume_mm3, 4.0 / 3.0, 1e-12);
}

// ---- orientation ----

TEST(Validate, OneFlippedFaceInASquareIsOneConflict) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 2}, {0, 3, 2}};  // the second should be {0, 2, 3}
  const MeshReport r = validate(m);
  EXPECT_EQ(r.orientation_conflicts, 1u);
  EXPECT_FALSE(r.consistently_oriented);
  EXPECT_TRUE(r.orientable);
  EXPECT_EQ(r.genus, 0);
  EXPECT_EQ(r.boundary_loops, 1u);
}

TEST(Validate, FlippedFaceInACube) {
  Mesh m = unit_cube();
  std::swap(m.faces[0][1], m.faces[0][2]);
  const MeshReport r = validate(m);
  EXPECT_EQ(r.orientation_conflicts, 3u);  // each of its edges
  EXPECT_FALSE(r.consistently_oriented);
  EXPECT_TRUE(r.orientable);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.manifold);
  EXPECT_EQ(r.genus, 0);
  EXPECT_FALSE(r.volume_mm3.has_value());
}

TEST(Validate, InwardCubeHasNegativeVolume) {
  const MeshReport r = validate(reversed(unit_cube()));
  EXPECT_TRUE(r.consistently_oriented);
  ASSERT_TRUE(r.volume_mm3.has_value());
  EXPECT_NEAR(*r.volume_mm3, -1.0, 1e-12);
}

TEST(Validate, MoebiusStripIsNotOrientable) {
  const MeshReport r = validate(moebius(12));
  EXPECT_FALSE(r.orientable);
  EXPECT_FALSE(r.consistently_oriented);
  EXPECT_GE(r.orientation_conflicts, 1u);
  EXPECT_TRUE(r.manifold);
  EXPECT_FALSE(r.closed);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.boundary_loops, 1u);  // a Möbius strip has a single boundary curve
  EXPECT_EQ(r.boundary_edges, 24u);
  EXPECT_FALSE(r.genus.has_value());
  EXPECT_EQ(r.self_intersections, 0u);
}

// ---- defects ----

TEST(Validate, DuplicateFaces) {
  Mesh m = unit_cube();
  m.faces.push_back(m.faces[0]);
  m.faces.push_back({m.faces[5][0], m.faces[5][2], m.faces[5][1]});  // reversed copy
  const MeshReport r = validate(m);
  EXPECT_EQ(r.duplicate_faces, 2u);
  EXPECT_GT(r.non_manifold_edges, 0u);
  EXPECT_FALSE(r.manifold);
  EXPECT_EQ(r.self_intersections, 0u);  // a copy is a duplicate, not an intersection
}

TEST(Validate, DegenerateFaces) {
  Mesh m = unit_cube();
  m.vertices.push_back({0.5, 0, 0});  // 8: on the edge 0–1
  m.vertices.push_back({0, 0, 0});    // 9: the position of 0 again
  m.faces.push_back({0, 0, 1});       // repeated index
  m.faces.push_back({0, 8, 1});       // collinear corners
  m.faces.push_back({0, 9, 9});       // repeated index
  m.faces.push_back({0, 9, 4});       // two corners at one position
  const MeshReport r = validate(m);
  EXPECT_EQ(r.degenerate_faces, 4u);
  EXPECT_TRUE(is_degenerate_face(m, 12));
  EXPECT_TRUE(is_degenerate_face(m, 13));
  EXPECT_TRUE(is_degenerate_face(m, 15));
  for (std::size_t f = 0; f < 12; ++f) EXPECT_FALSE(is_degenerate_face(m, f)) << f;
  EXPECT_EQ(r.duplicate_faces, 0u);
}

TEST(Validate, DegenerateThresholdIsRelative) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1000, 0, 0}, {500, 1e-6, 0}};  // area 5e-4, longest² 1e6
  m.faces = {{0, 1, 2}};
  EXPECT_FALSE(is_degenerate_face(m, 0, 1e-12));
  EXPECT_TRUE(is_degenerate_face(m, 0, 1e-9));
  // Scale does not matter.
  scale(m, 1e-3);
  EXPECT_FALSE(is_degenerate_face(m, 0, 1e-12));
  EXPECT_TRUE(is_degenerate_face(m, 0, 1e-9));
}

TEST(Validate, FacesRepeatingAVertexTakeNoPartInTopology) {
  Mesh m = unit_cube();
  m.faces.push_back({0, 0, 1});
  const MeshReport r = validate(m);
  EXPECT_EQ(r.degenerate_faces, 1u);
  EXPECT_EQ(r.edges, 18u);
  EXPECT_TRUE(r.manifold);
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.genus, 0);
}

TEST(Validate, IsolatedVertices) {
  Mesh m = unit_cube();
  m.vertices.push_back({5, 5, 5});
  m.vertices.push_back({-1, 0, 0});
  const MeshReport r = validate(m);
  EXPECT_EQ(r.isolated_vertices, 2u);
  EXPECT_TRUE(r.manifold);  // isolated vertices have no fan at all
  EXPECT_EQ(r.genus, 0);
  EXPECT_EQ(r.bbox.max, (Vec3{5, 5, 5}));
  EXPECT_EQ(r.bbox.min, (Vec3{-1, 0, 0}));
}

TEST(Validate, BadIndexIsAnInternalError) {
  Mesh m = unit_cube();
  m.faces.push_back({0, 1, 42});
  EXPECT_THROW(validate(m), InternalError);
}

// ---- self-intersections ----

TEST(SelfIntersections, TwoCrossingTriangles) {
  const Mesh m = two_triangles({0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, -1}, {0.5, 0.5, 1}, {3, 3, 0.2});
  const auto pairs = self_intersecting_pairs(m);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0], (std::pair<std::size_t, std::size_t>{0, 1}));
  EXPECT_EQ(validate(m).self_intersections, 1u);
}

TEST(SelfIntersections, SeparateTrianglesWithOverlappingBoxes) {
  const Mesh m = two_triangles({0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {1.5, 1.5, -1}, {1.5, 1.5, 1}, {3, 3, 0});
  EXPECT_TRUE(self_intersecting_pairs(m).empty());
}

TEST(SelfIntersections, TouchingAtAPointWithoutSharingAVertexCounts) {
  // The corner of the second lies on the first, but is a vertex of its own.
  const Mesh m = two_triangles({0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, 0}, {0.5, 0.5, 1}, {1, 1, 1});
  EXPECT_EQ(self_intersecting_pairs(m).size(), 1u);
}

TEST(SelfIntersections, TwoOverlappingCubes) {
  const Mesh m = combined(unit_cube(), unit_cube(), {0.5, 0.3, 0.2});
  const MeshReport r = validate(m);
  ASSERT_TRUE(r.self_intersections.has_value());
  EXPECT_GT(*r.self_intersections, 0u);
  for (auto [i, j] : self_intersecting_pairs(m)) {
    EXPECT_LT(i, j);
    EXPECT_LT(i, 12u);   // every pair has a face of each cube
    EXPECT_GE(j, 12u);
  }
  EXPECT_EQ(self_intersecting_pairs(m, 2).size(), 2u);
}

TEST(SelfIntersections, SharedEdgeFoldedFlatIntersects) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.3, 0.5, 0}};
  m.faces = {{0, 1, 2}, {1, 0, 3}};  // the second folded back onto the first
  EXPECT_EQ(self_intersecting_pairs(m).size(), 1u);
}

TEST(SelfIntersections, SharedEdgeFlatOrDihedralDoesNotIntersect) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0.2, 0.01}};
  m.faces = {{0, 1, 2}, {1, 0, 3}};  // flat, on opposite sides of the edge
  EXPECT_TRUE(self_intersecting_pairs(m).empty());
  m.faces = {{0, 1, 2}, {1, 0, 4}};  // a very sharp but proper dihedral
  EXPECT_TRUE(self_intersecting_pairs(m).empty());
}

TEST(SelfIntersections, SharedVertex) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, -1}, {0.5, 0.5, 1}, {-1, -1, 1}};
  m.faces = {{0, 1, 2}, {0, 3, 4}};  // the second pierces the first away from vertex 0
  EXPECT_EQ(self_intersecting_pairs(m).size(), 1u);
  m.faces = {{0, 1, 2}, {0, 4, 5}};  // only vertex 0 in common
  EXPECT_TRUE(self_intersecting_pairs(m).empty());
  // Coplanar, sharing vertex 0, the second inside the first's corner.
  m.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.1, 0}, {0.1, 0.5, 0}};
  m.faces = {{0, 1, 2}, {0, 3, 4}};
  EXPECT_EQ(self_intersecting_pairs(m).size(), 1u);
  // Coplanar, sharing vertex 0, on opposite sides.
  m.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {-2, 0, 0}, {0, -2, 0}};
  m.faces = {{0, 1, 2}, {0, 3, 4}};
  EXPECT_TRUE(self_intersecting_pairs(m).empty());
}

TEST(SelfIntersections, DegenerateFacesAreSkipped) {
  Mesh m = unit_cube();
  m.vertices.push_back({0.5, 0.5, -1});
  m.vertices.push_back({0.5, 0.5, 2});
  m.faces.push_back({8, 9, 8});  // a needle through the cube, but degenerate
  EXPECT_TRUE(self_intersecting_pairs(m).empty());
}

TEST(SelfIntersections, TorusHasNone) {
  EXPECT_TRUE(self_intersecting_pairs(torus(64, 32)).empty());
}

// ---- progress ----

TEST(Validate, ReportsProgressAndCancels) {
  int calls = 0;
  double last = -1;
  bool monotone = true;
  ValidateOptions o;
  o.progress = [&](std::string_view, double f) {
    ++calls;
    if (f < last || f < 0 || f > 1) monotone = false;
    last = f;
    return true;
  };
  validate(torus(32, 16), o);
  EXPECT_GT(calls, 2);
  EXPECT_TRUE(monotone);
  EXPECT_EQ(last, 1.0);

  ValidateOptions stop;
  stop.progress = [](std::string_view, double f) { return f < 0.5; };
  EXPECT_THROW(validate(torus(32, 16), stop), Cancelled);
}

TEST(SelfIntersections, CancelsThroughProgress) {
  const Mesh m = torus(256, 128);  // enough candidate pairs for a report inside the scan
  int inside = 0;
  auto fn = [&](std::string_view stage, double f) {
    EXPECT_EQ(stage, "self-intersections");
    if (f > 0 && f < 1) ++inside;
    return f == 0;
  };
  EXPECT_THROW(self_intersecting_pairs(m, 0, fn), Cancelled);
  EXPECT_EQ(inside, 1);
}

// ---- scale ----

TEST(Validate, LargeTorusHasGenusOne) {
  const Mesh m = torus(500, 200);  // 200k faces; speed is measured in bench/, not here
  const MeshReport r = validate(m, fast());
  EXPECT_EQ(r.faces, 200000u);
  EXPECT_EQ(r.genus, 1);
  EXPECT_TRUE(r.closed);
}

// ---- real meshes (data/meshes/cgal) ----

struct Timed {
  MeshReport report;
  double ms;
};
Timed timed_validate(const Mesh& m, const ValidateOptions& o = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  MeshReport r = validate(m, o);
  return {r, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count()};
}

TEST(ValidateRealMeshes, Bunny) {
  const Mesh m = load_off("bunny00.off");
  const Timed t = timed_validate(m);
  const MeshReport& r = t.report;
  RecordProperty("validate_bunny00_ms", std::to_string(t.ms));
  std::cout << "bunny00.off: validate with self-intersections " << t.ms << " ms\n";
  EXPECT_EQ(r.faces, 75408u);
  EXPECT_EQ(r.vertices, 37706u);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.manifold);
  EXPECT_TRUE(r.consistently_oriented);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.genus, 0);
  EXPECT_EQ(r.self_intersections, 0u);
  ASSERT_TRUE(r.volume_mm3.has_value());
  EXPECT_GT(*r.volume_mm3, 0);
  // Timing is bench_mesh_load's business (no limits in unit tests); print it only.
  const Timed quick = timed_validate(m, fast());
  std::cout << "bunny00.off: validate without self-intersections " << quick.ms << " ms\n";
  EXPECT_EQ(quick.report.self_intersections, std::nullopt);
}

TEST(ValidateRealMeshes, ElephantHasGenusThree) {
  const MeshReport r = validate(load_off("elephant.off"));
  EXPECT_EQ(r.faces, 5558u);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.manifold);
  EXPECT_TRUE(r.orientable);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.genus, 3);
}

TEST(ValidateRealMeshes, LionIsOpen) {
  const MeshReport r = validate(load_off("lion.off"));
  EXPECT_FALSE(r.closed);
  EXPECT_GT(r.boundary_edges, 0u);
  EXPECT_GT(r.boundary_loops, 0u);
  EXPECT_FALSE(r.volume_mm3.has_value());
}

struct Expected {
  const char* name;
  std::size_t components;
  std::size_t boundary_loops;
  bool closed;
  std::optional<int> genus;
};

TEST(ValidateRealMeshes, TopologyOfKnownMeshes) {
  // Closed surfaces of known genus, open ones with their holes, several components.
  const Expected table[] = {
      {"3torus.off", 1, 0, true, 3},
      {"double-torus-example.off", 1, 0, true, 2},
      {"eight.off", 1, 0, true, 2},
      {"knot1.off", 1, 0, true, 1},
      {"knot2.off", 2, 0, true, 2},          // two linked tori
      {"turbine.off", 1, 0, true, 11},
      {"double-torus-3-holes.off", 1, 3, false, 2},
      {"cube-ouvert.off", 1, 1, false, 0},
      {"blobby_3cc.off", 3, 4, false, 0},
      {"elephant-with-holes.off", 1, 106, false, 3},
      {"triangular_hole.off", 1, 2, false, 0},  // an annulus
      {"polygon_mesh.off", 1, 14, false, std::nullopt},  // 2 non-manifold vertices
  };
  for (const Expected& e : table) {
    const MeshReport r = validate(load_off(e.name), fast());
    EXPECT_EQ(r.components, e.components) << e.name;
    EXPECT_EQ(r.boundary_loops, e.boundary_loops) << e.name;
    EXPECT_EQ(r.closed, e.closed) << e.name;
    EXPECT_EQ(r.genus, e.genus) << e.name;
  }
}

TEST(ValidateRealMeshes, ShuffledOrientationIsOrientable) {
  const MeshReport r = validate(load_off("blobby-shuffled.off"), fast());
  EXPECT_GT(r.orientation_conflicts, 0u);
  EXPECT_TRUE(r.orientable);
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.genus, 0);
  EXPECT_FALSE(r.volume_mm3.has_value());
}

TEST(ValidateRealMeshes, SelfIntersectionsAgreeWithCgalPmp) {
  // Counts measured with CGAL::Polygon_mesh_processing::self_intersections on the same
  // files read as CGAL Surface_mesh (triangle meshes without degenerate faces).
  const std::pair<const char*, std::size_t> table[] = {
      {"tetra_intersected_by_triangle.off", 1}, {"bull.off", 3},   {"elk.off", 7},
      {"camel.off", 20},                        {"cow.off", 101},  {"bones.off", 366},
      {"ChineseDragon-10kv.off", 38},           {"armadillo.off", 0},
  };
  for (const auto& [name, count] : table)
    EXPECT_EQ(self_intersecting_pairs(load_off(name)).size(), count) << name;
}

}  // namespace
}  // namespace coverit
