// The nester: constraints honoured, degenerate input, edits, determinism, validity.
// Budgets are attempt counts (seconds = 0), so the tests are fast and deterministic.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/common/error.hpp"
#include "core/nest/nest.hpp"

using coverit::Cancelled;
using coverit::UserError;
using namespace coverit::nest;

namespace {

Polygon rect(double w, double h) { return {{0, 0}, {w, 0}, {w, h}, {0, h}}; }
Polygon ell() { return {{0, 0}, {3, 0}, {3, 1}, {1, 1}, {1, 3}, {0, 3}}; }
Polygon tri() { return {{0, 0}, {4, 0}, {0, 2}}; }

Problem small_problem() {
  Problem p;
  p.name = "small";
  p.container.width_mm = 10;
  p.items.push_back({"rect", rect(4, 2), 3, Rotations::list({0, 90, 180, 270}), false});
  p.items.push_back({"ell", ell(), 3, Rotations::list({0, 90, 180, 270}), false});
  p.items.push_back({"tri", tri(), 4, Rotations::list({0, 180}), false});
  return p;
}

NestOptions quick(std::uint64_t seed = 1, std::size_t attempts = 15) {
  NestOptions o;
  o.seconds = 0;
  o.max_attempts = attempts;
  o.threads = 2;
  o.seed = seed;
  return o;
}

// Minimum distance between two polygons (vertex to edge, both ways), for spacing tests.
double seg_dist(Point p, Point a, Point b) {
  const double ux = b.x - a.x, uy = b.y - a.y;
  const double t = std::clamp(((p.x - a.x) * ux + (p.y - a.y) * uy) / (ux * ux + uy * uy), 0.0, 1.0);
  return std::hypot(p.x - a.x - t * ux, p.y - a.y - t * uy);
}
double poly_dist(const Polygon& a, const Polygon& b) {
  double d = 1e300;
  for (int pass = 0; pass < 2; ++pass) {
    const Polygon& u = pass ? b : a;
    const Polygon& v = pass ? a : b;
    for (const Point& p : u)
      for (std::size_t i = 0; i < v.size(); ++i) d = std::min(d, seg_dist(p, v[i], v[(i + 1) % v.size()]));
  }
  return d;
}

void expect_sound(const Problem& p, const NestResult& r) {
  EXPECT_TRUE(r.valid);
  const LayoutCheck c = check_layout(p, r.layout);
  EXPECT_TRUE(c.valid) << (c.problems.empty() ? "" : c.problems.front());
  EXPECT_EQ(r.placed, r.demanded);
  EXPECT_GT(r.density, 0);
  EXPECT_LE(r.density, 1);
}

}  // namespace

TEST(Nest, SmallProblemValidAndBetterThanBaseline) {
  const Problem p = small_problem();
  const NestResult b = bottom_left_fill(p);
  expect_sound(p, b);
  const NestResult r = nest(p, quick());
  expect_sound(p, r);
  EXPECT_LE(r.strip_length_mm, b.strip_length_mm + 1e-9);
  EXPECT_EQ(r.sheets.size(), 1u);
  EXPECT_NEAR(r.density, r.sheets[0].utilization, 1e-12);
}

TEST(Nest, RotationsHonoured) {
  Problem p = small_problem();
  p.items[0].rotations = Rotations::list({90});
  p.items[1].rotations = Rotations::step(180);
  const NestResult r = nest(p, quick());
  expect_sound(p, r);
  for (const Placement& q : r.layout.placements) {
    if (q.item == 0) {
      EXPECT_DOUBLE_EQ(q.rotation_deg, 90);
    } else {
      EXPECT_TRUE(q.rotation_deg == 0 || q.rotation_deg == 180) << q.rotation_deg;
    }
    EXPECT_FALSE(q.mirrored);
  }
}

