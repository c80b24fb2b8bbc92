// SegmentSession: warm re-runs keep every invariant of a segmentation, reuse what did not
// change, and fall back to a cold run when they cannot.
#include <gtest/gtest.h>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/segment/chart_lscm.hpp"
#include "core/segment/segment.hpp"
#include "core/segment/segment_session.hpp"
#include "tests/support/test_support.hpp"

namespace coverit {
namespace {

Mesh bunny() {
  LoadOptions lo;
  lo.size_mm = 100;
  return load_mesh(test::mesh_path("bunny.obj"), lo).mesh;
}

SegmentOptions felt_like() {
  SegmentOptions o;
  o.dev_tolerance = 0.03;
  o.max_chart_stretch = 1.025;
  return o;
}

void expect_valid(const Mesh& m, const SegmentContext& ctx, const SegmentResult& r, double stretch_limit) {
  ASSERT_EQ(r.chart_of_face.size(), m.num_faces());
  for (std::uint32_t c : r.chart_of_face) ASSERT_LT(c, r.charts.size());
  const auto topo = chart_topology(m, ctx.graph, r.chart_of_face, r.charts.size());
  for (std::size_t c = 0; c < topo.size(); ++c) EXPECT_TRUE(topo[c].disk()) << "chart " << c;
  const LscmEvaluation e = evaluate_lscm(m, r.chart_of_face, r.charts.size());
  EXPECT_EQ(e.failed, 0u);
  EXPECT_EQ(e.flipped, 0u);
  for (const ChartFlattening& c : e.charts) EXPECT_LE(c.stats.l2, stretch_limit) << "chart " << c.chart;
}

TEST(SegmentSession, FirstRunIsColdAndRerunReproducesItWithoutFlattening) {
  const Mesh m = bunny();
  SegmentSession session(m);
  SegmentConstraints c;
  c.seeds.push_back({session.context().graph.centroid[100]});
  const SegmentOptions o = felt_like();
  const SegmentResult first = session.segment(c, o);
  EXPECT_FALSE(first.stats.warm_start);
  const SegmentResult cold = segment(session.context(), c, o);
  EXPECT_EQ(first.chart_of_face, cold.chart_of_face);  // the first run is segment()
  EXPECT_GT(first.stats.lscm_solves, 0u);

  const SegmentResult again = session.segment(c, o);
  EXPECT_TRUE(again.stats.warm_start);
  EXPECT_EQ(again.chart_of_face, first.chart_of_face);
  EXPECT_EQ(again.stats.lscm_solves, 0u);  // every face set was seen by the first run
  EXPECT_EQ(again.stats.lscm_cache_hits, again.stats.lscm_checks);
  EXPECT_GT(again.stats.lscm_checks, 0u);
}

TEST(SegmentSession, MovedSeedWarmRunKeepsEveryInvariantAndFlattensLess) {
  const Mesh m = bunny();
  SegmentSession session(m);
  const FaceGraph& g = session.context().graph;
  const SegmentOptions o = felt_like();
  for (std::uint32_t seed : {100u, 2500u}) {
    SegmentConstraints c;
    c.seeds.push_back({g.centroid[seed]});
    c.seeds.push_back({g.centroid[1700]});
    session.forget();
    session.segment(c, o);
    const std::uint32_t moved = g.neighbour[g.neighbour[seed][0]][1];
    c.seeds[0].point_mm = g.centroid[moved];
    const SegmentResult warm = session.segment(c, o);
    const SegmentResult cold = segment(session.context(), c, o);
    EXPECT_TRUE(warm.stats.warm_start);
    ASSERT_EQ(warm.user_seed_faces.size(), 2u);
    EXPECT_EQ(warm.user_seed_faces[0], moved);
    EXPECT_EQ(warm.chart_of_face[moved], 0u);
    EXPECT_EQ(warm.chart_of_face[1700], 1u);
    EXPECT_TRUE(warm.charts[0].user_seeded);
    expect_valid(m, session.context(), warm, o.max_chart_stretch);
    EXPECT_LT(warm.stats.lscm_solves, cold.stats.lscm_solves) << "seed " << seed;
  }
}

TEST(SegmentSession, SeamDrawnInAWarmRunIsNeverCrossed) {
  const Mesh m = bunny();
  SegmentSession session(m);
  const SegmentOptions o = felt_like();
  SegmentConstraints c;
  session.segment(c, o);
  SeamPolyline seam;
  for (VertexIndex v : {VertexIndex{10}, VertexIndex{400}, VertexIndex{900}}) seam.points_mm.push_back(m.vertices[v]);
  c.seams.push_back(seam);
  const SegmentResult r = session.segment(c, o);
  EXPECT_TRUE(r.stats.warm_start);
  expect_valid(m, session.context(), r, o.max_chart_stretch);
  const std::vector<char> hard = hard_edges(m, session.context().graph, c.seams, 0);
  std::size_t n_hard = 0;
  for (std::uint32_t f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      if (!hard[3 * f + k]) continue;
      ++n_hard;
      EXPECT_NE(r.chart_of_face[f], r.chart_of_face[session.context().graph.neighbour[f][k]]);
    }
  EXPECT_GT(n_hard, 10u);
}

TEST(SegmentSession, OtherOptionsOrForgetRunCold) {
  const Mesh m = bunny();
  SegmentSession session(m);
  SegmentOptions o = felt_like();
  session.segment({}, o);
  EXPECT_TRUE(session.segment({}, o).stats.warm_start);
  o.dev_tolerance = 0.02;
  const SegmentResult other = session.segment({}, o);
  EXPECT_FALSE(other.stats.warm_start);
  EXPECT_EQ(other.chart_of_face, segment(session.context(), {}, o).chart_of_face);
  session.forget();
  const SegmentResult after = session.segment({}, o);
  EXPECT_FALSE(after.stats.warm_start);
  EXPECT_EQ(after.stats.lscm_cache_hits, segment(session.context(), {}, o).stats.lscm_cache_hits);

  SegmentSessionOptions no_warm;
  no_warm.warm_start = false;
  SegmentSession cold_session(m, {}, no_warm);
  cold_session.segment({}, o);
  EXPECT_FALSE(cold_session.segment({}, o).stats.warm_start);
  o.warm_lloyd_iterations = -1;
  EXPECT_THROW(session.segment({}, o), UserError);
}

}  // namespace
}  // namespace coverit
