// Segmentation invariants on real and made-in-code meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "core/mesh/mesh_io.hpp"
#include "core/segment/chart_lscm.hpp"
#include "core/segment/segment.hpp"
#include "tests/core/segment/shapes.hpp"
#include "tests/support/test_support.hpp"

namespace coverit {
namespace {

Mesh bunny() {
  LoadOptions lo;
  lo.size_mm = 100;
  return load_mesh(test::mesh_path("bunny.obj"), lo).mesh;
}

void expect_partition(const Mesh& m, const SegmentContext& ctx, const SegmentResult& r) {
  ASSERT_EQ(r.chart_of_face.size(), m.num_faces());
  std::size_t total = 0;
  for (const ChartInfo& c : r.charts) total += c.faces;
  EXPECT_EQ(total, m.num_faces());  // every face in exactly one chart
  for (std::uint32_t c : r.chart_of_face) ASSERT_LT(c, r.charts.size());
  const auto topo = chart_topology(m, ctx.graph, r.chart_of_face, r.charts.size());
  for (std::size_t c = 0; c < topo.size(); ++c) {
    EXPECT_TRUE(topo[c].connected) << "chart " << c;
    EXPECT_TRUE(topo[c].disk()) << "chart " << c << ": " << topo[c].boundary_loops << " loops, chi "
                                << topo[c].euler_characteristic;
  }
}

/// Checks that no chart crosses a hard edge of the user seams; returns the hard edges seen
/// (each from both sides).
std::size_t expect_seams_not_crossed(const Mesh& m, const SegmentContext& ctx, const SegmentConstraints& c,
                                     const SegmentResult& r) {
  const std::vector<char> hard = hard_edges(m, ctx.graph, c.seams, 0);
  std::size_t n_hard = 0;
  for (std::uint32_t f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      if (!hard[3 * f + k]) continue;
      ++n_hard;
      const std::uint32_t n = ctx.graph.neighbour[f][k];
      EXPECT_NE(n, kNoFace);
      if (n != kNoFace) {
        EXPECT_NE(r.chart_of_face[f], r.chart_of_face[n]) << "seam crossed between faces " << f << " and " << n;
      }
    }
  return n_hard;
}

/// Felt-like options: τ 0.03, per-chart LSCM stretch 1.025.
SegmentOptions felt_like() {
  SegmentOptions o;
  o.dev_tolerance = 0.03;
  o.max_chart_stretch = 1.025;
  return o;
}

TEST(Segment, BunnyChartsPartitionIntoDisks) {
  const Mesh m = bunny();
  const SegmentContext ctx = prepare_segmentation(m);
  const SegmentResult r = segment(ctx);
  expect_partition(m, ctx, r);
  EXPECT_GE(r.charts.size(), 2u);
  EXPECT_LT(r.charts.size(), 200u);
}

TEST(Segment, UserSeedOwnsItsFaceAndUserSeamIsNeverCrossed) {
  const Mesh m = bunny();
  const SegmentContext ctx = prepare_segmentation(m);
  SegmentConstraints c;
  c.seeds.push_back({ctx.graph.centroid[100]});
  c.seeds.push_back({ctx.graph.centroid[2000]});
  SeamPolyline seam;
  for (VertexIndex v : {VertexIndex{10}, VertexIndex{400}, VertexIndex{900}}) seam.points_mm.push_back(m.vertices[v]);
  c.seams.push_back(seam);
  const SegmentResult r = segment(ctx, c);
  expect_partition(m, ctx, r);
  ASSERT_EQ(r.user_seed_faces.size(), 2u);
  EXPECT_EQ(r.user_seed_faces[0], 100u);
  EXPECT_EQ(r.user_seed_faces[1], 2000u);
  // Seeds' charts are user-seeded and distinct; ids 0 and 1 in seed order.
  EXPECT_EQ(r.chart_of_face[100], 0u);
  EXPECT_EQ(r.chart_of_face[2000], 1u);
  EXPECT_TRUE(r.charts[0].user_seeded);
  EXPECT_TRUE(r.charts[1].user_seeded);
  EXPECT_GT(expect_seams_not_crossed(m, ctx, c, r), 10u);
}

TEST(Segment, CylinderAndFrustumGiveVeryFewCharts) {
  for (const Mesh& m : {test::tube(10, 10, 40, 48, 20), test::tube(15, 6, 30, 48, 20)}) {
    const SegmentContext ctx = prepare_segmentation(m);
    const SegmentResult r = segment(ctx);
    expect_partition(m, ctx, r);
    EXPECT_LE(r.charts.size(), 3u);  // an open tube is an annulus: two disks at least
    EXPECT_LT(r.area_weighted_dev_error, 1e-6);
  }
}

TEST(Segment, ClosedSphereIsCutIntoDisks) {
  const Mesh m = test::uv_sphere(30, 32, 16);
  const SegmentContext ctx = prepare_segmentation(m);
  const SegmentResult r = segment(ctx);
  expect_partition(m, ctx, r);
  EXPECT_GE(r.charts.size(), 2u);
}

// F_vis moves seams (whole rows of faces between charts, within the merge fit) without
// changing the charts' number: compare seam length on up-facing faces at equal counts.
TEST(Segment, GroundPlaneMovesSeamsOffUpFacingFaces) {
  const Mesh m = test::uv_sphere(30, 48, 24);
  const SegmentContext ctx = prepare_segmentation(m);
  SegmentConstraints c;
  c.planes.push_back({{0, 0, -1}});
  SegmentOptions on;
  on.dev_tolerance = 0.01;
  SegmentOptions off = on;
  off.weight_visibility = 0;
  const SegmentResult r_on = segment(ctx, c, on);
  const SegmentResult r_off = segment(ctx, c, off);
  const double up_on = seam_length_facing(ctx.graph, r_on.chart_of_face, {0, 0, 1}, 0.0);
  const double up_off = seam_length_facing(ctx.graph, r_off.chart_of_face, {0, 0, 1}, 0.0);
  EXPECT_EQ(r_on.charts.size(), r_off.charts.size());
  EXPECT_LT(up_on, up_off) << "up-facing seams on " << up_on << " mm, off " << up_off << " mm; charts on " << r_on.charts.size() << ", off " << r_off.charts.size();
}

// The stretch check: every chart flattens by plain LSCM within the limit and without a
// flipped triangle, and the charts stay a partition into disks.
TEST(Segment, StretchCheckBoundsEveryChartsLscmStretch) {
  const Mesh m = test::uv_sphere(30, 48, 24);
  const SegmentContext ctx = prepare_segmentation(m);
  SegmentOptions o;
  o.dev_tolerance = 0.03;
  o.max_chart_stretch = 1.04;
  const SegmentResult r = segment(ctx, {}, o);
  expect_partition(m, ctx, r);
  EXPECT_GT(r.stats.lscm_checks, 0u);
  const LscmEvaluation e = evaluate_lscm(m, r.chart_of_face, r.charts.size());
  EXPECT_EQ(e.failed, 0u);
  EXPECT_EQ(e.flipped, 0u);
  for (const ChartFlattening& c : e.charts) EXPECT_LE(c.stats.l2, 1.04) << "chart " << c.chart;
}

// The last merge: trying both merge orders, then dissolving charts into their neighbours,
// can only remove charts, and every chart still flattens within the limit. Over these
// meshes it removes some (felt-like options: τ 0.03, LSCM stretch 1.025).
TEST(Segment, DissolvingAndBothMergeOrdersRemoveChartsWithinTheStretchLimit) {
  const std::vector<Mesh> meshes{bunny(), test::uv_sphere(30, 48, 24), test::uv_sphere(60, 32, 16)};
  const SegmentOptions full = felt_like();
  SegmentOptions greedy = full;
  greedy.dissolve_charts = false;
  greedy.stretch_merge_both_orders = false;
  SegmentOptions dissolve_only = greedy;
  dissolve_only.dissolve_charts = true;
  std::size_t n_full = 0, n_greedy = 0, n_dissolve = 0, dissolved = 0;
  for (const Mesh& m : meshes) {
    const SegmentContext ctx = prepare_segmentation(m);
    const SegmentResult rf = segment(ctx, {}, full), rg = segment(ctx, {}, greedy), rd = segment(ctx, {}, dissolve_only);
    expect_partition(m, ctx, rf);
    expect_partition(m, ctx, rd);
    EXPECT_LE(rd.charts.size(), rg.charts.size());
    EXPECT_LE(rf.charts.size(), rg.charts.size());  // the kept order had no more, dissolving only removes
    EXPECT_EQ(rg.stats.dissolved, 0u);
    const LscmEvaluation e = evaluate_lscm(m, rf.chart_of_face, rf.charts.size());
    EXPECT_EQ(e.failed, 0u);
    EXPECT_EQ(e.flipped, 0u);
    for (const ChartFlattening& c : e.charts) EXPECT_LE(c.stats.l2, 1.025) << "chart " << c.chart;
    n_full += rf.charts.size();
    n_greedy += rg.charts.size();
    n_dissolve += rd.charts.size();
    dissolved += rd.stats.dissolved;
    std::printf("faces %zu: greedy %zu, dissolve %zu (%zu dissolved), both orders %zu\n", m.num_faces(),
                rg.charts.size(), rd.charts.size(), rd.stats.dissolved, rf.charts.size());
  }
  EXPECT_GT(dissolved, 0u);
  EXPECT_LT(n_dissolve, n_greedy);
  EXPECT_LT(n_full, n_greedy);
}

// The two merge orders run on two threads sharing the memo's flattenings: the charts and
// the number of LSCM checks are those of one thread; the solves are not counted twice
// (a face set one thread is flattening is waited for by the other).
TEST(Segment, TwoMergeThreadsGiveTheChartsOfOne) {
  for (const Mesh& m : {bunny(), test::uv_sphere(30, 48, 24)}) {
    const SegmentContext ctx = prepare_segmentation(m);
    SegmentOptions one = felt_like(), two = felt_like();
    one.merge_threads = 1;
    two.merge_threads = 2;
    const SegmentResult r1 = segment(ctx, {}, one);
    for (int run = 0; run < 3; ++run) {
      const SegmentResult r2 = segment(ctx, {}, two);
      EXPECT_EQ(r2.chart_of_face, r1.chart_of_face);
      EXPECT_EQ(r2.charts.size(), r1.charts.size());
      EXPECT_EQ(r2.stats.lscm_checks, r1.stats.lscm_checks);
      EXPECT_EQ(r2.stats.lscm_solves + r2.stats.lscm_cache_hits, r2.stats.lscm_checks);
      EXPECT_EQ(r2.stats.dissolved, r1.stats.dissolved);
      EXPECT_EQ(r2.stats.stretch_merges, r1.stats.stretch_merges);
    }
  }
}

// Dissolving shares a chart's faces out across the charts around it: two of its faces
// across a user seam must not end in the same chart.
TEST(Segment, DissolvingNeverJoinsFacesAcrossAUserSeam) {
  const Mesh m = test::uv_sphere(30, 48, 24);
  const SegmentContext ctx = prepare_segmentation(m);
  const SegmentOptions o = felt_like();
  std::size_t dissolved = 0, checked = 0;
  for (VertexIndex start : {VertexIndex{60}, VertexIndex{300}, VertexIndex{500}, VertexIndex{700}}) {
    SegmentConstraints c;
    SeamPolyline seam;
    for (VertexIndex v : {start, VertexIndex{start + 100}, VertexIndex{start + 250}}) seam.points_mm.push_back(m.vertices[v]);
    c.seams.push_back(seam);
    const SegmentResult r = segment(ctx, c, o);
    expect_partition(m, ctx, r);
    dissolved += r.stats.dissolved;
    checked += expect_seams_not_crossed(m, ctx, c, r);
  }
  EXPECT_GT(checked, 20u);
  EXPECT_GT(dissolved, 0u) << "no chart was dissolved: the seams were not tested against it";
}

TEST(Segment, FeatureAngleMakesCubeEdgesSeams) {
  const Mesh m = test::unit_cube();
  const SegmentContext ctx = prepare_segmentation(m);
  SegmentOptions o;
  o.feature_angle_deg = 45;
  o.min_chart_area_mm2 = 0;
  const SegmentResult r = segment(ctx, {}, o);
  expect_partition(m, ctx, r);
  EXPECT_EQ(r.charts.size(), 6u);
}

TEST(Segment, BadOptionsNameTheField) {
  const Mesh m = test::unit_cube();
  const SegmentContext ctx = prepare_segmentation(m);
  SegmentOptions o;
  o.dev_tolerance = -1;
  try {
    segment(ctx, {}, o);
    FAIL() << "no error";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("dev_tolerance"), std::string::npos) << e.what();
  }
  SegmentOptions d;
  d.dissolve_max_area_factor = std::nan("");
  EXPECT_THROW(segment(ctx, {}, d), UserError);
  d = {};
  d.dissolve_max_exclusions = -1;
  EXPECT_THROW(segment(ctx, {}, d), UserError);
  d = {};
  d.merge_threads = 3;
  try {
    segment(ctx, {}, d);
    FAIL() << "no error";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("merge_threads"), std::string::npos) << e.what();
  }
}

TEST(Cone, FitsACylinderAndAPlaneExactly) {
  ConeSums s;
  for (int i = 0; i < 10; ++i) {
    const double a = 0.3 * i;
    s.add({std::cos(a), std::sin(a), 0}, 1.0);
  }
  const Cone c = fit_cone(s);
  EXPECT_NEAR(std::abs(c.axis.z), 1.0, 1e-9);
  EXPECT_NEAR(c.cos_angle, 0.0, 1e-9);
  EXPECT_LT(c.mean_error, 1e-12);
  ConeSums p;
  p.add({0, 1, 0}, 2.0);
  p.add({0, 1, 0}, 1.0);
  const Cone q = fit_cone(p);
  EXPECT_NEAR(q.axis.y, 1.0, 1e-9);
  EXPECT_NEAR(q.cos_angle, 1.0, 1e-9);
}

}  // namespace
}  // namespace coverit