TEST(Nest, GrainOnlyZeroOrHalfTurn) {
  Problem p = small_problem();
  for (Item& it : p.items) it.rotations = Rotations::continuous();
  p.grain = Grain::Along;
  const NestResult r = nest(p, quick(3, 8));
  expect_sound(p, r);
  for (const Placement& q : r.layout.placements) EXPECT_TRUE(q.rotation_deg == 0 || q.rotation_deg == 180) << q.rotation_deg;
  // Without grain a continuous item may take other angles (grid of 15 degrees).
  p.grain = Grain::Free;
  expect_sound(p, nest(p, quick(3, 4)));
  // An item whose only rotation is 90 cannot follow the grain.
  p.grain = Grain::Along;
  p.items[0].rotations = Rotations::list({90});
  EXPECT_THROW(nest(p, quick()), UserError);
}

TEST(Nest, MirroringOnlyWhereAllowed) {
  Problem p = small_problem();
  p.items[1].mirror = true;
  const NestResult r = nest(p, quick(5));
  expect_sound(p, r);
  for (const Placement& q : r.layout.placements)
    if (q.mirrored) {
      EXPECT_EQ(q.item, 1u);
    }
}

TEST(Nest, SpacingHonoured) {
  Problem p = small_problem();
  p.spacing_mm = 0.5;
  const NestResult r = nest(p, quick());
  expect_sound(p, r);
  const auto& pl = r.layout.placements;
  for (std::size_t i = 0; i < pl.size(); ++i)
    for (std::size_t j = i + 1; j < pl.size(); ++j)
      EXPECT_GE(poly_dist(placed_shape(p, pl[i]), placed_shape(p, pl[j])), 0.5 - 1e-5) << i << " " << j;
}

TEST(Nest, MarginHonoured) {
  Problem p = small_problem();
  p.margin_mm = 1.5;
  const NestResult r = nest(p, quick());
  expect_sound(p, r);
  for (const Placement& q : r.layout.placements)
    for (const Point& v : placed_shape(p, q)) {
      EXPECT_GE(v.x, 1.5 - 1e-5);
      EXPECT_GE(v.y, 1.5 - 1e-5);
      EXPECT_LE(v.y, 10 - 1.5 + 1e-5);
    }
}

TEST(Nest, LockedPartsStay) {
  Problem p = small_problem();
  p.locked.push_back({0, 90, false, {6, 3}, 0});
  const NestResult r = nest(p, quick());
  expect_sound(p, r);
  std::size_t locked = 0;
  for (const Placement& q : r.layout.placements)
    if (q.locked) {
      ++locked;
      EXPECT_EQ(q.item, 0u);
      EXPECT_EQ(q.translation, (Point{6, 3}));
      EXPECT_DOUBLE_EQ(q.rotation_deg, 90);
    }
  EXPECT_EQ(locked, 1u);
  // Locked parts that overlap each other or leave the strip are refused.
  p.locked.push_back({0, 90, false, {6.5, 3}, 0});
  EXPECT_THROW(nest(p, quick()), UserError);
  p.locked.pop_back();
  p.locked.push_back({0, 0, false, {0, 9}, 0});
  EXPECT_THROW(nest(p, quick()), UserError);
}

TEST(Nest, ForbiddenRegionsAvoided) {
  Problem p = small_problem();
  p.forbidden.push_back({{{1, 3}, {3, 3}, {3, 6}, {1, 6}}, 0});
  p.forbidden.push_back({{{5, 0}, {6, 0}, {6, 10}, {5, 10}}, 0});  // a band across the strip
  const NestResult r = nest(p, quick());
  expect_sound(p, r);
}

