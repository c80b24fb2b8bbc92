// Seams (chart boundaries, transfer onto the print) and etched grooves.
#include "core/print/groove.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/print/offset.hpp"
#include "core/print/primitives.hpp"
#include "core/print/seams.hpp"

using namespace coverit;

namespace {

/// Chart per face of a box: the axis direction of its normal (six charts).
std::vector<std::uint32_t> box_charts(const Mesh& m) {
  std::vector<std::uint32_t> c(m.faces.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const Vec3 n = face_area_vector(m, f);
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(n[k]) > std::abs(n[axis])) axis = k;
    c[f] = static_cast<std::uint32_t>(2 * axis + (n[axis] > 0 ? 1 : 0));
  }
  return c;
}

Polyline3 line(Vec3 a, Vec3 b, int n) {
  Polyline3 p;
  for (int i = 0; i <= n; ++i) p.points.push_back(a + (b - a) * (double(i) / n));
  return p;
}

void expect_valid(const EtchResult& r) {
  EXPECT_TRUE(r.report.closed);
  EXPECT_TRUE(r.report.manifold);
  EXPECT_TRUE(r.report.consistently_oriented);
  ASSERT_TRUE(r.report.self_intersections.has_value());
  EXPECT_EQ(*r.report.self_intersections, 0u);
  EXPECT_EQ(r.report.degenerate_faces, 0u);
  EXPECT_TRUE(r.ok());
}

/// A sphere of `radius` offset inward by 1.5 mm (the felt print), and the seam between
/// its two hemispheres carried onto it (smoothed).
struct SpherePrint {
  OffsetResult print;
  SeamTransferResult seams;
};
SpherePrint hemisphere_seam_print(double radius) {
  const Mesh s = icosphere(radius, 4);
  std::vector<std::uint32_t> c(s.faces.size());
  for (std::size_t f = 0; f < s.faces.size(); ++f) {
    const Triangle& t = s.faces[f];
    c[f] = (s.vertices[t[0]].z + s.vertices[t[1]].z + s.vertices[t[2]].z) > 0 ? 1 : 0;
  }
  OffsetOptions oo;
  oo.thickness_mm = 1.5;
  oo.deviation_samples = 0;
  SpherePrint r;
  r.print = inward_offset(s, oo);
  SeamTransferOptions so;
  so.offset_mm = 1.5;
  so.smoothing_passes = 6;
  r.seams = transfer_seams(s, chart_seams(s, c), r.print.mesh, so);
  return r;
}

}  // namespace

TEST(ChartSeams, BoxFacesGiveTheTwelveEdges) {
  const Mesh box = box_mesh({0, 0, 0}, {30, 20, 10}, 4);
  const auto seams = chart_seams(box, box_charts(box));
  ASSERT_EQ(seams.size(), 12u);  // the corners are junctions of three charts
  double total = 0;
  for (const Polyline3& s : seams) {
    EXPECT_FALSE(s.closed);
    EXPECT_NE(s.chart_a, s.chart_b);
    EXPECT_EQ(s.points.size(), 5u);  // 4 divisions per edge
    total += polyline_length(s);
  }
  EXPECT_NEAR(total, 4 * (30 + 20 + 10), 1e-9);
}

TEST(ChartSeams, OneChartHasNoSeamAndWrongCountsAreRefused) {
  const Mesh s = icosphere(10, 2);
  EXPECT_TRUE(chart_seams(s, std::vector<std::uint32_t>(s.faces.size(), 3)).empty());
  EXPECT_THROW(chart_seams(s, std::vector<std::uint32_t>(s.faces.size() - 1, 0)), UserError);
}

TEST(ChartSeams, HemispheresGiveOneClosedLoop) {
  const Mesh s = icosphere(20, 4);
  std::vector<std::uint32_t> c(s.faces.size());
  for (std::size_t f = 0; f < s.faces.size(); ++f) {
    const Triangle& t = s.faces[f];
    c[f] = (s.vertices[t[0]].z + s.vertices[t[1]].z + s.vertices[t[2]].z) > 0 ? 1 : 0;
  }
  const auto seams = chart_seams(s, c);
  ASSERT_EQ(seams.size(), 1u);
  EXPECT_TRUE(seams[0].closed);
  // A zigzag around the equator: longer than the circle, not absurdly so.
  EXPECT_GT(polyline_length(seams[0]), 2 * std::numbers::pi * 20 * 0.95);
  EXPECT_LT(polyline_length(seams[0]), 2 * std::numbers::pi * 20 * 1.6);
}

