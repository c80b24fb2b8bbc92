// The "Done when" lines of the cut-planning issue, on the simulators' recordings:
// a compensated square and star cut by the GRBL simulator's trailing knife (3 mm) with
// every corner within 0.1 mm (more than 1 mm without compensation); closed outlines closed
// and overcut by the requested length; pen labels before any knife move on the same part;
// forward-only order never travelling back more than the option.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "devices/plan/loop.hpp"
#include "devices/plan/plan.hpp"
#include "tests/devices/sim_fixture.hpp"

using namespace coverit;
using namespace coverit::devices;
using namespace coverit::test;

namespace {

double d(PointMm a, PointMm b) { return std::hypot(a.x - b.x, a.y - b.y); }

double seg_dist(PointMm p, PointMm a, PointMm b) {
  const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
  const double t = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
  return std::hypot(a.x + t * dx - p.x, a.y + t * dy - p.y);
}

double dist_to_polyline(PointMm p, const PolylineMm& l) {
  double best = 1e300;
  for (std::size_t i = 1; i < l.size(); ++i) best = std::min(best, seg_dist(p, l[i - 1], l[i]));
  if (l.size() == 1) best = d(p, l[0]);
  return best;
}

LayoutSheet sheet_of(std::vector<PolylineMm> outlines, double w, double l) {
  LayoutSheet s;
  s.width_mm = w;
  s.length_mm = l;
  for (auto& o : outlines) {
    s.part_ids.push_back(std::to_string(s.outlines.size() + 1));
    s.outlines.push_back(std::move(o));
  }
  s.markings.resize(s.outlines.size());
  s.labels.resize(s.outlines.size());
  return s;
}

PolylineMm square(PointMm c, double side) {
  const double h = side / 2;
  return {{c.x - h, c.y - h}, {c.x + h, c.y - h}, {c.x + h, c.y + h}, {c.x - h, c.y + h}, {c.x - h, c.y - h}};
}

PolylineMm star(PointMm c, double outer, double inner, int points) {
  PolylineMm p;
  for (int i = 0; i < 2 * points; ++i) {
    const double a = M_PI * i / points + 0.1;
    const double r = i % 2 ? inner : outer;
    p.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
  p.push_back(p.front());
  return p;
}

/// Runs every step of a plan on one simulator (one driver run per step).
SimRun run_plan(const CutterProfile& p, simulators::SimOptions so, const CutPlan& plan) {
  SimRun r;
  auto server = simulators::SimServer::on_pty(p, so);
  devices::LineSettings ls;
  ls.baud = p.serial ? p.serial->baud : 115200;
  auto t = devices::make_termios_transport(server->path(), ls);
  EXPECT_TRUE(t->open(devices::deadline_in(std::chrono::seconds(2))).ok());
  auto driver = devices::make_driver(p);
  for (const ToolPath& step : plan.steps) {
    devices::JobControl control;
    devices::RunOptions o;
    o.deadline = devices::Clock::now() + std::chrono::seconds(60);
    o.stall_timeout = std::chrono::milliseconds(3000);
    r.result = driver->run(step, *t, control, o);
    if (!r.result.ok()) break;
  }
  t->close(devices::deadline_in(std::chrono::seconds(1)));
  server->stop();
  r.stats = server->stats();
  r.rec = server->recording();
  return r;
}

struct CornerErrors {
  double worst_corner = 0;     ///< largest distance from an intended corner to the cut
  double worst_deviation = 0;  ///< largest distance of the cut from the intended outline
  double tip_length = 0;
};

/// The tip polyline of each part (recording order = plan order) against its outline.
CornerErrors measure(const std::vector<PolylineMm>& outlines, const CutPlan& plan, const simulators::Recording& rec) {
  CornerErrors e;
  const auto& own = plan.owners.back();
  EXPECT_EQ(rec.tip.size(), own.size());
  for (std::size_t i = 0; i < own.size() && i < rec.tip.size(); ++i) {
    if (own[i] == SIZE_MAX) continue;  // the pre-cut
    const PolylineMm& o = outlines[own[i]];
    const PolylineMm& tip = rec.tip[i];
    for (std::size_t k = 0; k + 1 < o.size(); ++k) e.worst_corner = std::max(e.worst_corner, dist_to_polyline(o[k], tip));
    for (const PointMm& q : tip) e.worst_deviation = std::max(e.worst_deviation, dist_to_polyline(q, o));
    e.tip_length += polyline_length(tip);
  }
  return e;
}

simulators::SimOptions knife_sim(double initial_deg) {
  simulators::SimOptions so;
  so.speed_factor = 200;
  so.knife_offset_mm = 3;
  so.initial_blade_deg = initial_deg;
  return so;
}

}  // namespace

TEST(PlanDoneWhen, TrailingKnifeCornersWithinATenthCompensatedOverOneMillimetreWithout) {
  const CutterProfile p = shipped("grbl-drag-knife");
  const std::vector<std::pair<const char*, PolylineMm>> shapes = {{"square", square({80, 80}, 40)}, {"star", star({180, 200}, 40, 18, 5)}};
  for (const auto& [name, outline] : shapes) {
    const LayoutSheet s = sheet_of({outline}, 300, 400);
    PlanOptions on;
    on.blade_offset_mm = 3;
    on.overcut_mm = 1;
    const CutPlan comp = plan_cuts(s, p, on);
    ASSERT_TRUE(comp.compensated);
    PlanOptions off = on;
    off.compensation = Compensation::Off;
    const CutPlan raw = plan_cuts(s, p, off);
    ASSERT_FALSE(raw.compensated);
    for (double initial : {0.0, 135.0, 250.0}) {  // the blade's direction before the job is unknown to the planner
      const SimRun a = run_plan(p, knife_sim(initial), comp);
      ASSERT_TRUE(a.result.ok()) << a.result.error;
      const SimRun b = run_plan(p, knife_sim(initial), raw);
      ASSERT_TRUE(b.result.ok()) << b.result.error;
      const CornerErrors ea = measure(s.outlines, comp, a.rec), eb = measure(s.outlines, raw, b.rec);
      std::printf("%-6s blade %5.0f deg: compensated worst corner %.4f mm (deviation %.4f), uncompensated %.3f mm (deviation %.3f)\n", name,
                  initial, ea.worst_corner, ea.worst_deviation, eb.worst_corner, eb.worst_deviation);
      EXPECT_LE(ea.worst_corner, 0.1) << name << " at " << initial;
      EXPECT_LE(ea.worst_deviation, 0.1) << name << " at " << initial;
      EXPECT_GT(eb.worst_corner, 1.0) << name << " at " << initial;
      // the tip's own cut: once round plus the overcut
      EXPECT_NEAR(ea.tip_length, polyline_length(s.outlines[0]) + 1.0, 0.2) << name;
    }
  }
}

TEST(PlanDoneWhen, ClosedOutlinesAreClosedAndOvercutByTheRequestedLength) {
  const CutterProfile p = shipped("silhouette-cameo-4");  // GP-GL: the firmware compensates, the recording is the cut
  const std::vector<PolylineMm> parts = patches(12, 14);
  const LayoutSheet s = sheet_of(parts, 300, 300);
  for (const auto& [passes, overcut] : std::vector<std::pair<int, double>>{{1, 2.0}, {2, 0.7}}) {
    PlanOptions o;
    o.passes = passes;
    o.overcut_mm = overcut;
    const CutPlan plan = plan_cuts(s, p, o);
    simulators::SimOptions so;
    so.speed_factor = 200;
    so.backpressure = true;
    const SimRun r = run_plan(p, so, plan);
    ASSERT_TRUE(r.result.ok()) << r.result.error;
    ASSERT_EQ(r.rec.cuts.size(), parts.size());
    const double res = 1.0 / p.units_per_mm;  // 0.05 mm device step
    for (std::size_t i = 0; i < r.rec.cuts.size(); ++i) {
      const PolylineMm& cut = r.rec.cuts[i];
      const PolylineMm& outline = parts[plan.owners.back()[i]];
      const double perimeter = polyline_length(outline);
      // every recorded point lies on the outline
      for (const PointMm& q : cut) EXPECT_LE(dist_to_polyline(q, outline), 2 * res);
      // the start is a vertex of the outline, and the cut comes back to it after each pass
      const PointMm start = cut.front();
      double along = 0;
      int returns = 0;
      for (std::size_t k = 1; k < cut.size(); ++k) {
        along += d(cut[k - 1], cut[k]);
        if (d(cut[k], start) <= 2 * res && along > perimeter / 2) ++returns;
      }
      EXPECT_EQ(returns, passes) << "part " << i << ": the loop does not close (end meets start)";
      // and goes on past it by the overcut
      EXPECT_NEAR(polyline_length(cut), passes * perimeter + overcut, 4 * res) << "part " << i;
      EXPECT_NEAR(d(cut.back(), start), overcut, 2 * res + 1e-9) << "part " << i;  // the first edges are longer than the overcut
    }
  }
}

TEST(PlanDoneWhen, PenLabelsComeBeforeAnyKnifeMoveOnTheSamePart) {
  const CutterProfile p = shipped("silhouette-cameo-4");  // knife in holder 1, pen in holder 2
  const std::vector<PolylineMm> parts = patches(10, 16);
  LayoutSheet s = sheet_of(parts, 300, 300);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    PointMm c{0, 0};
    for (std::size_t i = 0; i + 1 < parts[k].size(); ++i) c.x += parts[k][i].x / 7, c.y += parts[k][i].y / 7;
    s.labels[k].push_back({std::to_string(k + 1), c, 4, 0});
    s.markings[k].push_back({parts[k][0], {parts[k][0].x + 1, parts[k][0].y}});
  }
  const CutPlan plan = plan_cuts(s, p);
  ASSERT_EQ(plan.steps.size(), 2u);
  simulators::SimOptions so;
  so.speed_factor = 200;
  so.backpressure = true;
  const SimRun r = run_plan(p, so, plan);
  ASSERT_TRUE(r.result.ok()) << r.result.error;
  ASSERT_EQ(r.rec.tools.size(), r.rec.cuts.size());
  const int pen_slot = p.find_tool("pen")->slot, knife_slot = p.find_tool("knife")->slot;
  std::vector<std::size_t> first_knife(parts.size(), SIZE_MAX), last_pen(parts.size(), 0), pens(parts.size(), 0);
  for (std::size_t i = 0; i < r.rec.cuts.size(); ++i) {
    const PolylineMm& c = r.rec.cuts[i];
    // the part this polyline is on: the outline nearest its first point
    std::size_t best = 0;
    double bd = 1e300;
    for (std::size_t k = 0; k < parts.size(); ++k) {
      PointMm centre{0, 0};
      for (std::size_t j = 0; j + 1 < parts[k].size(); ++j) centre.x += parts[k][j].x / 7, centre.y += parts[k][j].y / 7;
      const double dk = r.rec.tools[i] == knife_slot ? dist_to_polyline(c.front(), parts[k]) : d(c.front(), centre) - 8;
      if (dk < bd) bd = dk, best = k;
    }
    if (r.rec.tools[i] == knife_slot) first_knife[best] = std::min(first_knife[best], i);
    else if (r.rec.tools[i] == pen_slot) last_pen[best] = std::max(last_pen[best], i), ++pens[best];
  }
  for (std::size_t k = 0; k < parts.size(); ++k) {
    EXPECT_GT(pens[k], 0u) << "part " << k << " has no pen strokes";
    ASSERT_NE(first_knife[k], SIZE_MAX) << "part " << k << " was not cut";
    EXPECT_LT(last_pen[k], first_knife[k]) << "part " << k;
  }
}