TEST(Nest, DegenerateInput) {
  Problem p = small_problem();
  p.items[0].shape = {{0, 0}, {4, 0}, {4, 0}, {4, 2}, {2, 2}, {0, 2}, {0, 1}, {0, 0}};  // duplicates, collinear
  expect_sound(p, nest(p, quick()));
  Problem big = small_problem();
  big.items[0].shape = rect(12, 11);
  try {
    nest(big, quick());
    FAIL() << "too large accepted";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("larger"), std::string::npos) << e.what();
  }
  Problem flat = small_problem();
  flat.items[1].shape = {{0, 0}, {1, 0}, {2, 0}};
  EXPECT_THROW(nest(flat, quick()), UserError);
  Problem bow = small_problem();
  bow.items[1].shape = {{0, 0}, {2, 2}, {2, 0}, {0, 2}};
  EXPECT_THROW(nest(bow, quick()), UserError);
  Problem none = small_problem();
  none.items.clear();
  EXPECT_THROW(nest(none, quick()), UserError);
  Problem zero = small_problem();
  zero.container.width_mm = 0;
  EXPECT_THROW(nest(zero, quick()), UserError);
  // Tiny sliver item next to big ones: nests, no crash.
  Problem sliver = small_problem();
  sliver.items.push_back({"sliver", {{0, 0}, {5, 0}, {5, 0.001}}, 2, Rotations::list({0}), false});
  expect_sound(sliver, nest(sliver, quick(1, 5)));
  // A part exactly as wide as the strip.
  Problem exact = small_problem();
  exact.items.push_back({"wide", rect(2, 10), 1, Rotations::list({0}), false});
  expect_sound(exact, nest(exact, quick(1, 5)));
}

TEST(Nest, Edits) {
  const Problem p = small_problem();
  const NestResult r = nest(p, quick());
  ASSERT_GE(r.layout.placements.size(), 2u);
  // Onto another part: refused, layout unchanged.
  const Placement other = r.layout.placements[1];
  EditResult e = move_part(p, r, 0, other.translation, other.rotation_deg);
  if (r.layout.placements[0].item == other.item) {
    EXPECT_FALSE(e.accepted);
  }
  EXPECT_TRUE(e.result.valid);
  EXPECT_TRUE(check_layout(p, e.result.layout).valid);
  // To free space beyond the strip end: accepted, the strip gets longer.
  const double far = r.strip_length_mm + 5;
  e = move_part(p, r, 0, {far, 0}, 0);
  if (p.items[r.layout.placements[0].item].rotations.angles_deg.size() == 4) {
    // rect or ell: y = 0 keeps it inside (their outlines start at y = 0 at 0 degrees).
    EXPECT_TRUE(e.accepted) << (e.problems.empty() ? "" : e.problems.front());
    EXPECT_GT(e.result.strip_length_mm, r.strip_length_mm);
  }
  // Onto another part with re-compaction: the edited part stays, the rest moves away.
  EditOptions eo;
  eo.recompact = true;
  eo.seconds = 0.5;
  e = move_part(p, r, 0, other.translation, other.rotation_deg, eo);
  ASSERT_TRUE(e.accepted) << (e.problems.empty() ? "" : e.problems.front());
  EXPECT_TRUE(check_layout(p, e.result.layout).valid);
  bool found = false;
  for (const Placement& q : e.result.layout.placements)
    found = found || (q.item == r.layout.placements[0].item && q.translation == other.translation);
  EXPECT_TRUE(found);
  // Locked parts cannot be moved.
  Problem pl = p;
  pl.locked.push_back({0, 0, false, {0, 0}, 0});
  const NestResult rl = nest(pl, quick(1, 3));
  std::size_t li = 0;
  while (!rl.layout.placements[li].locked) ++li;
  EXPECT_THROW(move_part(pl, rl, li, {20, 0}, 0), UserError);
  // A rotation the item does not allow.
  EXPECT_THROW(move_part(p, r, 0, {far, 0}, 45), UserError);
}

TEST(Nest, DeterministicPerSeed) {
  const Problem p = small_problem();
  const NestResult a = nest(p, quick(7, 12));
  const NestResult b = nest(p, quick(7, 12));
  ASSERT_EQ(a.layout.placements.size(), b.layout.placements.size());
  for (std::size_t i = 0; i < a.layout.placements.size(); ++i) {
    EXPECT_EQ(a.layout.placements[i].translation, b.layout.placements[i].translation) << i;
    EXPECT_EQ(a.layout.placements[i].rotation_deg, b.layout.placements[i].rotation_deg) << i;
  }
  EXPECT_EQ(a.strip_length_mm, b.strip_length_mm);
}

