#include "core/mesh/repair.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/mesh/validate.hpp"
#include "core/mesh/weld.hpp"
#include "tests/support/test_support.hpp"

namespace coverit {
namespace {

using test::tetrahedron;
using test::unit_cube;

MeshReport check(const Mesh& m) {
  ValidateOptions o;
  o.self_intersections = false;
  return validate(m, o);
}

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

/// Every face with its own three vertices, as an STL file stores it.
Mesh soup(const Mesh& m) {
  Mesh s;
  for (const Triangle& t : m.faces) {
    const auto base = static_cast<VertexIndex>(s.vertices.size());
    for (VertexIndex v : t) s.vertices.push_back(m.vertices[v]);
    s.faces.push_back({base, base + 1, base + 2});
  }
  return s;
}

Mesh torus(int n, int k) {
  Mesh m;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < k; ++j) {
      const double u = 2 * std::numbers::pi * i / n, v = 2 * std::numbers::pi * j / k;
      m.vertices.push_back({(3 + std::cos(v)) * std::cos(u), (3 + std::cos(v)) * std::sin(u), std::sin(v)});
    }
  auto id = [&](int i, int j) { return static_cast<VertexIndex>((i % n) * k + (j % k)); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < k; ++j) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

Mesh moebius(int n) {
  Mesh m;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    const Vec3 centre{3 * std::cos(t), 3 * std::sin(t), 0};
    const Vec3 across{std::cos(t / 2) * std::cos(t), std::cos(t / 2) * std::sin(t), std::sin(t / 2)};
    m.vertices.push_back(centre + across);
    m.vertices.push_back(centre - across);
  }
  for (int i = 0; i < n; ++i) {
    const auto top = static_cast<VertexIndex>(2 * i), bot = top + 1;
    VertexIndex next_top = top + 2, next_bot = top + 3;
    if (i == n - 1) {
      next_top = 1;
      next_bot = 0;
    }
    m.faces.push_back({top, bot, next_bot});
    m.faces.push_back({top, next_bot, next_top});
  }
  return m;
}

Mesh load_off(const std::string& name) {
  const auto path = test::mesh_path("cgal/" + name);
  return read_off(read_file_bytes(path), path.string()).mesh;
}

void expect_clean_closed(const Mesh& m, double volume) {
  const MeshReport r = check(m);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.manifold);
  EXPECT_TRUE(r.consistently_oriented);
  EXPECT_EQ(r.degenerate_faces, 0u);
  EXPECT_EQ(r.duplicate_faces, 0u);
  EXPECT_EQ(r.isolated_vertices, 0u);
  ASSERT_TRUE(r.volume_mm3.has_value());
  EXPECT_NEAR(*r.volume_mm3, volume, 1e-9 * std::max(1.0, std::abs(volume)));
}

// ---- weld_map / weld_vertices ----

TEST(Weld, ExactMergesOnlyEqualPositions) {
  const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 0, 0}, {1, 0, 1e-300}, {1, 0, 0}};
  std::size_t distinct = 0;
  const auto map = weld_map(p, 0, &distinct);
  EXPECT_EQ(distinct, 3u);
  EXPECT_EQ(map, (std::vector<VertexIndex>{0, 1, 0, 2, 1}));
}

TEST(Weld, NegativeZeroIsZero) {
  const std::vector<Vec3> p = {{0, 0, 0}, {-0.0, 0, -0.0}};
  std::size_t distinct = 0;
  weld_map(p, 0, &distinct);
  EXPECT_EQ(distinct, 1u);
}

TEST(Weld, ToleranceMergesIntoTheFirstWithoutChaining) {
  const double tol = 1e-3;
  // b is within tol of a; c is within tol of b but not of a; d is far.
  const std::vector<Vec3> p = {{5, 5, 5}, {5 + 0.6e-3, 5, 5}, {5 + 1.2e-3, 5, 5}, {7, 7, 7}, {5, 5, 5 + 0.5e-3}};
  std::size_t distinct = 0;
  const auto map = weld_map(p, tol, &distinct);
  EXPECT_EQ(distinct, 3u);
  EXPECT_EQ(map, (std::vector<VertexIndex>{0, 0, 1, 2, 0}));
}

TEST(Weld, NeighbouringCellsAreSearched) {
  // Points straddling a cell boundary (cell = tolerance) at negative coordinates too.
  const double tol = 0.1;
  const std::vector<Vec3> p = {{-0.0001, 0.1999, 0.3}, {0.0001, 0.2001, 0.3}, {-0.25, -0.35, -0.1}, {-0.2501, -0.3499, -0.1001}};
  std::size_t distinct = 0;
  const auto map = weld_map(p, tol, &distinct);
  EXPECT_EQ(distinct, 2u);
  EXPECT_EQ(map, (std::vector<VertexIndex>{0, 0, 1, 1}));
}

