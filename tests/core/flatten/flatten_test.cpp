// Flattening of primitives with known answers (developable charts, hemisphere, sphere
// octants, capped cylinder) and bad inputs. Charts come from the stand-in rules of
// tests/support/standin_charts.hpp.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/common/error.hpp"
#include "core/flatten/cgal_param.hpp"
#include "core/flatten/charts.hpp"
#include "core/flatten/distortion.hpp"
#include "core/flatten/flatten.hpp"
#include "core/flatten/outline.hpp"
#include "core/material/material.hpp"
#include "core/mesh/mesh_io.hpp"
#include "tests/support/standin_charts.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;

namespace {
double total_area(const Mesh& m, const FlattenResult& r) {
  (void)m;
  double a = 0;
  for (const Patch& p : r.patches) a += p.distortion.area_2d;
  return a;
}
}  // namespace

TEST(Flatten, CylinderHalvesAreDevelopable) {
  const Mesh m = standin::open_cylinder(20, 50, 48, 10);
  const FlattenResult r = flatten({m, standin::cylinder_halves(m)});
  ASSERT_EQ(r.patches.size(), 2u);
  EXPECT_TRUE(r.splits.empty());
  for (const Patch& p : r.patches) {
    EXPECT_NEAR(p.distortion.l2_stretch, 1.0, 1e-3);
    EXPECT_NEAR(p.distortion.linf_stretch, 1.0, 3e-3);
    EXPECT_EQ(p.distortion.flipped, 0u);
    EXPECT_FALSE(p.self_overlap);
    EXPECT_NEAR(p.distortion.area_ratio, 1.0, 1e-9);
    EXPECT_TRUE(p.valid);
  }
  EXPECT_NEAR(total_area(m, r), surface_area(m), 0.005 * surface_area(m));
  EXPECT_EQ(r.seams.size(), 2u);  // two straight seams along the axis
  EXPECT_LE(r.max_length_mismatch, 0.005);
}

TEST(Flatten, WholeCylinderSideIsCutIntoDisks) {
  const Mesh m = standin::open_cylinder(20, 50, 48, 10);
  const FlattenResult r = flatten({m, std::vector<int>(m.num_faces(), 0)});
  ASSERT_GE(r.splits.size(), 1u);
  EXPECT_NE(r.splits.front().reason.find("annulus"), std::string::npos) << r.splits.front().reason;
  EXPECT_FALSE(r.splits.front().proposed_seam.empty());
  EXPECT_GE(r.patches.size(), 2u);
  for (const Patch& p : r.patches) {
    EXPECT_LT(p.distortion.l2_stretch, 1.005);
    EXPECT_EQ(p.distortion.flipped, 0u);
  }
}

TEST(Flatten, ConeIsDevelopable) {
  const Mesh m = standin::open_cone(20, 30, 64, 12);
  const FlattenResult r = flatten({m, std::vector<int>(m.num_faces(), 0)});
  // Known limit: the sliver triangles at the apex come out of LSCM+ARAP over-compressed
  // (L∞ > felt's 1.25), so the cone is split once or twice; every piece is isometric.
  ASSERT_GE(r.patches.size(), 1u);
  EXPECT_LE(r.patches.size(), 4u);
  for (const Patch& p : r.patches) {
    EXPECT_NEAR(p.distortion.l2_stretch, 1.0, 2e-3);
    EXPECT_EQ(p.distortion.flipped, 0u);
    EXPECT_FALSE(p.self_overlap);
    EXPECT_NEAR(p.distortion.area_ratio, 1.0, 0.005);
  }
}

TEST(Flatten, HemisphereHasNoFlipsAndKeepsArea) {
  const Mesh m = standin::hemisphere(30, 48, 16);
  FlattenOptions o;
  o.material = find_material("fur");
  o.material.stretch_limit = 10;  // no split: one patch for a whole hemisphere
  o.material.max_linf_stretch = 10;
  const FlattenResult r = flatten({m, std::vector<int>(m.num_faces(), 0)}, o);
  ASSERT_EQ(r.patches.size(), 1u);
  const Patch& p = r.patches.front();
  EXPECT_EQ(p.distortion.flipped, 0u);
  EXPECT_FALSE(p.self_overlap);
  EXPECT_NEAR(p.distortion.area_2d, p.distortion.area_3d, 0.005 * p.distortion.area_3d);
  EXPECT_GT(p.distortion.l2_stretch, 1.01);  // a hemisphere cannot flatten isometrically
}