TEST(Nest, SheetsMode) {
  Problem p = small_problem();
  p.container.sheet_length_mm = 5;
  p.forbidden.push_back({{{4, 4}, {5, 4}, {5, 5}, {4, 5}}, 1});
  const NestResult r = nest(p, quick(1, 5));
  expect_sound(p, r);
  EXPECT_GE(r.sheets.size(), 2u);
  for (const Placement& q : r.layout.placements)
    for (const Point& v : placed_shape(p, q)) EXPECT_LE(v.x, 5 + 1e-5);
}

TEST(Nest, AlwaysValidOnRandomShapes) {
  std::mt19937 g(42);
  std::uniform_real_distribution<double> u(0.5, 2.0);
  for (int trial = 0; trial < 4; ++trial) {
    Problem p;
    p.container.width_mm = 8;
    for (int k = 0; k < 5; ++k) {
      Polygon star;
      const int n = 5 + k;
      for (int i = 0; i < n; ++i) {
        const double a = 2 * 3.14159265358979 * i / n;
        const double r = (i % 2 ? 0.5 : 1.0) * u(g);
        star.push_back({r * std::cos(a), r * std::sin(a)});
      }
      p.items.push_back({"s" + std::to_string(k), star, 3, k % 2 ? Rotations::step(90) : Rotations::continuous(), false});
    }
    p.spacing_mm = trial % 2 ? 0.1 : 0;
    expect_sound(p, nest(p, quick(static_cast<std::uint64_t>(trial), 6)));
  }
}

TEST(Nest, ProgressAndCancellation) {
  const Problem p = small_problem();
  NestOptions o = quick(1, 1000000);
  o.seconds = 30;
  int calls = 0;
  o.progress = [&](std::string_view, double) { return ++calls < 3; };
  EXPECT_THROW(nest(p, o), Cancelled);
  // A time budget ends the search.
  NestOptions t;
  t.seconds = 0.3;
  const NestResult r = nest(p, t);
  expect_sound(p, r);
  EXPECT_LT(r.seconds, 3);
  NestOptions bad;
  bad.seconds = 0;
  EXPECT_THROW(nest(p, bad), UserError);
}

// A part longer than the shortest strip it allows in its other orientation: shrinking
// the strip must turn it (an earlier version clamped it into an empty range, outside the
// strip, and the search's layout failed the exact check).
TEST(Nest, LongPartIsTurnedWhenTheStripShrinksBelowIt) {
  Problem p;
  p.name = "long";
  p.container.width_mm = 50;
  p.margin_mm = 1;
  p.items.push_back({"long", rect(40, 8), 1, Rotations::list({0, 90, 180, 270}), false});
  p.items.push_back({"sq", rect(6, 6), 8, Rotations::list({0, 90}), false});
  // Start from a row (the long part lying along the strip) so the search has to shrink
  // below 40 mm to improve.
  const NestResult r = nest(p, quick(5, 20));
  expect_sound(p, r);
  for (const std::string& d : r.diagnostics) EXPECT_EQ(d.find("failed the exact check"), std::string::npos) << d;
  EXPECT_LT(r.strip_length_mm, 40.0);  // only possible with the long part across the strip
}

