// devices/plan without a device: drag-knife geometry, loops, order, Hershey text, layout
// input (JSON and layout.svg), fit errors and clamping.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/common/error.hpp"
#include "devices/plan/drag_knife.hpp"
#include "devices/plan/hershey.hpp"
#include "devices/plan/layout_input.hpp"
#include "devices/plan/loop.hpp"
#include "devices/plan/order.hpp"
#include "devices/plan/plan.hpp"
#include "devices/plan/polyline_simplify.hpp"

using namespace coverit;
using namespace coverit::devices;

namespace {

CutterProfile shipped(const std::string& id) {
  return find_cutter_profile(std::filesystem::path(COVERIT_TEST_SOURCE_DIR) / "firmware_profiles" / "cutters", id);
}

double d(PointMm a, PointMm b) { return std::hypot(a.x - b.x, a.y - b.y); }

PolylineMm rect(double x, double y, double w, double h) { return {{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}, {x, y}}; }

LayoutSheet sheet_of(std::vector<PolylineMm> outlines, double w = 200, double l = 200) {
  LayoutSheet s;
  s.width_mm = w;
  s.length_mm = l;
  for (auto& o : outlines) {
    s.part_ids.push_back("p" + std::to_string(s.outlines.size()));
    s.outlines.push_back(std::move(o));
  }
  s.markings.resize(s.outlines.size());
  s.labels.resize(s.outlines.size());
  return s;
}

}  // namespace