TEST(Grooves, StraightGrooveHasTheRequestedWidthDepthAndVolume) {
  const Mesh box = box_mesh({0, 0, 0}, {40, 40, 20}, 6);
  const std::vector<Polyline3> seams{line({5, 13, 20}, {35, 27, 20}, 7)};  // oblique to the grid
  EtchOptions o;
  const EtchResult r = etch_grooves(box, seams, o);
  expect_valid(r);
  EXPECT_EQ(r.reduced_vertices, 0u);
  EXPECT_GT(r.groove_vertices, 0u);
  ASSERT_GT(r.measured.measured, 5u);
  EXPECT_NEAR(r.measured.width_median_mm, 0.8, 0.08);
  EXPECT_NEAR(r.measured.depth_median_mm, 0.6, 0.06);
  EXPECT_NEAR(r.measured.width_p05_mm, 0.8, 0.08);
  EXPECT_NEAR(r.measured.width_p95_mm, 0.8, 0.08);
  EXPECT_GE(r.measured.within_10pct, 0.95);
  // Removed volume: the cross-section (w·D, the walls' slopes cancel) along the seam,
  // plus the rounded ends (a half disc of radius ~w/2 at each end, times D).
  const double length = polyline_length(seams[0]);
  const double expected = 0.8 * 0.6 * length + std::numbers::pi * 0.4 * 0.4 * 0.6;
  EXPECT_NEAR(signed_volume(box) - signed_volume(r.mesh), expected, 0.05 * expected);
  // Away from the groove nothing moved: the bounding box is the box's.
  EXPECT_EQ(bounding_box(r.mesh).max.z, 20.0);
  EXPECT_EQ(bounding_box(r.mesh).min.z, 0.0);
}

// A seam that doubles back closer than a groove width merges its two grooves into one
// wide channel, as at a junction: those cross-sections are not measured against the
// requested width (the straight seam beside them is).
TEST(Grooves, ASeamDoublingBackIsNotMeasuredWhereItsGroovesMerge) {
  const Mesh box = box_mesh({0, 0, 0}, {40, 40, 20}, 6);
  Polyline3 hairpin = line({5, 10, 20}, {30, 10, 20}, 25);
  for (int i = 1; i <= 4; ++i) {  // a U-turn of radius 0.3 mm
    const double a = std::numbers::pi * (-0.5 + i / 4.0);
    hairpin.points.push_back({30 + 0.3 * std::cos(a), 10.3 + 0.3 * std::sin(a), 20});
  }
  for (int i = 1; i <= 25; ++i) hairpin.points.push_back({30 - i * 1.0, 10.6, 20});
  const std::vector<Polyline3> seams{hairpin, line({5, 30, 20}, {35, 30, 20}, 10)};
  const EtchResult r = etch_grooves(box, seams, {});
  expect_valid(r);
  ASSERT_GT(r.measured.measured, 5u);
  EXPECT_LT(r.measured.measured, 20u);  // the straight seam's sections only
  EXPECT_GE(r.measured.within_10pct, 0.95);
  EXPECT_EQ(r.measured.width_high, 0u);
}

TEST(Grooves, WidthAndDepthFollowTheOptions) {
  const Mesh box = box_mesh({0, 0, 0}, {40, 40, 20}, 5);
  EtchOptions o;
  o.width_mm = 1.6;
  o.depth_mm = 1.0;
  const EtchResult r = etch_grooves(box, {line({4, 20, 20}, {36, 20, 20}, 3)}, o);
  expect_valid(r);
  EXPECT_NEAR(r.measured.width_median_mm, 1.6, 0.16);
  EXPECT_NEAR(r.measured.depth_median_mm, 1.0, 0.1);
}

TEST(Grooves, SeamsAcrossAnEdgeAndMeetingAtAJunctionStayValid) {
  const Mesh box = box_mesh({0, 0, 0}, {30, 30, 30}, 5);
  // Over the top and down a side; a second seam ending on the first.
  Polyline3 bent = line({15, 3, 30}, {15, 30, 30}, 20);
  const Polyline3 down = line({15, 30, 30}, {15, 30, 5}, 20);
  bent.points.insert(bent.points.end(), down.points.begin() + 1, down.points.end());
  const std::vector<Polyline3> seams{bent, line({3, 15, 30}, {15, 15, 30}, 9)};
  const EtchResult r = etch_grooves(box, seams);
  expect_valid(r);
  EXPECT_LT(signed_volume(r.mesh), signed_volume(box));
  EXPECT_NEAR(r.measured.width_median_mm, 0.8, 0.08);
  EXPECT_NEAR(r.measured.depth_median_mm, 0.6, 0.06);
}

TEST(Grooves, GroovesMeetingThroughAThinWallAreMadeShallowerNotInvalid) {
  // A 1 mm wall with grooves 0.6 mm deep on both sides at the same place: they would
  // cut through each other; the depth is reduced there instead.
  const Mesh slab = box_mesh({0, 0, 0}, {20, 20, 1}, 8);
  const std::vector<Polyline3> seams{line({2, 10, 1}, {18, 10, 1}, 8), line({2, 10, 0}, {18, 10, 0}, 8)};
  EtchOptions o;
  o.depth_mm = 0.6;
  const EtchResult r = etch_grooves(slab, seams, o);
  expect_valid(r);
  EXPECT_GT(r.reduced_vertices, 0u);
  EXPECT_FALSE(r.diagnostics.empty());
  EXPECT_LT(r.measured.depth_median_mm, 0.5);  // measured honestly: shallower
}

