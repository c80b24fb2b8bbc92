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
  const NestResult r = nest(p, quick(5, 60));
  expect_sound(p, r);
  for (const std::string& d : r.diagnostics) EXPECT_EQ(d.find("failed the exact check"), std::string::npos) << d;
  EXPECT_LT(r.strip_length_mm, 40.0);  // only possible with the long part across the strip
}