TEST(DragKnife, HolderRunsAheadAndSwivelsAroundEachCorner) {
  const PolylineMm tip{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  DragKnifeOptions o;
  o.offset_mm = 2;
  const DragKnifeResult r = compensate_drag_knife(tip, std::nullopt, o);
  EXPECT_EQ(r.swivels, 2u);
  ASSERT_GE(r.holder.size(), 4u);
  EXPECT_LT(d(r.holder.front(), {2, 0}), 1e-9);   // r ahead along the first segment
  EXPECT_LT(d(r.holder.back(), {0 - 2, 10}), 1e-9);  // r past the end along the last one
  // Every holder point is either on a shifted segment or on an arc of radius r around a corner.
  for (const PointMm& h : r.holder) {
    const double to_corner = std::min(d(h, {10, 0}), d(h, {10, 10}));
    const bool on_line = std::abs(h.y) < 1e-9 || std::abs(h.x - 10) < 1e-9 || std::abs(h.y - 10) < 1e-9;
    EXPECT_TRUE(on_line || std::abs(to_corner - 2) < 1e-9) << h.x << "," << h.y;
  }
  EXPECT_LT(d(r.blade_dir, {-1, 0}), 1e-9);
  // A known blade direction: lowered r along it, then turned onto the first segment.
  const DragKnifeResult k = compensate_drag_knife(tip, PointMm{0, 1}, o);
  EXPECT_LT(d(k.holder.front(), {0, 2}), 1e-9);
  EXPECT_EQ(k.swivels, 3u);
  // Shallow turns below the threshold get no arc.
  const DragKnifeResult s = compensate_drag_knife({{0, 0}, {10, 0}, {20, 0.5}}, std::nullopt, o);
  EXPECT_EQ(s.swivels, 0u);
}

TEST(Loop, PassesAndOvercutAreOneContinuousPath) {
  const PolylineMm sq = rect(0, 0, 10, 20);  // perimeter 60
  LoopOptions o;
  o.passes = 2;
  o.overcut_mm = 3;
  const PolylineMm p = loop_cut_path(sq, 2, o);
  EXPECT_EQ(p.front(), (PointMm{10, 20}));
  EXPECT_NEAR(polyline_length(p), 2 * 60 + 3, 1e-9);
  EXPECT_LT(d(p.back(), {7, 20}), 1e-9);  // 3 mm along the edge after the start corner
  o.passes = 1;
  o.overcut_mm = 0;
  o.lead_in_mm = 2;
  const PolylineMm q = loop_cut_path(sq, 0, o);
  EXPECT_LT(d(q.front(), {-2, 0}), 1e-9);  // on the first edge's extension, outside
  EXPECT_NEAR(polyline_length(q), 62, 1e-9);
  EXPECT_EQ(loop_corners(sq, 30, true).size(), 4u);
}

TEST(Simplify, MergesSmallSegmentsAndKeepsCorners) {
  PolylineMm p;
  for (int i = 0; i <= 100; ++i) p.push_back({i * 0.1, 0.001 * std::sin(i)});
  p.push_back({10, 5});
  const PolylineMm s = simplify_polyline(p);
  EXPECT_LE(s.size(), 4u);
  EXPECT_EQ(s.back(), (PointMm{10, 5}));
  bool corner = false;
  for (const PointMm& q : s) corner = corner || d(q, p[100]) < 1e-12;
  EXPECT_TRUE(corner);
}

TEST(Order, BeatsLayoutOrderAndKeepsInnerPartsFirst) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 300);
  std::vector<OrderItem> items;
  for (int k = 0; k < 40; ++k) {
    OrderItem it;
    const PointMm c{u(rng), u(rng)};
    for (int j = 0; j < 4; ++j) it.starts.push_back({c.x + 3 * std::cos(j * 1.57), c.y + 3 * std::sin(j * 1.57)});
    it.ends = it.starts;
    it.max_y = c.y + 3;
    items.push_back(it);
  }
  items[5].after = {6, 7};  // 6 and 7 lie inside 5
  std::vector<std::size_t> naive_order, naive_start(items.size(), 0);
  for (std::size_t k = 0; k < items.size(); ++k) naive_order.push_back(k);
  const double naive = travel_length(items, naive_order, naive_start, {0, 0});
  OrderOptions nn;
  nn.optimise = false;
  const OrderResult a = order_items(items, nn);
  const OrderResult b = order_items(items);
  EXPECT_LT(a.travel_mm, naive);
  EXPECT_LE(b.travel_mm, a.travel_mm + 1e-9);
  EXPECT_NEAR(b.travel_mm, travel_length(items, b.order, b.start, {0, 0}), 1e-9);
  ASSERT_EQ(b.order.size(), items.size());
  std::vector<std::size_t> pos(items.size());
  for (std::size_t k = 0; k < b.order.size(); ++k) pos[b.order[k]] = k;
  EXPECT_LT(pos[6], pos[5]);
  EXPECT_LT(pos[7], pos[5]);
  // forward only: no travel ends further back than the option behind the furthest y so far
  OrderOptions f;
  f.forward_only = true;
  f.max_back_mm = 25;
  items[5].after.clear();  // (random items: 6 and 7 do not really lie inside 5, so they need not come first)
  const OrderResult c = order_items(items, f);
  EXPECT_LE(c.max_back_mm, 25 + 1e-9);
  EXPECT_EQ(c.order.size(), items.size());
  EXPECT_GT(b.max_back_mm, 25);  // the free order does go back (the constraint is not vacuous)
}

TEST(Hershey, ParsesJhfAndScalesText) {
  // two glyphs: space and a vertical bar from y=-12 to y=9 (21 units = the cap height)
  const std::string jhf = "12345  1JZ\n12345  3JZRFR[\n";
  const HersheyFont f = parse_hershey_font(jhf, "t.jhf");
  ASSERT_EQ(f.glyphs.size(), 2u);
  TextOptions o;
  o.height_mm = 7;
  const auto strokes = text_strokes(f, "!", {50, 50}, o);
  ASSERT_EQ(strokes.size(), 1u);
  EXPECT_NEAR(std::abs(strokes[0][1].y - strokes[0][0].y), 7, 1e-9);
  EXPECT_THROW(parse_hershey_font("12345  9JZRF\n", "bad.jhf"), UserError);
  EXPECT_THROW(parse_hershey_font("12345 x1JZ\n", "bad.jhf"), UserError);
  const HersheyFont sys = load_hershey_font(default_hershey_font());
  EXPECT_GE(sys.glyphs.size(), 95u);
  std::size_t missing = 0;
  const auto s12 = text_strokes(sys, "12", {0, 0}, {}, &missing);
  EXPECT_GE(s12.size(), 2u);
  EXPECT_EQ(missing, 0u);
}

