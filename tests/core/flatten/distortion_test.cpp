// Stretch formulas on known affine maps, the exact simplicity test, the charts file.
#include <gtest/gtest.h>

#include <cmath>

#include "core/common/error.hpp"
#include "core/flatten/charts_io.hpp"
#include "core/flatten/distortion.hpp"
#include "core/flatten/simple_polygon.hpp"

using namespace coverit;

TEST(Distortion, IsometryIsOne) {
  // A 3D triangle tilted in space and its congruent image.
  const Vec3 a{1, 2, 3}, b{4, 2, 3}, c{1, 2, 7};
  const TriangleDistortion d = triangle_distortion(a, b, c, {0, 0}, {3, 0}, {0, 4});
  EXPECT_NEAR(d.sigma_max, 1, 1e-12);
  EXPECT_NEAR(d.sigma_min, 1, 1e-12);
  EXPECT_NEAR(d.l2(), 1, 1e-12);
  EXPECT_NEAR(d.linf(), 1, 1e-12);
  EXPECT_FALSE(d.flipped);
  EXPECT_NEAR(d.area_3d, 6, 1e-12);
}

TEST(Distortion, AnisotropicScale) {
  // Map (x, y) -> (2x, 0.5y): singular values of 3D->2D are 2 and 0.5, so the 2D->3D map
  // has 0.5 and 2: Sander L2 = sqrt((0.25 + 4)/2), L∞ = 2.
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  const TriangleDistortion d = triangle_distortion(a, b, c, {0, 0}, {2, 0}, {0, 0.5});
  EXPECT_NEAR(d.sigma_max, 2, 1e-12);
  EXPECT_NEAR(d.sigma_min, 0.5, 1e-12);
  EXPECT_NEAR(d.l2(), std::sqrt((0.25 + 4) / 2), 1e-12);
  EXPECT_NEAR(d.linf(), 2, 1e-12);
}

TEST(Distortion, RotationAndShear) {
  // J = R(30°)·[[1, 1],[0, 1]]: singular values of the shear are (1±√5)/2 in magnitude.
  const double s1 = (1 + std::sqrt(5.0)) / 2, s2 = (std::sqrt(5.0) - 1) / 2;
  const double ang = 0.5235987755982988, c = std::cos(ang), s = std::sin(ang);
  auto map = [&](double x, double y) {
    const double u = x + y, v = y;
    return Vec2{c * u - s * v, s * u + c * v};
  };
  const TriangleDistortion d = triangle_distortion({0, 0, 0}, {1, 0, 0}, {0.3, 0.8, 0}, map(0, 0), map(1, 0), map(0.3, 0.8));
  EXPECT_NEAR(d.sigma_max, s1, 1e-12);
  EXPECT_NEAR(d.sigma_min, s2, 1e-12);
  EXPECT_FALSE(d.flipped);
}

TEST(Distortion, MirrorIsFlipped) {
  const TriangleDistortion d = triangle_distortion({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0}, {1, 0}, {0, -1});
  EXPECT_TRUE(d.flipped);
}

TEST(Distortion, ChartIsAreaWeighted) {
  // Two triangles: one isometric (area 0.5), one scaled by 2 in x (area 0.5).
  const std::vector<Vec3> xyz{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  const std::vector<Triangle> faces{{0, 1, 2}, {1, 3, 2}};
  const std::vector<Vec2> uv{{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  const ChartDistortion c = chart_distortion(xyz, faces, uv);
  EXPECT_NEAR(c.l2_stretch, 1, 1e-12);
  EXPECT_NEAR(c.linf_stretch, 1, 1e-12);
  EXPECT_NEAR(c.area_ratio, 1, 1e-12);
  EXPECT_EQ(c.flipped, 0u);
  const std::vector<Vec2> uv2{{0, 0}, {1, 0}, {0, 1}, {1, 2}};  // second triangle sheared
  const ChartDistortion c2 = chart_distortion(xyz, faces, uv2);
  EXPECT_GT(c2.linf_stretch, 1.0);
  EXPECT_EQ(c2.worst_triangle, 1u);
}

TEST(SimplePolygon, SquareIsSimple) {
  EXPECT_TRUE(check_simple_polygon({{0, 0}, {10, 0}, {10, 10}, {0, 10}}).simple);
}

TEST(SimplePolygon, BowtieIsNot) {
  const SimplicityReport r = check_simple_polygon({{0, 0}, {10, 10}, {10, 0}, {0, 10}});
  EXPECT_FALSE(r.simple);
  EXPECT_GE(r.intersecting_pairs, 1u);
}

TEST(SimplePolygon, OverlappingSpiralIsCaught) {
  // A patch whose outline wraps over itself (as a flattened cone wider than 360° would).
  std::vector<Vec2> p;
  for (int i = 0; i <= 40; ++i) {
    const double a = 7.0 * i / 40;  // more than 2π
    p.push_back({10 * std::cos(a), 10 * std::sin(a)});
  }
  for (int i = 40; i >= 0; --i) {
    const double a = 7.0 * i / 40;
    p.push_back({12 * std::cos(a), 12 * std::sin(a)});
  }
  EXPECT_FALSE(check_simple_polygon(p).simple);
}

TEST(SimplePolygon, TouchingAndRepeatedVertexAreNotSimple) {
  // vertex touching an edge exactly (exact arithmetic on the grid)
  EXPECT_FALSE(check_simple_polygon({{0, 0}, {10, 0}, {10, 10}, {5, 0}, {0, 10}}).simple);
  EXPECT_FALSE(check_simple_polygon({{0, 0}, {10, 0}, {10, 0}, {0, 10}}).simple);
  // fold-back of neighbours
  EXPECT_FALSE(check_simple_polygon({{0, 0}, {10, 0}, {5, 0}, {5, 5}}).simple);
  // nearly touching but 1 µm apart: simple
  EXPECT_TRUE(check_simple_polygon({{0, 0}, {10, 0}, {10, 10}, {5, 0.001}, {0, 10}}).simple);
}

TEST(ChartsIo, TextAndJson) {
  EXPECT_EQ(read_chart_ids("# ids\n0\n1 2\n\n3 # last\n", "c.txt"), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(read_chart_ids("[0,1,1]", "c.json"), (std::vector<int>{0, 1, 1}));
  EXPECT_EQ(read_chart_ids(" {\"face_chart\": [2, 0]}", "c.json"), (std::vector<int>{2, 0}));
  EXPECT_EQ(read_chart_ids(write_chart_ids({4, 5}), "x"), (std::vector<int>{4, 5}));
  EXPECT_THROW(read_chart_ids("0\n1x\n", "c.txt"), UserError);
  EXPECT_THROW(read_chart_ids("[0, \"a\"]", "c.json"), UserError);
  EXPECT_THROW(read_chart_ids("{\"x\": []}", "c.json"), UserError);
  try {
    read_chart_ids("0\n1\nbad\n", "c.txt");
    FAIL();
  } catch (const UserError& e) {
    EXPECT_EQ(e.line(), 3u);
  }
}