TEST(Weld, PrefersTheEarliestCandidate) {
  // Both 0 and 1 are representatives (1.5 tol apart); 2 is within tol of both.
  const std::vector<Vec3> p = {{0, 0, 0}, {1.5, 0, 0}, {0.75, 0, 0}};
  const auto map = weld_map(p, 1.0);
  EXPECT_EQ(map, (std::vector<VertexIndex>{0, 1, 0}));
}

TEST(Weld, ManyPointsOnAGrid) {
  // 40³ grid points, each duplicated with a tiny offset: exactly half are merged.
  std::vector<Vec3> p;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j)
      for (int k = 0; k < 40; ++k) p.push_back({i * 0.01, j * 0.01, k * 0.01});
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) p.push_back(p[i] + Vec3{1e-7, -1e-7, 1e-7});
  std::size_t distinct = 0;
  const auto map = weld_map(p, 1e-6, &distinct);
  EXPECT_EQ(distinct, n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(map[i], i);
    EXPECT_EQ(map[n + i], i);
  }
}

TEST(Weld, AgreesWithTheQuadraticDefinition) {
  // Clustered random points, many pairs near the tolerance, negative coordinates too.
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> centre(-0.05, 0.05), jitter(-0.0012, 0.0012);
  std::vector<Vec3> p;
  for (int c = 0; c < 300; ++c) {
    const Vec3 o{centre(rng), centre(rng), centre(rng)};
    for (int k = 0; k < 6; ++k) p.push_back(o + Vec3{jitter(rng), jitter(rng), jitter(rng)});
  }
  std::shuffle(p.begin(), p.end(), rng);
  for (double tol : {1e-3, 2.5e-3, 1e-2}) {
    // Reference: each point joins the earliest earlier representative closer than tol.
    std::vector<std::size_t> reps;
    std::vector<VertexIndex> expected(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      std::size_t k = 0;
      while (k < reps.size() && !(squared_norm(p[reps[k]] - p[i]) < tol * tol)) ++k;
      if (k == reps.size()) reps.push_back(i);
      expected[i] = static_cast<VertexIndex>(k);
    }
    std::size_t distinct = 0;
    EXPECT_EQ(weld_map(p, tol, &distinct), expected) << tol;
    EXPECT_EQ(distinct, reps.size()) << tol;
    EXPECT_LT(distinct, p.size()) << tol;
  }
}

TEST(Weld, WeldVerticesRemapsFacesAndKeepsFirstPosition) {
  Mesh s = soup(unit_cube());
  s.vertices[0] = s.vertices[0] + Vec3{1e-9, 0, 0};  // slightly off: still welded
  s.vertices.push_back({9, 9, 9});                 // isolated: kept (repair removes it)
  const Vec3 first = s.vertices[0];
  EXPECT_EQ(weld_vertices(s, 1e-6), 28u);
  EXPECT_EQ(s.vertices.size(), 9u);
  EXPECT_EQ(s.vertices[0], first);
  EXPECT_EQ(s.vertices.back(), (Vec3{9, 9, 9}));
  const MeshReport r = check(s);
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.genus, 0);
  EXPECT_EQ(r.isolated_vertices, 1u);
  Mesh c = unit_cube();
  EXPECT_EQ(weld_vertices(c, 1e-6), 0u);
  EXPECT_EQ(c, unit_cube());
}

// ---- repair ----

TEST(Repair, CleanMeshIsUnchanged) {
  const RepairResult r = repair(unit_cube());
  EXPECT_FALSE(r.changed());
  EXPECT_TRUE(r.actions.empty());
  EXPECT_EQ(r.mesh, unit_cube());
  EXPECT_EQ(r.flipped_faces, 0u);
  EXPECT_EQ(r.unorientable_components, 0u);
}

TEST(Repair, WeldsASoup) {
  const RepairResult r = repair(soup(unit_cube()));
  EXPECT_EQ(r.welded_vertices, 28u);
  ASSERT_EQ(r.actions.size(), 1u);
  EXPECT_EQ(r.actions[0], "welded 28 duplicate vertices (tolerance 1e-06 mm)");
  EXPECT_EQ(r.mesh.vertices.size(), 8u);
  expect_clean_closed(r.mesh, 1.0);
  EXPECT_EQ(check(r.mesh).genus, 0);
}