TEST(NestSpacing, RoundJoinChordsNeverBringPartsCloserThanTheSpacing) {
  // The nine felt patches of the bunny at 10 mm (5 mm allowance) on a 500 mm roll with
  // 2 mm spacing: the bottom-left fill once placed two of them 0.0007 mm closer than the
  // spacing (the last chord of a round join in the offset no-fit polygon cut inside the
  // arc), the exact check refused the layout and the nester fell back to a row.
  const std::vector<Polygon> patches = {
      {{16.8522, -5.7467}, {20.0433, 3.0311}, {16.2986, 11.4723}, {4.7375, 15.7966}, {-3.8851, 13.2008}, {-5.8457, 6.4945}, {-5.0896, 2.3444}, {-1.4623, -4.9559}, {9.7672, -6.1548}},
      {{9.4102, -4.6340}, {12.9578, -4.7881}, {11.2448, 1.8612}, {14.5422, 8.7795}, {4.9599, 9.6978}, {1.4622, 11.6332}, {-7.3451, 6.5013}, {-4.2156, -2.6080}, {0.9736, -5.8403}, {9.3782, -6.1914}},
      {{7.6078, -4.5670}, {14.0599, 4.6665}, {18.0133, 5.8702}, {17.9498, 11.8845}, {14.9069, 22.0384}, {13.1022, 20.5117}, {12.3433, 22.2107}, {9.2913, 18.8644}, {8.1508, 19.3942}, {3.1551, 15.5642}, {-6.3799, 5.7275}, {-4.0044, -1.1157}, {-2.4578, -1.2228}, {-2.1715, -3.8365}, {2.8741, -5.9292}},
      {{5.6935, -5.5425}, {13.5773, -1.1084}, {11.1708, 2.4672}, {12.2094, 3.5277}, {9.3843, 9.1751}, {5.1935, 13.6837}, {2.6903, 12.3709}, {-0.2588, 15.1932}, {-3.3349, 11.4872}, {-6.5151, 5.4096}, {-2.3518, -1.7232}, {-2.9637, -5.5971}},
      {{13.6543, -4.1956}, {16.1351, 6.0815}, {14.1905, 10.3449}, {11.2231, 11.9520}, {10.4846, 11.3976}, {7.9503, 16.8987}, {3.5680, 14.6468}, {1.4569, 15.7485}, {-5.1192, 8.5999}, {-6.4257, 2.4177}, {-4.0439, -2.8831}, {6.7844, -6.3787}},
      {{4.5725, -5.2723}, {5.2598, -4.0812}, {7.7960, -6.2750}, {14.1908, -3.9858}, {16.5854, 1.7238}, {17.5615, 6.9898}, {15.1602, 10.8433}, {12.7960, 12.3513}, {4.3618, 13.6380}, {-0.6765, 10.6630}, {-6.0180, 4.6513}, {-4.6770, -1.1550}, {1.6402, -6.7012}},
      {{9.9165, -0.2685}, {10.3420, 3.3118}, {7.9393, 8.6410}, {-5.3915, 10.4332}, {-6.0348, 2.6892}, {-4.0409, -4.0909}, {8.4826, -6.3866}},
      {{8.2271, -5.2345}, {15.3670, 1.0914}, {9.2608, 6.7998}, {9.7934, 9.1521}, {8.2770, 9.2790}, {7.6031, 12.8833}, {5.2777, 11.1400}, {2.6681, 15.1517}, {0.2956, 10.6373}, {-1.6640, 10.3177}, {-4.0225, 8.6406}, {-6.3528, 1.1478}, {4.4567, -5.7192}},
      {{0.0000, 0.0000}, {50.0000, 0.0000}, {50.0000, 50.0000}, {0.0000, 50.0000}},
  };
  Problem p;
  p.container.width_mm = 500;
  p.spacing_mm = 2;
  p.margin_mm = 5;
  for (std::size_t i = 0; i < patches.size(); ++i)
    p.items.push_back({"patch " + std::to_string(i), patches[i], 1, Rotations::step(90), false});
  for (const NestResult& r : {bottom_left_fill(p), nest(p, quick(1, 10))}) {
    ASSERT_TRUE(r.valid);
    for (const std::string& d : r.diagnostics) EXPECT_EQ(d.find("failed the exact check"), std::string::npos) << d;
    EXPECT_LT(r.strip_length_mm, 120) << "a nested layout, not the fallback row (about 255 mm)";
  }
}