TEST(LayoutInput, ReadsMarkingsLabelsAndTheCoverSvg) {
  const auto sheets = parse_layout(R"({"sheets":[{"width_mm":100,"length_mm":100,"parts":[
      {"id":"a","polygon":[[10,10],[40,10],[40,30]],"markings":[[[20,10],[20,12]]],
       "labels":[{"text":"a","at":[30,15],"height_mm":4,"rotation_deg":90}]}]}]})",
                                   "t.json");
  ASSERT_EQ(sheets[0].markings[0].size(), 1u);
  ASSERT_EQ(sheets[0].labels[0].size(), 1u);
  EXPECT_DOUBLE_EQ(sheets[0].labels[0][0].rotation_deg, 90);
  EXPECT_THROW(parse_layout(R"({"sheets":[{"width_mm":100,"length_mm":100,"parts":[{"polygon":[[1,1],[5,1],[5,5]],"labels":[{"at":[1,1]}]}]}]})", "b.json"),
               UserError);
  const std::string svg = R"svg(<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="50mm" viewBox="0 0 100 50">
<g id="cut"><path d="M10 10 L30 10 L30 30 L10 30 Z"/><path d="M50 10 L70 10 L60 30 Z"/></g>
<g id="marking"><path d="M20 10 L20 12"/><path d="M1 1 L2 2"/></g>
<g id="label"><text x="20" y="20" font-size="5">1</text><text x="60" y="18" font-size="5" transform="rotate(30 60 18)">2</text></g></svg>)svg";
  ASSERT_TRUE(is_layout_svg(svg));
  const LayoutSheet s = parse_layout_svg(svg, "l.svg");
  ASSERT_EQ(s.outlines.size(), 2u);
  EXPECT_EQ(s.markings[0].size(), 1u);
  EXPECT_EQ(s.loose_markings.size(), 1u);
  ASSERT_EQ(s.labels[1].size(), 1u);
  EXPECT_DOUBLE_EQ(s.labels[1][0].rotation_deg, 30);
  EXPECT_THROW(parse_layout_svg(R"(<svg viewBox="0 0 10 10"><g id="cut"><path d="M0 0 A1 1 0 0 1 3 3"/></g></svg>)", "c.svg"), UserError);
  // curves are flattened: a circle of radius 5 from four cubic arcs, within 0.01 mm
  const double k = 0.5522847498 * 5;
  const std::string circle = "<svg viewBox=\"0 0 20 20\"><g id=\"cut\"><path d=\"M15 10 C15 " + std::to_string(10 + k) + " " +
                             std::to_string(10 + k) + " 15 10 15 C" + std::to_string(10 - k) + " 15 5 " + std::to_string(10 + k) +
                             " 5 10 C5 " + std::to_string(10 - k) + " " + std::to_string(10 - k) + " 5 10 5 c" + std::to_string(k) +
                             " 0 5 " + std::to_string(5 - k) + " 5 5 Z\"/></g></svg>";
  const LayoutSheet cs = parse_layout_svg(circle, "circle.svg");
  ASSERT_EQ(cs.outlines.size(), 1u);
  EXPECT_GT(cs.outlines[0].size(), 16u);
  for (const PointMm& q : cs.outlines[0]) EXPECT_NEAR(std::hypot(q.x - 10, q.y - 10), 5, 0.01);
}

