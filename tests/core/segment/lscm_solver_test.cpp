// The segmentation's own LSCM gives CGAL's LSCM flattening (same pins, same energy) and
// refuses what cannot be flattened.
#include <gtest/gtest.h>

#include <cmath>

#include "core/mesh/mesh_io.hpp"
#include "core/segment/chart_lscm.hpp"
#include "core/segment/lscm_solver.hpp"
#include "core/segment/segment.hpp"
#include "tests/core/segment/shapes.hpp"
#include "tests/support/test_support.hpp"

namespace coverit {
namespace {

void expect_same_as_cgal(const Mesh& chart, const char* what) {
  std::vector<Uv> ours, theirs;
  std::string e1, e2;
  LscmSolver solver;
  ASSERT_TRUE(lscm_flatten(chart, theirs, e2)) << what << ": " << e2;
  ASSERT_TRUE(solver.flatten(chart, ours, e1)) << what << ": " << e1;
  ASSERT_EQ(ours.size(), theirs.size());
  double scale = 0, diff = 0;
  for (std::size_t v = 0; v < ours.size(); ++v) {
    scale = std::max(scale, std::hypot(theirs[v][0], theirs[v][1]));
    diff = std::max(diff, std::hypot(ours[v][0] - theirs[v][0], ours[v][1] - theirs[v][1]));
  }
  EXPECT_LT(diff, 1e-7 * std::max(1.0, scale)) << what;
  const StretchStats a = stretch(chart, ours), b = stretch(chart, theirs);
  EXPECT_NEAR(a.l2, b.l2, 1e-9) << what;
  EXPECT_NEAR(a.linf, b.linf, 1e-7) << what;
  EXPECT_EQ(a.flipped, b.flipped) << what;
}

TEST(LscmSolver, MatchesCgalLscmOnEveryBunnyChart) {
  LoadOptions lo;
  lo.size_mm = 100;
  const Mesh m = load_mesh(test::mesh_path("bunny.obj"), lo).mesh;
  const SegmentContext ctx = prepare_segmentation(m);
  SegmentOptions o;
  o.dev_tolerance = 0.02;
  const SegmentResult r = segment(ctx, {}, o);
  ASSERT_GE(r.charts.size(), 3u);
  for (std::uint32_t c = 0; c < r.charts.size(); ++c) {
    const ChartMesh cm = extract_chart(m, r.chart_of_face, c);
    expect_same_as_cgal(cm.mesh, ("bunny chart " + std::to_string(c)).c_str());
  }
}

TEST(LscmSolver, MatchesCgalOnACurvedPatchAndAFrustum) {
  // A quarter sphere strip (doubly curved: real distortion) and an open frustum cut open.
  const Mesh sphere = test::uv_sphere(20, 24, 12);
  std::vector<std::uint32_t> label(sphere.num_faces(), 1);
  for (std::uint32_t f = 0; f < sphere.num_faces(); ++f) {
    const Triangle& t = sphere.faces[f];
    const Vec3 c = (sphere.vertices[t[0]] + sphere.vertices[t[1]] + sphere.vertices[t[2]]) / 3.0;
    if (c.x > 0 && c.y > 0 && c.z > -10) label[f] = 0;
  }
  expect_same_as_cgal(extract_chart(sphere, label, 0).mesh, "sphere patch");
  Mesh frustum = test::tube(15, 6, 30, 32, 10);
  // Cut the annulus open: keep 31 of the 32 columns.
  std::vector<std::uint32_t> keep(frustum.num_faces(), 0);
  for (std::uint32_t f = 0; f < frustum.num_faces(); ++f) keep[f] = (f / 2) % 32 == 31 ? 1 : 0;
  expect_same_as_cgal(extract_chart(frustum, keep, 0).mesh, "frustum strip");
}

TEST(LscmSolver, FlatGridIsIsometric) {
  Mesh grid;
  const int n = 6;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) grid.vertices.push_back({3.0 * i + 0.4 * j, 2.0 * j, 0});
  auto v = [&](int i, int j) { return static_cast<VertexIndex>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      grid.faces.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      grid.faces.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  LscmSolver solver;
  std::vector<Uv> uv;
  std::string err;
  ASSERT_TRUE(solver.flatten(grid, uv, err)) << err;
  const StretchStats s = stretch(grid, uv);
  EXPECT_NEAR(s.l2, 1.0, 1e-9);
  EXPECT_NEAR(s.linf, 1.0, 1e-9);
  EXPECT_EQ(s.flipped, 0u);
}

TEST(LscmSolver, RefusesWhatCannotBeFlattened) {
  LscmSolver solver;
  std::vector<Uv> uv;
  std::string err;
  EXPECT_FALSE(solver.flatten(test::uv_sphere(10, 12, 6), uv, err));
  EXPECT_NE(err.find("border"), std::string::npos) << err;

  Mesh two;  // two triangles sharing nothing
  two.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}};
  two.faces = {{0, 1, 2}, {3, 4, 5}};
  EXPECT_FALSE(solver.flatten(two, uv, err));
  EXPECT_NE(err.find("connected"), std::string::npos) << err;

  Mesh fin;  // three triangles on one edge
  fin.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  fin.faces = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  EXPECT_FALSE(solver.flatten(fin, uv, err));
  EXPECT_NE(err.find("manifold"), std::string::npos) << err;

  Mesh flipped;  // two triangles whose orientations disagree across their edge
  flipped.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  flipped.faces = {{0, 1, 2}, {1, 2, 3}};
  EXPECT_FALSE(solver.flatten(flipped, uv, err));
  EXPECT_NE(err.find("oriented"), std::string::npos) << err;

  Mesh bad;
  bad.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  bad.faces = {{0, 1, 7}};
  EXPECT_FALSE(solver.flatten(bad, uv, err));
  // The solver is still usable after refusals.
  Mesh tri;
  tri.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 1, 1}, {2, 1, 1}};
  tri.faces = {{0, 1, 3}, {0, 3, 2}};
  ASSERT_TRUE(solver.flatten(tri, uv, err)) << err;
  EXPECT_NEAR(stretch(tri, uv).l2, 1.0, 1e-9);
}

}  // namespace
}  // namespace coverit
