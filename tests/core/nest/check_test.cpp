// The exact layout check, outline cleaning and the ESICUP reader.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/nest/esicup.hpp"
#include "core/nest/nest.hpp"

using coverit::Cancelled;
using coverit::UserError;
using namespace coverit::nest;

namespace {

Polygon square(double s) { return {{0, 0}, {s, 0}, {s, s}, {0, s}}; }

Problem two_squares() {
  Problem p;
  p.container.width_mm = 10;
  p.items.push_back({"sq", square(2), 2, Rotations::list({0, 90}), false});
  return p;
}

Layout at(Point a, Point b) {
  Layout l;
  l.placements.push_back({0, 0, false, a, 0, false});
  l.placements.push_back({0, 0, false, b, 0, false});
  return l;
}

}  // namespace

TEST(NestCheck, CatchesOverlapAndAcceptsTouching) {
  const Problem p = two_squares();
  EXPECT_FALSE(check_layout(p, at({0, 0}, {1, 1})).valid);
  EXPECT_EQ(check_layout(p, at({0, 0}, {1, 1})).overlaps, 1u);
  EXPECT_TRUE(check_layout(p, at({0, 0}, {2, 0})).valid);        // edge to edge
  EXPECT_TRUE(check_layout(p, at({0, 0}, {2, 2})).valid);        // corner to corner
  EXPECT_TRUE(check_layout(p, at({0, 0}, {0, 2})).valid);
  // Within the tolerance (1e-6 of the width = 1e-5 mm) is not an overlap; beyond it is.
  EXPECT_TRUE(check_layout(p, at({0, 0}, {2 - 2e-6, 0})).valid);
  EXPECT_FALSE(check_layout(p, at({0, 0}, {2 - 1e-4, 0})).valid);
  // Identical positions.
  EXPECT_FALSE(check_layout(p, at({3, 3}, {3, 3})).valid);
}

TEST(NestCheck, ContainmentAndMargin) {
  Problem p = two_squares();
  EXPECT_FALSE(check_layout(p, at({0, -0.1}, {4, 0})).valid);
  EXPECT_FALSE(check_layout(p, at({0, 8.5}, {4, 0})).valid);
  EXPECT_FALSE(check_layout(p, at({-0.5, 0}, {4, 0})).valid);
  p.margin_mm = 1;
  EXPECT_FALSE(check_layout(p, at({0.5, 1}, {4, 1})).valid);
  EXPECT_TRUE(check_layout(p, at({1, 1}, {4, 7})).valid);
  EXPECT_FALSE(check_layout(p, at({1, 1}, {4, 7.5})).valid);
  p.container.sheet_length_mm = 6;
  EXPECT_TRUE(check_layout(p, at({1, 1}, {3, 1})).valid);
  EXPECT_FALSE(check_layout(p, at({1, 1}, {3.5, 1})).valid);
}

TEST(NestCheck, Spacing) {
  Problem p = two_squares();
  p.spacing_mm = 1;
  EXPECT_FALSE(check_layout(p, at({0, 0}, {2.5, 0})).valid);
  EXPECT_TRUE(check_layout(p, at({0, 0}, {3, 0})).valid);
  EXPECT_TRUE(check_layout(p, at({0, 0}, {2.71, 2.71})).valid);   // corner gap 1.004
  EXPECT_FALSE(check_layout(p, at({0, 0}, {2.6, 2.6})).valid);    // corner gap 0.85
}

TEST(NestCheck, RotationsGrainDemandForbidden) {
  Problem p = two_squares();
  Layout l = at({0, 0}, {4, 0});
  l.placements[1].rotation_deg = 45;
  l.placements[1].translation = {5, 3};
  EXPECT_EQ(check_layout(p, l).bad_orientation, 1u);
  l.placements[1].rotation_deg = 90;
  l.placements[1].translation = {6, 0};
  EXPECT_TRUE(check_layout(p, l).valid);
  p.grain = Grain::Along;
  EXPECT_FALSE(check_layout(p, l).valid);
  p.grain = Grain::Free;
  l.placements[1].mirrored = true;
  EXPECT_FALSE(check_layout(p, l).valid);  // mirroring not allowed
  l.placements[1].mirrored = false;
  l.placements.push_back({0, 0, false, {9, 0}, 0, false});
  EXPECT_EQ(check_layout(p, l).demand_exceeded, 1u);
  l.placements.pop_back();
  p.forbidden.push_back({{{1, 1}, {1.5, 1}, {1.5, 1.5}}, 0});
  EXPECT_FALSE(check_layout(p, l).valid);
  p.forbidden[0].shape = {{2.5, 1}, {3, 1}, {3, 1.5}};
  EXPECT_TRUE(check_layout(p, l).valid);
}