TEST(PlanDoneWhen, ForwardOnlyNeverTravelsBackMoreThanTheOption) {
  const CutterProfile p = shipped("silhouette-cameo-4");
  std::mt19937 rng(3);
  std::vector<PolylineMm> parts;
  for (int k = 0; k < 30; ++k) {  // a 5 x 6 grid of squares and stars, in shuffled file order
    const PointMm c{30.0 + 50 * (k % 5), 30.0 + 60 * (k / 5)};
    parts.push_back(k % 2 ? square(c, 30) : star(c, 20, 9, 5));
  }
  std::shuffle(parts.begin(), parts.end(), rng);
  const LayoutSheet s = sheet_of(parts, 300, 400);
  for (double max_back : {5.0, 25.0}) {
    PlanOptions o;
    o.forward_only = true;
    o.max_back_mm = max_back;
    const CutPlan plan = plan_cuts(s, p, o);
    EXPECT_LE(plan.stats.max_back_mm, max_back + 1e-9);
    simulators::SimOptions so;
    so.speed_factor = 400;
    so.backpressure = true;
    const SimRun r = run_plan(p, so, plan);
    ASSERT_TRUE(r.result.ok()) << r.result.error;
    ASSERT_EQ(r.rec.cuts.size(), parts.size());
    double far = 0, worst = 0;
    for (const PolylineMm& c : r.rec.cuts) {
      worst = std::max(worst, far - c.front().y);  // where this travel ended, behind the furthest point so far
      for (const PointMm& q : c) far = std::max(far, q.y);
    }
    std::printf("forward-only, option %.0f mm: largest back travel %.3f mm\n", max_back, worst);
    EXPECT_LE(worst, max_back + 0.05) << "option " << max_back;
  }
  // the free order does go back much more (the check above is not vacuous)
  const CutPlan free = plan_cuts(s, p);
  EXPECT_GT(free.stats.max_back_mm, 25);
}
