// The inward offset: exact radius on a sphere, closed/manifold/no self-intersection on a
// cube and the bunny, thin parts reported, bad options and open meshes refused.
#include <gtest/gtest.h>

#include <cmath>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/print/offset.hpp"
#include "core/print/primitives.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;

namespace {
void expect_valid(const OffsetResult& r) {
  EXPECT_TRUE(r.report.closed);
  EXPECT_TRUE(r.report.manifold);
  EXPECT_TRUE(r.report.consistently_oriented);
  ASSERT_TRUE(r.report.self_intersections.has_value());
  EXPECT_EQ(*r.report.self_intersections, 0u);
  EXPECT_EQ(r.report.degenerate_faces, 0u);
  EXPECT_TRUE(r.report.volume_mm3.has_value() && *r.report.volume_mm3 > 0);
  EXPECT_TRUE(r.ok());
}
}  // namespace

TEST(Offset, SphereRadius50By3Is47Everywhere) {
  const Mesh sphere = icosphere(50, 4);  // 5120 faces, chords within 0.04 mm of the sphere
  OffsetOptions o;
  o.thickness_mm = 3;
  const OffsetResult r = inward_offset(sphere, o);
  expect_valid(r);
  double lo = 1e9, hi = 0;
  for (const Vec3& p : r.mesh.vertices) {
    lo = std::min(lo, norm(p));
    hi = std::max(hi, norm(p));
  }
  // Face centres too: the flat triangles lie inside the sphere of their vertices.
  for (const Triangle& t : r.mesh.faces) {
    const double d = norm((r.mesh.vertices[t[0]] + r.mesh.vertices[t[1]] + r.mesh.vertices[t[2]]) / 3.0);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  EXPECT_GT(lo, 47 - 0.15);
  EXPECT_LT(hi, 47 + 0.15);
  EXPECT_LE(r.deviation.max_abs_mm, 0.05 * 3);
  EXPECT_EQ(r.output_components, 1u);
  EXPECT_TRUE(r.vanished_or_split.empty());
  EXPECT_TRUE(r.thin_regions.empty());
}

TEST(Offset, CubeIsClosedManifoldAndShrunk) {
  const Mesh cube = box_mesh({0, 0, 0}, {40, 40, 40}, 4);
  OffsetOptions o;
  o.thickness_mm = 3;
  const OffsetResult r = inward_offset(cube, o);
  expect_valid(r);
  const BoundingBox b = bounding_box(r.mesh);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(b.min[i], 3, 0.2);
    EXPECT_NEAR(b.max[i], 37, 0.2);
  }
  EXPECT_NEAR(*r.report.volume_mm3, 34.0 * 34 * 34, 0.02 * 34 * 34 * 34);
  EXPECT_TRUE(r.thin_regions.empty()) << r.thin_regions.size();
}

TEST(Offset, BunnyIsClosedManifoldWithoutSelfIntersections) {
  LoadOptions lo;
  lo.size_mm = 120;
  const Mesh bunny = load_mesh(test::mesh_path("bunny.obj"), lo).mesh;
  OffsetOptions o;
  o.thickness_mm = 3;
  const OffsetResult r = inward_offset(bunny, o);
  expect_valid(r);
  EXPECT_LE(r.deviation.p99_abs_mm, 0.05 * 3);
  EXPECT_GT(r.deviation.fraction_within_5pct, 0.98);
}

TEST(Offset, ThinPlateVanishesAndIsReported) {
  // A 40 x 40 mm base 10 mm thick with a 2 mm fin: the fin is thinner than 2 x 3 mm.
  Mesh m = box_mesh({0, 0, 0}, {40, 40, 10}, 2);
  const Mesh fin = box_mesh({19, 0, 10.5}, {21, 40, 40}, 2);  // separate component
  const VertexIndex base = VertexIndex(m.vertices.size());
  m.vertices.insert(m.vertices.end(), fin.vertices.begin(), fin.vertices.end());
  for (Triangle t : fin.faces) m.faces.push_back({t[0] + base, t[1] + base, t[2] + base});
  OffsetOptions o;
  o.thickness_mm = 3;
  const OffsetResult r = inward_offset(m, o);
  expect_valid(r);
  EXPECT_EQ(r.input_components, 2u);
  EXPECT_EQ(r.output_components, 1u);
  ASSERT_EQ(r.vanished_or_split.size(), 1u);
  EXPECT_EQ(r.vanished_or_split[0].pieces, 0u);
  EXPECT_NEAR(r.vanished_or_split[0].bbox.min.x, 19, 1e-9);
  ASSERT_FALSE(r.thin_regions.empty());
  EXPECT_GT(r.thin_regions[0].centroid.z, 10);  // on the fin
  EXPECT_FALSE(r.diagnostics.empty());
}

TEST(Offset, WholeModelThinnerThanTwiceTGivesEmptyResult) {
  OffsetOptions o;
  o.thickness_mm = 3;
  const OffsetResult r = inward_offset(box_mesh({0, 0, 0}, {30, 30, 4}), o);
  EXPECT_TRUE(r.mesh.faces.empty());
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.vanished_or_split.size(), 1u);
}

TEST(Offset, BadOptionsNameTheOption) {
  const Mesh s = icosphere(10, 2);
  try {
    OffsetOptions bad;
    bad.thickness_mm = -1;
    inward_offset(s, bad);
    FAIL();
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("thickness_mm"), std::string::npos) << e.what();
  }
  OffsetOptions o;
  o.voxel_mm = -0.5;
  try {
    inward_offset(s, o);
    FAIL();
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("voxel_mm"), std::string::npos) << e.what();
  }
}

TEST(Offset, OpenMeshIsRefusedClearly) {
  Mesh s = icosphere(10, 2);
  s.faces.pop_back();
  try {
    inward_offset(s);
    FAIL();
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("open"), std::string::npos) << e.what();
  }
}