TEST(NestClean, DuplicatesCollinearOrientation) {
  const Polygon in{{0, 0}, {0, 0}, {1, 0}, {2, 0}, {2, 2}, {2, 2}, {0, 2}, {0, 1}, {0, 0}};
  const Polygon c = clean_polygon(in, "t");
  EXPECT_EQ(c.size(), 4u);
  EXPECT_DOUBLE_EQ(polygon_area(c), 4.0);
  // Clockwise in, counter-clockwise out.
  const Polygon cw{{0, 0}, {0, 2}, {2, 2}, {2, 0}};
  const Polygon ccw = clean_polygon(cw, "t");
  double a = 0;
  for (std::size_t i = 0; i < ccw.size(); ++i) {
    const Point& u = ccw[i];
    const Point& v = ccw[(i + 1) % ccw.size()];
    a += u.x * v.y - v.x * u.y;
  }
  EXPECT_GT(a, 0);
  // A spike (zero-area sliver) is removed.
  const Polygon spike{{0, 0}, {2, 0}, {2, 1}, {5, 1}, {2, 1}, {2, 2}, {0, 2}};
  EXPECT_DOUBLE_EQ(polygon_area(clean_polygon(spike, "t")), 4.0);
}

TEST(NestClean, RejectsWhatCannotBeCleaned) {
  EXPECT_THROW(clean_polygon({{0, 0}, {1, 1}}, "t"), UserError);
  EXPECT_THROW(clean_polygon({{0, 0}, {1, 1}, {2, 2}, {3, 3}}, "t"), UserError);  // collinear
  EXPECT_THROW(clean_polygon({{1, 1}, {1, 1}, {1, 1}}, "t"), UserError);
  EXPECT_THROW(clean_polygon({{0, 0}, {1, 0}, {std::numeric_limits<double>::quiet_NaN(), 1}}, "t"), UserError);
  try {
    clean_polygon({{0, 0}, {2, 2}, {2, 0}, {0, 2}}, "item 7");  // bow tie
    FAIL() << "bow tie accepted";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("item 7"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("itself"), std::string::npos) << e.what();
  }
  // Two squares touching at one corner, traced as one outline: self-touching.
  EXPECT_THROW(clean_polygon({{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}, {1, 2}, {1, 1}, {0, 1}}, "t"), UserError);
}

TEST(NestEsicup, ReadsASmallInstance) {
  const std::string j = R"({"name":"tiny","strip_height":10.0,"items":[
    {"id":0,"demand":2,"allowed_orientations":[0.0,180.0],"shape":{"type":"simple_polygon","data":[[0,0],[3,0],[3,2],[0,2],[0,0]]}},
    {"id":1,"demand":1,"shape":{"type":"simple_polygon","data":[[0,0],[2,0],[1,2],[0,0]]}}]})";
  const Problem p = read_esicup(j, "tiny.json");
  EXPECT_EQ(p.name, "tiny");
  EXPECT_DOUBLE_EQ(p.container.width_mm, 10);
  ASSERT_EQ(p.items.size(), 2u);
  EXPECT_EQ(p.items[0].demand, 2u);
  EXPECT_EQ(p.items[0].rotations.kind, RotationKind::List);
  EXPECT_EQ(p.items[0].rotations.angles_deg.size(), 2u);
  EXPECT_EQ(p.items[1].rotations.kind, RotationKind::Continuous);
  EXPECT_DOUBLE_EQ(polygon_area(p.items[0].shape), 6);
}

TEST(NestEsicup, BadFieldsNamed) {
  auto msg = [](const std::string& j) {
    try {
      read_esicup(j, "bad.json");
    } catch (const UserError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(msg("{").find("bad.json"), std::string::npos);
  EXPECT_NE(msg(R"({"items":[]})").find("strip_height"), std::string::npos);
  EXPECT_NE(msg(R"({"strip_height":-1,"items":[]})").find("strip_height"), std::string::npos);
  const std::string m = msg(R"({"strip_height":5,"items":[{"demand":1,"shape":{"data":[[0,0],[1,"x"],[1,1]]}}]})");
  EXPECT_NE(m.find("items[0].shape.data[1]"), std::string::npos) << m;
  EXPECT_NE(m.find("bad.json"), std::string::npos) << m;
  EXPECT_NE(msg(R"({"strip_height":5,"items":[{"demand":-2,"shape":{"data":[[0,0],[1,0],[1,1]]}}]})").find("items[0].demand"),
            std::string::npos);
  EXPECT_NE(msg(R"({"strip_height":5,"items":[{"shape":{"data":[[0,0],[1,1],[2,2]]}}]})").find("zero area"),
            std::string::npos);
}

TEST(NestEsicup, ReadsTheSharedInstances) {
  const std::filesystem::path dir = COVERIT_ESICUP_DIR;
  ASSERT_TRUE(std::filesystem::exists(dir / "shapes0.json")) << dir;
  const Problem p = read_esicup(coverit::read_file_bytes(dir / "shapes0.json"), "shapes0.json");
  std::size_t n = 0;
  for (const Item& it : p.items) n += it.demand;
  EXPECT_EQ(n, 43u);
  EXPECT_NEAR(p.container.width_mm, 40.004, 1e-9);
}