TEST(Repair, WeldToleranceIsRespected) {
  Mesh s = soup(unit_cube());
  s.vertices[0] = s.vertices[0] + Vec3{1e-4, 0, 0};
  RepairOptions o;
  EXPECT_EQ(repair(s, o).welded_vertices, 27u);  // 1e-4 is beyond 1e-6
  o.weld_tolerance_mm = 1e-3;
  const RepairResult r = repair(s, o);
  EXPECT_EQ(r.welded_vertices, 28u);
  EXPECT_EQ(r.actions[0], "welded 28 duplicate vertices (tolerance 0.001 mm)");
}

TEST(Repair, DropsDegenerateFaces) {
  Mesh m = unit_cube();
  m.vertices.push_back({0.5, 0, 0});
  m.faces.push_back({0, 0, 1});
  m.faces.push_back({0, 8, 1});
  const RepairResult r = repair(m);
  EXPECT_EQ(r.dropped_degenerate, 2u);
  EXPECT_EQ(r.removed_isolated, 1u);  // vertex 8 was only used by a dropped face
  EXPECT_EQ(r.mesh, unit_cube());
  ASSERT_EQ(r.actions.size(), 2u);
  EXPECT_EQ(r.actions[0], "dropped 2 degenerate faces");
  EXPECT_EQ(r.actions[1], "removed 1 isolated vertex");
}

TEST(Repair, WeldingCanMakeAFaceDegenerate) {
  Mesh m = unit_cube();
  m.vertices.push_back({1 + 1e-8, 0, 0});  // = vertex 1 within tolerance
  m.faces.push_back({0, 1, 8});
  const RepairResult r = repair(m);
  EXPECT_EQ(r.welded_vertices, 1u);
  EXPECT_EQ(r.dropped_degenerate, 1u);
  EXPECT_EQ(r.mesh, unit_cube());
}

TEST(Repair, DropsDuplicateFaces) {
  Mesh m = unit_cube();
  m.faces.push_back(m.faces[3]);
  m.faces.push_back({m.faces[7][2], m.faces[7][1], m.faces[7][0]});  // reversed copy
  const RepairResult r = repair(m);
  EXPECT_EQ(r.dropped_duplicates, 2u);
  EXPECT_EQ(r.mesh, unit_cube());  // the earlier copies are kept, in order
  ASSERT_EQ(r.actions.size(), 1u);
  EXPECT_EQ(r.actions[0], "dropped 2 duplicate faces");
}

TEST(Repair, OrientsOneFlippedFace) {
  Mesh m = unit_cube();
  std::swap(m.faces[4][1], m.faces[4][2]);
  ASSERT_EQ(check(m).orientation_conflicts, 3u);
  const RepairResult r = repair(m);
  EXPECT_EQ(r.flipped_faces, 1u);
  EXPECT_EQ(r.mesh, unit_cube());
  ASSERT_EQ(r.actions.size(), 1u);
  EXPECT_EQ(r.actions[0], "flipped 1 face so that neighbouring faces agree (1 component)");
}

TEST(Repair, OrientsAnOpenSurfaceByTheSmallerChange) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.faces = {{0, 3, 2}, {0, 1, 2}};  // the first is the odd one? Either way one flip.
  const RepairResult r = repair(m);
  EXPECT_EQ(r.flipped_faces, 1u);
  EXPECT_TRUE(check(r.mesh).consistently_oriented);
}

TEST(Repair, TurnsAnInwardCubeOutward) {
  const Mesh inward = reversed(unit_cube());
  ASSERT_LT(*check(inward).volume_mm3, 0);
  const RepairResult r = repair(inward);
  EXPECT_EQ(r.flipped_faces, 12u);
  EXPECT_EQ(r.mesh, unit_cube());
  expect_clean_closed(r.mesh, 1.0);
  ASSERT_EQ(r.actions.size(), 1u);
  EXPECT_EQ(r.actions[0], "turned 1 closed component outward (12 faces flipped)");
}

TEST(Repair, ScrambledOrientationsOfACube) {
  for (unsigned mask = 1; mask < (1u << 12); mask += 97) {
    Mesh m = unit_cube();
    for (std::size_t f = 0; f < 12; ++f)
      if (mask & (1u << f)) std::swap(m.faces[f][1], m.faces[f][2]);
    const RepairResult r = repair(m);
    EXPECT_EQ(r.mesh, unit_cube()) << mask;
    EXPECT_EQ(r.flipped_faces, static_cast<std::size_t>(std::popcount(mask))) << mask;
  }
}