TEST(Flatten, HemisphereSplitsUntilFeltLimits) {
  const Mesh m = standin::hemisphere(30, 48, 16);
  FlattenOptions o;
  o.material = find_material("felt");
  const FlattenResult r = flatten({m, std::vector<int>(m.num_faces(), 0)}, o);
  EXPECT_GE(r.splits.size(), 1u);
  for (const Patch& p : r.patches) {
    EXPECT_TRUE(p.valid) << p.problem;
    EXPECT_LE(p.distortion.l2_stretch, 1.02);
  }
  EXPECT_EQ(r.flipped_triangles, 0u);
  EXPECT_EQ(r.self_overlapping, 0u);
  EXPECT_LE(r.max_length_mismatch, 0.005);
}

TEST(Flatten, SphereOctantSeamsMatch) {
  const Mesh m = standin::sphere(25, 48, 24);
  const FlattenResult r = flatten({m, standin::sphere_octants(m)});
  EXPECT_GE(r.patches.size(), 8u);
  EXPECT_GE(r.seams.size(), 12u);
  EXPECT_LE(r.max_length_mismatch, 0.005);
  EXPECT_EQ(r.flipped_triangles, 0u);
  EXPECT_EQ(r.self_overlapping, 0u);
  double a2 = 0;
  for (const Patch& p : r.patches) {
    EXPECT_NEAR(p.distortion.area_ratio, 1.0, 0.005);
    a2 += p.distortion.area_2d;
  }
  EXPECT_NEAR(a2, surface_area(m), 0.005 * surface_area(m));
  // every boundary edge of a closed mesh has a neighbour and a seam
  for (const Patch& p : r.patches)
    for (std::size_t e = 0; e < p.boundary.size(); ++e) {
      EXPECT_GE(p.boundary_neighbor[e], 0);
      EXPECT_GE(p.boundary_seam[e], 0);
    }
}

TEST(Flatten, CappedCylinderAndCube) {
  const Mesh m = standin::closed_cylinder(15, 40, 40, 8);
  const FlattenResult r = flatten({m, standin::closed_cylinder_charts(m)});
  EXPECT_GE(r.patches.size(), 4u);  // the side is an annulus: cut once at least
  EXPECT_LE(r.max_length_mismatch, 0.005);
  EXPECT_EQ(r.flipped_triangles, 0u);
  const Mesh cube = test::unit_cube();
  const FlattenResult rc = flatten({cube, standin::charts_by_axis(cube)});
  EXPECT_EQ(rc.patches.size(), 6u);
  EXPECT_EQ(rc.seams.size(), 12u);
  EXPECT_LE(rc.max_length_mismatch, 1e-9);
  for (const Patch& p : rc.patches) EXPECT_NEAR(p.distortion.l2_stretch, 1.0, 1e-9);
}

TEST(Flatten, OutlinesNotchesAndAllowance) {
  const Mesh m = standin::sphere(25, 32, 16);
  const FlattenResult r = flatten({m, standin::sphere_octants(m)});
  OutlineOptions o;
  o.seam_allowance_mm = 5;
  const std::vector<PatchOutline> ol = patch_outlines(r, o);
  ASSERT_EQ(ol.size(), r.patches.size());
  std::size_t notches = 0;
  for (const PatchOutline& q : ol) {
    EXPECT_FALSE(q.fold.empty());
    EXPECT_GE(q.cut.size(), 3u);
    // the cut line lies ≥ allowance outside: its bbox grows by ~5 mm on each side
    double lo = 1e9;
    for (const Vec2& v : q.fold) lo = std::min(lo, v.x);
    EXPECT_LE(q.min.x, lo - 5 + 0.01);  // mitred corners may reach up to 2 × 5 mm
    EXPECT_GE(q.min.x, lo - 10.01);
    notches += q.notches.size();
  }
  // both sides of every seam get the same number of notches
  std::size_t expected = 0;
  for (const Seam& s : r.seams) {
    const double L = 0.5 * (s.length_a + s.length_b);
    expected += 2 * static_cast<std::size_t>(std::max(1.0, std::floor(L / o.notch_spacing_mm)));
  }
  EXPECT_EQ(notches, expected);
}

TEST(Flatten, BadInputsAreUserErrors) {
  const Mesh m = test::unit_cube();
  EXPECT_THROW(flatten({m, std::vector<int>(5, 0)}), UserError);
  std::vector<int> ids(m.num_faces(), 0);
  ids[3] = -1;
  EXPECT_THROW(flatten({m, ids}), UserError);
  EXPECT_THROW(find_material("glass"), UserError);
  FlattenOptions o;
  o.stretch_headroom = 1.5;
  EXPECT_THROW(flatten({m, std::vector<int>(m.num_faces(), 0)}, o), UserError);
}