TEST(Grooves, OnTheOffsetOfASphereAlongTransferredHemisphereSeam) {
  const SpherePrint sp = hemisphere_seam_print(20);
  const OffsetResult& print = sp.print;
  const SeamTransferResult& moved = sp.seams;
  ASSERT_TRUE(print.ok());
  ASSERT_EQ(moved.seams.size(), 1u);
  EXPECT_TRUE(moved.seams[0].closed);
  // Smoothed: close to the circle of radius 18.5 on the print (the zigzag is gone).
  EXPECT_NEAR(moved.length_mm, 2 * std::numbers::pi * 18.5, 0.08 * 2 * std::numbers::pi * 18.5);
  for (const Vec3& p : moved.seams[0].points) EXPECT_NEAR(norm(p), 18.5, 0.15);
  const EtchResult r = etch_grooves(print.mesh, moved.seams);
  expect_valid(r);
  ASSERT_GT(r.measured.measured, 20u);
  EXPECT_NEAR(r.measured.width_median_mm, 0.8, 0.08);
  EXPECT_NEAR(r.measured.depth_median_mm, 0.6, 0.06);
  EXPECT_GE(r.measured.within_10pct, 0.8);
  // The etched print still reads back identically from 3MF.
  const auto dir = std::filesystem::temp_directory_path() / ("coverit_groove_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  save_mesh(r.mesh, dir / "p.3mf");
  EXPECT_EQ(load_mesh(dir / "p.3mf").mesh, r.mesh);
  std::filesystem::remove_all(dir);
}

TEST(Grooves, MeasuringAnUnetchedPrintFindsNoGroove) {
  const Mesh box = box_mesh({0, 0, 0}, {40, 40, 20}, 6);
  const std::vector<Polyline3> seams{line({5, 20, 20}, {35, 20, 20}, 6)};
  const GrooveMeasure g = measure_grooves(box, box, seams, 0.8, 0.6);
  EXPECT_GT(g.sections, 0u);
  EXPECT_EQ(g.within_10pct, 0.0);
  if (g.measured > 0) {
    EXPECT_LT(g.depth_median_mm, 0.05);
  }
}

TEST(Grooves, BadOptionsNameTheField) {
  const Mesh box = box_mesh({0, 0, 0}, {10, 10, 10}, 2);
  const std::vector<Polyline3> seams{line({2, 5, 10}, {8, 5, 10}, 2)};
  auto fails_naming = [&](EtchOptions o, const std::string& field) {
    try {
      etch_grooves(box, seams, o);
      ADD_FAILURE() << "no error for " << field;
    } catch (const UserError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  EtchOptions o;
  o.width_mm = 0;
  fails_naming(o, "width_mm");
  o = {};
  o.depth_mm = -1;
  fails_naming(o, "depth_mm");
  o = {};
  o.wall_run_mm = 0.9;
  fails_naming(o, "wall_run_mm");
  o = {};
  o.width_mm = std::nan("");
  fails_naming(o, "width_mm");
  Mesh open = box;
  open.faces.pop_back();
  EXPECT_THROW(etch_grooves(open, seams), UserError);
}

TEST(Grooves, OnAStronglyCurvedPrintTheWallsConvergeLessWhenPushedTowardTheSeamNormal) {
  // A print of radius 8.5 mm: pushed 0.3 mm (half depth) along their own normals, the
  // walls at ±0.4 mm converge by about 3.5 %, so the groove measures narrow. Blending in
  // the normal at the nearest seam point halves that.
  const SpherePrint sp = hemisphere_seam_print(10);
  const OffsetResult& print = sp.print;
  const SeamTransferResult& moved = sp.seams;
  ASSERT_TRUE(print.ok());
  ASSERT_EQ(moved.seams.size(), 1u);
  EtchOptions own;
  own.push_along_seam_normal = false;
  const EtchResult a = etch_grooves(print.mesh, moved.seams, own);
  const EtchResult b = etch_grooves(print.mesh, moved.seams);
  expect_valid(a);
  expect_valid(b);
  ASSERT_GT(a.measured.measured, 10u);
  ASSERT_GT(b.measured.measured, 10u);
  EXPECT_LT(a.measured.width_median_mm, 0.79) << "own normals: the walls converge";
  EXPECT_LT(std::abs(b.measured.width_median_mm - 0.8), 0.6 * std::abs(a.measured.width_median_mm - 0.8))
      << "own " << a.measured.width_median_mm << " mm, blended " << b.measured.width_median_mm << " mm";
  EXPECT_NEAR(b.measured.depth_median_mm, 0.6, 0.03);
}