TEST(Plan, DoesNotFitSaysByHowMuch) {
  const CutterProfile p = shipped("grbl-drag-knife");  // 300 x 400 mm
  const LayoutSheet s = sheet_of({rect(10, 10, 50, 50), rect(250, 10, 60, 20)}, 400, 400);
  try {
    (void)plan_cuts(s, p);
    FAIL() << "no error";
  } catch (const UserError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("does not fit"), std::string::npos) << m;
    EXPECT_NE(m.find("too wide by 10"), std::string::npos) << m;  // 310 mm plus the blade's reach
  }
  PlanOptions o;
  o.origin_mm = {0, 390};
  try {
    (void)plan_cuts(sheet_of({rect(10, 10, 20, 20)}), p, o);
    FAIL() << "no error";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("too long by 20.25 mm"), std::string::npos) << e.what();
  }
}

TEST(Plan, ClampsSpeedAndForceWithWarnings) {
  const CutterProfile p = shipped("graphtec-ce6000-gpgl");  // 1..60 cm/s, force 1..31
  PlanOptions o;
  o.speed = 90;
  o.force = 0;
  const CutPlan c = plan_cuts(sheet_of({rect(10, 10, 20, 20)}), p, o);
  ASSERT_EQ(c.steps.size(), 1u);
  EXPECT_DOUBLE_EQ(*c.steps[0].speed, 60);
  EXPECT_DOUBLE_EQ(*c.steps[0].force, 1);
  ASSERT_EQ(c.diagnostics.size(), 2u);
  EXPECT_NE(c.diagnostics[0].find("clamped to 60"), std::string::npos) << c.diagnostics[0];
  EXPECT_FALSE(c.compensated);  // GP-GL: the firmware compensates (FC)
  EXPECT_GT(c.stats.seconds, 0);
  const std::string svg = plan_svg(c, p);
  EXPECT_NE(svg.find("<g id=\"cut\">"), std::string::npos);
  EXPECT_NE(svg.find("<g id=\"travel\">"), std::string::npos);
}

TEST(Plan, PenFirstInnerBeforeOuterMirrorAndCompensation) {
  const CutterProfile p = shipped("generic-hpgl-serial");
  LayoutSheet s = sheet_of({rect(20, 20, 100, 100), rect(40, 40, 20, 20), rect(150, 20, 30, 30)});
  s.labels[0].push_back({"7", {100, 100}, 6, 0});
  s.markings[2].push_back({{150, 30}, {152, 30}});
  PlanOptions o;
  o.blade_offset_mm = 0.5;
  o.compensation = Compensation::On;
  const CutPlan c = plan_cuts(s, p, o);
  ASSERT_EQ(c.steps.size(), 2u);
  EXPECT_EQ(c.steps[0].tool, "pen");
  EXPECT_EQ(c.steps[1].tool, "knife");
  EXPECT_TRUE(c.compensated);
  EXPECT_GT(c.stats.swivels, 0u);
  // knife: pre-cut, then the inner square before the outer one
  const auto& own = c.owners[1];
  ASSERT_EQ(own.size(), 4u);
  EXPECT_EQ(own[0], SIZE_MAX);
  const auto pos = [&](std::size_t part) { return std::find(own.begin(), own.end(), part) - own.begin(); };
  EXPECT_LT(pos(1), pos(0));
  // mirrored: x -> width - x
  PlanOptions m;
  m.mirror = true;
  m.compensation = Compensation::Off;
  m.markings = m.labels = false;
  const CutPlan cm = plan_cuts(sheet_of({rect(10, 10, 20, 20)}, 200, 200), p, m);
  for (const PointMm& q : cm.steps[0].polylines[0]) EXPECT_GE(q.x, 170 - 1e-9);
  // no pen on the profile: a warning, no pen step
  const CutterProfile g = shipped("grbl-drag-knife");
  PlanOptions np;
  np.pen = "marker";
  const CutPlan cg = plan_cuts(s, g, np);
  EXPECT_EQ(cg.steps.size(), 1u);
  EXPECT_FALSE(cg.diagnostics.empty());
  EXPECT_THROW(plan_cuts(s, g, [] { PlanOptions b; b.passes = 0; return b; }()), UserError);
}