TEST(Repair, EachComponentOnItsOwn) {
  // One cube outward, one inward, one inward tetrahedron: only the inward ones flip.
  const Mesh m = combined(combined(unit_cube(), reversed(unit_cube()), {3, 0, 0}), reversed(tetrahedron()), {0, 3, 0});
  const RepairResult r = repair(m);
  EXPECT_EQ(r.flipped_faces, 16u);
  expect_clean_closed(r.mesh, 2.0 + 1.0 / 6.0);
  EXPECT_EQ(r.actions.back(), "turned 2 closed components outward (16 faces flipped)");
}

TEST(Repair, OpenSurfacesAreNotTurnedOutward) {
  Mesh m = reversed(unit_cube());
  m.faces.pop_back();
  const RepairResult r = repair(m);
  EXPECT_EQ(r.flipped_faces, 0u);
  EXPECT_FALSE(r.changed());
}

TEST(Repair, InwardTorusKeepsItsGenus) {
  const RepairResult r = repair(reversed(torus(20, 10)));
  EXPECT_EQ(r.flipped_faces, 400u);
  const MeshReport v = check(r.mesh);
  EXPECT_EQ(v.genus, 1);
  ASSERT_TRUE(v.volume_mm3.has_value());
  EXPECT_GT(*v.volume_mm3, 0);
  EXPECT_EQ(r.mesh, torus(20, 10));
}

TEST(Repair, MoebiusStripIsLeftAlone) {
  const Mesh m = moebius(12);
  const RepairResult r = repair(m);
  EXPECT_EQ(r.unorientable_components, 1u);
  EXPECT_EQ(r.flipped_faces, 0u);
  EXPECT_EQ(r.mesh, m);
  EXPECT_FALSE(r.changed());
}

TEST(Repair, MoebiusNextToAFlippedCube) {
  Mesh cube = unit_cube();
  std::swap(cube.faces[0][1], cube.faces[0][2]);
  const Mesh m = combined(moebius(12), cube, {10, 0, 0});
  const RepairResult r = repair(m);
  EXPECT_EQ(r.unorientable_components, 1u);
  EXPECT_EQ(r.flipped_faces, 1u);
  EXPECT_EQ(r.mesh.faces[24][1], m.faces[24][2]);  // the cube's first face, flipped back
}

TEST(Repair, RemovesIsolatedVerticesAndRemaps) {
  Mesh m;
  m.vertices = {{9, 9, 9}, {0, 0, 0}, {8, 8, 8}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {7, 7, 7}};
  m.faces = {{1, 4, 3}, {1, 3, 5}, {3, 4, 5}, {1, 5, 4}};
  const RepairResult r = repair(m);
  EXPECT_EQ(r.removed_isolated, 3u);
  EXPECT_EQ(r.mesh, tetrahedron());
  ASSERT_EQ(r.actions.size(), 1u);
  EXPECT_EQ(r.actions[0], "removed 3 isolated vertices");
}

TEST(Repair, OptionsTurnStepsOff) {
  Mesh m = soup(reversed(unit_cube()));
  m.vertices.push_back({5, 5, 5});
  RepairOptions off;
  off.weld = off.drop_degenerate = off.drop_duplicates = off.orient = off.outward = off.remove_isolated = false;
  const RepairResult none = repair(m, off);
  EXPECT_FALSE(none.changed());
  EXPECT_EQ(none.mesh, m);

  RepairOptions weld_only = off;
  weld_only.weld = true;
  const RepairResult w = repair(m, weld_only);
  EXPECT_EQ(w.actions.size(), 1u);
  EXPECT_EQ(w.flipped_faces, 0u);
  EXPECT_NEAR(*check(w.mesh).volume_mm3, -1.0, 1e-12);

  RepairOptions no_outward;
  no_outward.outward = false;
  const RepairResult n = repair(m, no_outward);
  EXPECT_EQ(n.flipped_faces, 0u);
  EXPECT_NEAR(*check(n.mesh).volume_mm3, -1.0, 1e-12);

  // Outward without orient: a cube with conflicts is not touched.
  Mesh odd = reversed(unit_cube());
  std::swap(odd.faces[0][1], odd.faces[0][2]);
  RepairOptions outward_only = off;
  outward_only.outward = true;
  EXPECT_EQ(repair(odd, outward_only).mesh, odd);
  EXPECT_EQ(repair(reversed(unit_cube()), outward_only).mesh, unit_cube());
}