// Paper: the seam phase moves boundaries, so patches are validated again after it; every
// patch must end within paper's L∞ limit with seams still matched.
TEST(Flatten, PaperLimitsHoldAfterSeamMatching) {
  const Mesh m = standin::sphere(25, 48, 24);
  FlattenOptions o;
  o.material = find_material("paper");
  const FlattenResult r = flatten({m, standin::sphere_octants(m)}, o);
  EXPECT_GT(r.patches.size(), 8u);
  for (const Patch& p : r.patches) {
    EXPECT_TRUE(p.valid) << p.problem;
    EXPECT_LE(p.distortion.linf_stretch, o.material.max_linf_stretch);
    EXPECT_NEAR(p.distortion.area_ratio, 1.0, 0.005);
  }
  EXPECT_LE(r.max_length_mismatch, 0.005);
  EXPECT_EQ(r.flipped_triangles, 0u);
  EXPECT_EQ(r.self_overlapping, 0u);
}

// Without headroom the seam phase pushes some paper patches over L∞ 1.01: they are split
// after it and matched again, and every patch still ends valid.
TEST(Flatten, PatchesOverTheLimitAfterSeamsAreSplitAgain) {
  const Mesh m = standin::sphere(25, 48, 24);
  FlattenOptions o;
  o.material = find_material("paper");
  o.stretch_headroom = 0;
  o.seam_scale_slack = o.area_tolerance;  // let the seam phase drift in scale, so it goes over
  o.merge_below_area = 0;
  o.lscm_floor = false;  // (the floor can bring such a patch back within the limits)
  const FlattenResult r = flatten({m, standin::sphere_octants(m)}, o);
  EXPECT_GE(r.revalidation_splits, 1);  // 8 today
  for (const Patch& p : r.patches) {
    EXPECT_TRUE(p.valid) << p.problem;
    EXPECT_LE(p.distortion.linf_stretch, o.material.max_linf_stretch);
  }
  EXPECT_EQ(r.invalid_patches, 0u);
  EXPECT_LE(r.max_length_mismatch, 0.005);
}

// Many small normal-cone charts on the bunny: the merge pass puts pieces back together
// where the union still flattens within the felt limits, so there are far fewer patches,
// every one valid, and the area is kept.
TEST(Flatten, SmallPiecesAreMergedWhereTheUnionStaysValid) {
  LoadOptions lo;
  lo.size_mm = 100;
  const Mesh m = load_mesh(test::mesh_path("bunny.obj"), lo).mesh;
  const std::vector<int> ids = standin::charts_by_normal(m, 20);
  FlattenOptions o;
  o.material = find_material("felt");
  FlattenOptions off = o;
  off.merge_below_area = 0;
  const FlattenResult merged = flatten({m, ids}, o);
  const FlattenResult plain = flatten({m, ids}, off);
  EXPECT_EQ(plain.merged_pieces, 0);
  EXPECT_GT(merged.merged_pieces, 0);
  EXPECT_LT(2 * merged.patches.size(), plain.patches.size());
  EXPECT_EQ(merged.invalid_patches, 0u);
  EXPECT_EQ(merged.flipped_triangles, 0u);
  EXPECT_EQ(merged.self_overlapping, 0u);
  EXPECT_LE(merged.max_length_mismatch, o.max_seam_mismatch);
  std::size_t faces = 0;
  for (const Patch& p : merged.patches) {
    faces += p.faces.size();
    EXPECT_TRUE(p.valid) << p.problem;
    EXPECT_LE(p.distortion.l2_stretch, o.material.stretch_limit);
  }
  EXPECT_EQ(faces, m.num_faces());  // every face in exactly one patch
  EXPECT_NEAR(total_area(m, merged), total_area(m, plain), 0.01 * total_area(m, plain));
}

// The refinement never ends above plain LSCM on the same patch (beyond round-off): ARAP
// that ends higher keeps its LSCM start, and seam matching is pulled back toward it.
TEST(Flatten, NoPatchEndsAbovePlainLscm) {
  const Mesh m = standin::sphere(25, 48, 24);
  FlattenOptions o;
  o.material = find_material("felt");
  const FlattenResult r = flatten({m, standin::sphere_octants(m)}, o);
  ASSERT_FALSE(r.patches.empty());
  for (const Patch& p : r.patches) {
    const ChartMesh c = extract_chart(m, p.faces);
    CgalParamResult u = cgal_lscm(c.vertices, c.faces);
    ASSERT_TRUE(u.ok);
    ChartDistortion d0 = chart_distortion(c.vertices, c.faces, u.uv);
    const double k = std::sqrt(std::abs(d0.area_3d / d0.area_2d));
    for (Vec2& q : u.uv) q = Vec2{d0.area_2d < 0 ? -q.x : q.x, q.y} * k;
    const ChartDistortion d = chart_distortion(c.vertices, c.faces, u.uv);
    EXPECT_LE(p.distortion.l2_stretch, d.l2_stretch + 1e-4) << "patch " << p.id;
  }
}