TEST(Repair, EverythingAtOnceInOrder) {
  // A soup of an inward cube with one face turned the other way, a duplicate face, a
  // degenerate face and an isolated vertex.
  Mesh m = soup(reversed(unit_cube()));
  std::swap(m.faces[5][1], m.faces[5][2]);
  m.faces.push_back(m.faces[2]);
  m.faces.push_back({0, 0, 3});
  m.vertices.push_back({4, 4, 4});
  const RepairResult r = repair(m);
  ASSERT_EQ(r.actions.size(), 6u);
  EXPECT_EQ(r.actions[0], "welded 28 duplicate vertices (tolerance 1e-06 mm)");
  EXPECT_EQ(r.actions[1], "dropped 1 degenerate face");
  EXPECT_EQ(r.actions[2], "dropped 1 duplicate face");
  EXPECT_EQ(r.actions[3], "flipped 1 face so that neighbouring faces agree (1 component)");
  EXPECT_EQ(r.actions[4], "turned 1 closed component outward (12 faces flipped)");
  EXPECT_EQ(r.actions[5], "removed 1 isolated vertex");
  EXPECT_EQ(r.welded_vertices, 28u);
  EXPECT_EQ(r.dropped_degenerate, 1u);
  EXPECT_EQ(r.dropped_duplicates, 1u);
  EXPECT_EQ(r.flipped_faces, 11u);  // net: face 5 was flipped twice
  EXPECT_EQ(r.removed_isolated, 1u);
  expect_clean_closed(r.mesh, 1.0);
  EXPECT_FALSE(repair(r.mesh).changed());  // idempotent
}

TEST(Repair, NonManifoldSheetsAreOrientedEachOnItsOwn) {
  // Three triangles on one edge, the third one reversed relative to the first.
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
  m.faces = {{0, 1, 2}, {1, 0, 3}, {1, 0, 4}};
  const RepairResult r = repair(m);
  EXPECT_EQ(r.unorientable_components, 0u);
  EXPECT_EQ(r.flipped_faces, 0u);  // no manifold edge joins them: nothing to agree on
  EXPECT_EQ(r.mesh, m);
}

TEST(Repair, BadIndexIsAnInternalError) {
  Mesh m = unit_cube();
  m.faces.push_back({0, 1, 8});
  EXPECT_THROW(repair(m), InternalError);
}

// ---- real meshes ----

TEST(RepairRealMeshes, ShuffledOrientations) {
  for (const char* name : {"cube-shuffled.off", "tet-shuffled.off", "blobby-shuffled.off"}) {
    const Mesh m = load_off(name);
    ASSERT_GT(check(m).orientation_conflicts, 0u) << name;
    const RepairResult r = repair(m);
    const MeshReport v = check(r.mesh);
    EXPECT_TRUE(v.consistently_oriented) << name;
    ASSERT_TRUE(v.volume_mm3.has_value()) << name;
    EXPECT_GT(*v.volume_mm3, 0) << name;
    EXPECT_GT(r.flipped_faces, 0u) << name;
  }
  // blobby-shuffled is blobby with its faces' orientations shuffled.
  EXPECT_NEAR(*check(repair(load_off("blobby-shuffled.off")).mesh).volume_mm3,
              *check(load_off("blobby.off")).volume_mm3, 1e-9);
}

TEST(RepairRealMeshes, InwardMeshesTurnOutward) {
  for (const char* name : {"beam.off", "tetrahedron.off", "ellipe0.003.off"}) {
    const Mesh m = load_off(name);
    const double before = *check(m).volume_mm3;
    ASSERT_LT(before, 0) << name;
    const RepairResult r = repair(m);
    EXPECT_EQ(r.flipped_faces, m.faces.size()) << name;
    EXPECT_NEAR(*check(r.mesh).volume_mm3, -before, 1e-12 * std::abs(before)) << name;
  }
}

TEST(RepairRealMeshes, GoodMeshesAreUnchanged) {
  for (const char* name : {"bunny00.off", "elephant.off", "lion.off"}) {
    const Mesh m = load_off(name);
    const RepairResult r = repair(m);
    EXPECT_FALSE(r.changed()) << name;
    EXPECT_EQ(r.mesh, m) << name;
  }
}

TEST(RepairRealMeshes, IsolatedVerticesOfCubeOuvert) {
  const Mesh m = load_off("cube-ouvert.off");
  const RepairResult r = repair(m);
  EXPECT_EQ(r.removed_isolated, 1u);
  EXPECT_EQ(r.mesh.vertices.size(), m.vertices.size() - 1);
  const MeshReport v = check(r.mesh);
  EXPECT_EQ(v.isolated_vertices, 0u);
  EXPECT_EQ(v.boundary_loops, 1u);
}

}  // namespace
}  // namespace coverit
