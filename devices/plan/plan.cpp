#include "devices/plan/plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/common/error.hpp"
#include "devices/plan/drag_knife.hpp"
#include "devices/plan/hershey.hpp"
#include "devices/plan/loop.hpp"
#include "devices/plan/order.hpp"
#include "devices/plan/polyline_simplify.hpp"
#include "devices/protocol/numbers.hpp"

namespace coverit::devices {
namespace {

std::string fmt(double v, int decimals = 2) {
  std::string s;
  append_fixed(s, v, decimals);
  return s;
}

double dist(PointMm a, PointMm b) { return std::hypot(a.x - b.x, a.y - b.y); }

bool inside(const PolylineMm& poly, PointMm p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const PointMm a = poly[i], b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

double area(const PolylineMm& poly) {
  double s = 0;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) s += poly[j].x * poly[i].y - poly[i].x * poly[j].y;
  return std::abs(s) / 2;
}

struct Box {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  void add(PointMm p) { x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y); }
  bool empty() const { return x0 > x1; }
  bool overlaps(const Box& o, double gap) const { return !(x1 + gap < o.x0 || o.x1 + gap < x0 || y1 + gap < o.y0 || o.y1 + gap < y0); }
};

void check(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw UserError("plan options", 0, field + ": " + what);
}

/// Clamps a speed or force to the profile's range, with a warning.
std::optional<double> clamp(std::optional<double> v, const Range& r, const std::string& what, const std::string& id,
                            std::vector<std::string>& diag) {
  if (!v) return v;
  if (!std::isfinite(*v)) throw UserError("plan options", 0, what + " is not a number");
  if (r.contains(*v)) return v;
  const double c = std::clamp(*v, r.min, r.max);
  diag.push_back(what + " " + fmt(*v) + " " + r.unit + " is outside " + id + "'s range " + fmt(r.min) + ".." + fmt(r.max) + " " + r.unit +
                 ": clamped to " + fmt(c));
  return c;
}

}  // namespace

double speed_mm_per_s(const CutterProfile& p, double v) {
  if (p.speed.unit == "cm/s" || p.speed.unit == "level") return v * 10;
  if (p.speed.unit == "mm/min") return v / 60;
  return v;
}

CutPlan plan_cuts(const LayoutSheet& sheet, const CutterProfile& profile, const PlanOptions& o) {
  check(o.passes >= 1 && o.passes <= 20, "passes", std::to_string(o.passes) + " is out of range [1, 20]");
  check(o.overcut_mm >= 0 && o.overcut_mm <= 100, "overcut_mm", fmt(o.overcut_mm) + " is out of range [0, 100]");
  check(o.lead_in_mm >= 0 && o.lead_in_mm <= 50, "lead_in_mm", fmt(o.lead_in_mm) + " is out of range [0, 50]");
  check(o.swivel_threshold_deg >= 0 && o.swivel_threshold_deg < 180, "swivel_threshold_deg", "must be in [0, 180)");
  check(o.arc_tolerance_mm > 0 && o.arc_tolerance_mm <= 1, "arc_tolerance_mm", "must be in (0, 1]");
  check(o.simplify_tolerance_mm >= 0 && o.simplify_tolerance_mm <= 1, "simplify_tolerance_mm", "must be in [0, 1]");
  check(o.max_back_mm >= 0, "max_back_mm", "must not be negative");
  check(o.precut_mm >= 0 && o.precut_mm <= 100, "precut_mm", "must be in [0, 100]");
  check(o.label_height_mm > 0 && o.label_height_mm <= 200, "label_height_mm", "must be in (0, 200]");
  if (o.blade_offset_mm) check(*o.blade_offset_mm >= 0 && *o.blade_offset_mm <= 10, "blade_offset_mm", "must be in [0, 10]");
  CutPlan plan;
  auto& diag = plan.diagnostics;

  const Tool* knife = profile.find_tool(o.knife);
  if (!knife) throw UserError(profile.file, 0, "profile " + profile.id + " has no tool '" + o.knife + "'");
  const Tool* pen = profile.find_tool(o.pen);
  if (pen && pen->cuts) pen = nullptr;

  // Placement in the cut area ----------------------------------------------------------
  const double W = o.rotate ? sheet.length_mm : sheet.width_mm;
  auto place = [&](PointMm p) {
    if (o.rotate) p = {p.y, sheet.width_mm - p.x};
    if (o.mirror) p.x = W - p.x;
    return PointMm{p.x + o.origin_mm.x, p.y + o.origin_mm.y};
  };
  auto placed = [&](const PolylineMm& l) {
    PolylineMm out;
    out.reserve(l.size());
    for (const PointMm& p : l) out.push_back(place(p));
    return out;
  };
  const double rot_extra = (o.rotate ? 90.0 : 0.0);

  // Knife items ------------------------------------------------------------------------
  const std::size_t n = sheet.outlines.size();
  std::vector<PolylineMm> outlines(n);
  SimplifyOptions so;
  so.tolerance_mm = o.simplify_tolerance_mm;
  so.keep_corner_deg = std::min(o.corner_deg, 30.0);
  for (std::size_t k = 0; k < n; ++k) {
    outlines[k] = simplify_polyline(placed(sheet.outlines[k]), so);
    if (outlines[k].size() < 4) throw UserError("layout", 0, "part " + (k < sheet.part_ids.size() ? sheet.part_ids[k] : std::to_string(k)) + ": outline has fewer than 3 distinct points");
  }

  const double offset = o.blade_offset_mm.value_or(knife->blade_offset_mm);
  const bool firmware = profile.protocol == "gpgl";  // the GP-GL driver sends FC (blade offset)
  plan.compensated = knife->cuts && offset > 0 &&
                     (o.compensation == Compensation::On || (o.compensation == Compensation::Auto && !firmware));
  if (o.compensation == Compensation::On && firmware)
    diag.push_back("compensating on the host although " + profile.id + "'s firmware compensates too (FC): the blade offset counts twice unless set to 0 on the device");
  plan.blade_offset_mm = offset;

  std::vector<OrderItem> items(n);
  for (std::size_t k = 0; k < n; ++k) {
    OrderItem& it = items[k];
    it.kind = ItemKind::Closed;
    const PolylineMm& c = outlines[k];
    std::vector<std::size_t> cand = loop_corners(c, o.corner_deg, o.lead_in_mm > 0);
    if (cand.empty()) cand = loop_corners(c, o.corner_deg, false);
    if (cand.empty())
      for (std::size_t i = 0; i + 1 < c.size(); ++i) cand.push_back(i);
    if (cand.size() > 200) {  // enough choice; keeps the start DP small
      std::vector<std::size_t> sub;
      for (std::size_t i = 0; i < 200; ++i) sub.push_back(cand[i * cand.size() / 200]);
      cand = sub;
    }
    std::size_t top = 0;
    for (std::size_t i = 0; i + 1 < c.size(); ++i) {
      if (c[i].y > c[top].y) top = i;
      it.max_y = std::max(it.max_y, c[i].y);
    }
    if (o.forward_only && std::find(cand.begin(), cand.end(), top) == cand.end()) cand.push_back(top);
    for (std::size_t i : cand) it.starts.push_back(c[i]);
    it.ends = it.starts;
    // inner parts first: every part inside this one comes before it
    for (std::size_t j = 0; j < n; ++j)
      if (j != k && area(outlines[j]) < area(c) && inside(c, outlines[j].front())) it.after.push_back(j);
  }
  // start index of each candidate back to the vertex index
  auto vertex_of = [&](std::size_t k, std::size_t s) {
    const PointMm p = items[k].starts[s];
    for (std::size_t i = 0; i + 1 < outlines[k].size(); ++i)
      if (outlines[k][i] == p) return i;
    return std::size_t{0};
  };

  // Pen items --------------------------------------------------------------------------
  struct PenWork {
    std::vector<PolylineMm> strokes;
    std::size_t owner;
    ItemKind kind;
  };
  std::vector<PenWork> pen_work;
  bool any_labels = false;
  for (std::size_t k = 0; k < n; ++k)
    any_labels = any_labels || (k < sheet.labels.size() && !sheet.labels[k].empty()) || o.label_parts;
  any_labels = any_labels || !sheet.loose_labels.empty();
  any_labels = any_labels && o.labels;
  bool any_marks = false;
  for (const auto& m : sheet.markings) any_marks = any_marks || !m.empty();
  any_marks = (any_marks || !sheet.loose_markings.empty()) && o.markings;
  if ((any_labels || any_marks) && !pen) {
    diag.push_back(profile.id + " has no pen tool '" + o.pen + "': labels and markings are not drawn");
  } else if (any_labels || any_marks) {
    std::optional<HersheyFont> font;
    if (any_labels) font = load_hershey_font(o.font.empty() ? default_hershey_font() : o.font);
    std::size_t missing = 0;
    auto add_label = [&](const LayoutLabel& l, std::size_t owner) {
      TextOptions to;
      to.height_mm = l.height_mm;
      to.rotation_deg = l.rotation_deg;
      PenWork w{text_strokes(*font, l.text, l.at, to, &missing), owner, ItemKind::Fixed};
      for (PolylineMm& s : w.strokes) s = placed(s);
      if (!w.strokes.empty()) pen_work.push_back(std::move(w));
    };
    auto add_mark = [&](const PolylineMm& m, std::size_t owner) {
      if (m.size() >= 2) pen_work.push_back({{placed(m)}, owner, ItemKind::Open});
    };
    for (std::size_t k = 0; k < n; ++k) {
      if (any_labels) {
        const bool has = k < sheet.labels.size() && !sheet.labels[k].empty();
        if (has)
          for (const LayoutLabel& l : sheet.labels[k]) add_label(l, k);
        else if (o.label_parts) {
          // the centroid of the outline's vertices, which for a patch lies inside it in most cases
          PointMm c{0, 0};
          const PolylineMm& src = sheet.outlines[k];
          for (std::size_t i = 0; i + 1 < src.size(); ++i) c.x += src[i].x, c.y += src[i].y;
          c.x /= static_cast<double>(src.size() - 1), c.y /= static_cast<double>(src.size() - 1);
          LayoutLabel l{k < sheet.part_ids.size() ? sheet.part_ids[k] : std::to_string(k), c, o.label_height_mm, 0};
          add_label(l, k);
        }
      }
      if (any_marks && k < sheet.markings.size())
        for (const PolylineMm& m : sheet.markings[k]) add_mark(m, k);
    }
    if (any_labels)
      for (const LayoutLabel& l : sheet.loose_labels) add_label(l, SIZE_MAX);
    if (any_marks)
      for (const PolylineMm& m : sheet.loose_markings) add_mark(m, SIZE_MAX);
    if (missing) diag.push_back(std::to_string(missing) + " label character(s) are not in the font and were skipped");
    (void)rot_extra;
  }

  // Pen step ---------------------------------------------------------------------------
  PointMm at = o.home;
  if (!pen_work.empty()) {
    std::vector<OrderItem> pi(pen_work.size());
    for (std::size_t k = 0; k < pen_work.size(); ++k) {
      const PenWork& w = pen_work[k];
      OrderItem& it = pi[k];
      it.kind = w.kind;
      it.starts.push_back(w.strokes.front().front());
      it.ends.push_back(w.strokes.back().back());
      if (w.kind == ItemKind::Open) {
        it.starts.push_back(w.strokes.front().back());
        it.ends.push_back(w.strokes.front().front());
      }
      for (const auto& s : w.strokes)
        for (const PointMm& p : s) it.max_y = std::max(it.max_y, p.y);
    }
    OrderOptions oo;
    oo.home = at;
    oo.optimise = o.optimise_order;
    oo.forward_only = o.forward_only;
    oo.max_back_mm = o.max_back_mm;
    OrderResult r;
    if (o.optimise_order || o.forward_only) {
      r = order_items(pi, oo);
    } else {
      for (std::size_t k = 0; k < pi.size(); ++k) r.order.push_back(k), r.start.push_back(0);
    }
    ToolPath tp;
    tp.tool = pen->name;
    tp.speed = clamp(o.pen_speed, profile.speed, "pen speed", profile.id, diag);
    tp.force = clamp(o.pen_force, profile.force, "pen force", profile.id, diag);
    std::vector<std::size_t> own;
    for (std::size_t k = 0; k < r.order.size(); ++k) {
      const PenWork& w = pen_work[r.order[k]];
      if (w.kind == ItemKind::Open && r.start[k] == 1) {
        PolylineMm rev(w.strokes.front().rbegin(), w.strokes.front().rend());
        tp.polylines.push_back(std::move(rev));
        own.push_back(w.owner);
      } else {
        for (const PolylineMm& s : w.strokes) tp.polylines.push_back(s), own.push_back(w.owner);
      }
    }
    at = tp.polylines.back().back();
    plan.steps.push_back(std::move(tp));
    plan.owners.push_back(std::move(own));
  }

  // Knife step -------------------------------------------------------------------------
  if (n > 0) {
    OrderResult r;
    if (o.optimise_order || o.forward_only) {
      OrderOptions oo;
      oo.home = at;
      oo.forward_only = o.forward_only;
      // the holder runs up to a blade offset off the outline, at the start and at the far end
      oo.max_back_mm = std::max(0.0, o.max_back_mm - (plan.compensated ? 2 * offset : 0.0));
      r = order_items(items, oo);
    } else {
      // the baseline: layout order, each outline from its first point
      for (std::size_t k = 0; k < n; ++k) {
        r.order.push_back(k);
        items[k].starts.insert(items[k].starts.begin(), outlines[k].front());
        items[k].ends = items[k].starts;
        r.start.push_back(0);
      }
      r.travel_mm = travel_length(items, r.order, r.start, at);
    }
    ToolPath tp;
    tp.tool = knife->name;
    tp.speed = clamp(o.speed, profile.speed, "speed", profile.id, diag);
    tp.force = clamp(o.force, profile.force, "force", profile.id, diag);
    std::vector<std::size_t> own;
    DragKnifeOptions dk;
    dk.offset_mm = offset;
    dk.swivel_threshold_deg = o.swivel_threshold_deg;
    dk.arc_tolerance_mm = o.arc_tolerance_mm;
    std::optional<PointMm> blade;
    LoopOptions lo;
    lo.passes = o.passes;
    lo.overcut_mm = o.overcut_mm;
    lo.lead_in_mm = o.lead_in_mm;
    if (plan.compensated && o.precut) {
      // An L in the waste (x then y), nearest the first outline's start, clear of every part.
      const double L = o.precut_mm > 0 ? o.precut_mm : std::max(2.0, 5 * offset);
      const double gap = offset + 1.0;
      std::vector<Box> boxes;
      Box all;
      for (const PolylineMm& c : outlines) {
        Box b;
        for (const PointMm& p : c) b.add(p), all.add(p);
        boxes.push_back(b);
      }
      for (const ToolPath& s : plan.steps)
        for (const PolylineMm& pl : s.polylines)
          for (const PointMm& p : pl) all.add(p);
      const PointMm target = items[r.order.front()].starts[r.start.front()];
      std::optional<PointMm> best;
      double bd = std::numeric_limits<double>::infinity();
      const double x_lo = std::max(gap, all.x0 - L - 2 * gap), x_hi = std::min(profile.width_mm - L - gap, all.x1 + 2 * gap);
      const double y_lo = std::max(gap, all.y0 - L - 2 * gap), y_hi = std::min(profile.length_mm - L - gap, all.y1 + 2 * gap);
      for (double y = y_lo; y <= y_hi; y += 1.0)
        for (double x = x_lo; x <= x_hi; x += 1.0) {
          Box pb;
          pb.add({x, y});
          pb.add({x + L, y + L});
          bool clear = true;
          for (const Box& b : boxes)
            if (pb.overlaps(b, gap)) {
              clear = false;
              break;
            }
          if (!clear) continue;
          const double d = dist({x + L, y + L}, target);
          if (d < bd) bd = d, best = PointMm{x, y};
        }
      if (best) {
        const PolylineMm pre{*best, {best->x + L, best->y}, {best->x + L, best->y + L}};
        DragKnifeResult res = compensate_drag_knife(pre, std::nullopt, dk);
        plan.stats.swivels += res.swivels;
        blade = res.blade_dir;
        tp.polylines.push_back(std::move(res.holder));
        own.push_back(SIZE_MAX);
      } else {
        diag.push_back("no room for the blade-orienting pre-cut: the first outline's start may be rounded");
      }
    }
    for (std::size_t k = 0; k < r.order.size(); ++k) {
      const std::size_t part = r.order[k];
      const PolylineMm path = loop_cut_path(outlines[part], vertex_of(part, r.start[k]), lo);
      if (plan.compensated) {
        DragKnifeResult res = compensate_drag_knife(path, blade, dk);
        plan.stats.swivels += res.swivels;
        blade = res.blade_dir;
        tp.polylines.push_back(std::move(res.holder));
      } else {
        tp.polylines.push_back(path);
      }
      own.push_back(part);
    }
    // back moves of the knife's travel: how far each start lies behind the furthest y so far
    double far = o.home.y;
    for (std::size_t i = 0; i < tp.polylines.size(); ++i) {
      if (own[i] == SIZE_MAX || tp.polylines[i].empty()) continue;
      plan.stats.max_back_mm = std::max(plan.stats.max_back_mm, far - tp.polylines[i].front().y);
      for (const PointMm& q : tp.polylines[i]) far = std::max(far, q.y);
    }
    plan.steps.push_back(std::move(tp));
    plan.owners.push_back(std::move(own));
  }

  // Fit --------------------------------------------------------------------------------
  Box b;
  for (const ToolPath& s : plan.steps)
    for (const PolylineMm& pl : s.polylines)
      for (const PointMm& p : pl) b.add(p);
  if (!b.empty()) {
    std::string why;
    const double eps = 1e-9;
    if (b.x0 < -eps) why += ", starts " + fmt(-b.x0) + " mm left of the area (x < 0)";
    if (b.y0 < -eps) why += ", starts " + fmt(-b.y0) + " mm before the area (y < 0)";
    if (b.x1 > profile.width_mm + eps) why += ", too wide by " + fmt(b.x1 - profile.width_mm) + " mm";
    if (b.y1 > profile.length_mm + eps) why += ", too long by " + fmt(b.y1 - profile.length_mm) + " mm";
    if (!why.empty())
      throw UserError("layout", 0,
                      "does not fit the cut area of " + profile.id + " (" + fmt(profile.width_mm) + " x " + fmt(profile.length_mm) +
                          " mm): the tool paths span x " + fmt(b.x0) + ".." + fmt(b.x1) + ", y " + fmt(b.y0) + ".." + fmt(b.y1) + " mm" + why +
                          (o.rotate ? "" : " (try rotating the sheet)"));
  }

  // Stats ------------------------------------------------------------------------------
  PointMm cur = o.home;
  const double travel_speed = speed_mm_per_s(profile, profile.speed.max);
  for (const ToolPath& s : plan.steps) {
    const Tool* t = profile.find_tool(s.tool);
    const double v = speed_mm_per_s(profile, s.speed.value_or(profile.speed.default_value));
    for (const PolylineMm& pl : s.polylines) {
      if (pl.empty()) continue;
      plan.travel.push_back({cur, pl.front()});
      const double tr = dist(cur, pl.front());
      plan.stats.travel_mm += tr;
      const double len = polyline_length(pl);
      if (t && t->cuts) plan.stats.cut_mm += len, ++plan.stats.cut_polylines;
      else plan.stats.pen_mm += len, ++plan.stats.pen_polylines;
      plan.stats.seconds += tr / travel_speed + len / v + 0.1;
      cur = pl.back();
    }
  }
  if (profile.speed.unit == "level") diag.push_back("speed levels are estimated as cm/s");
  return plan;
}

std::string plan_svg(const CutPlan& plan, const CutterProfile& profile) {
  Box b;
  b.add({0, 0});
  for (const ToolPath& s : plan.steps)
    for (const PolylineMm& pl : s.polylines)
      for (const PointMm& p : pl) b.add(p);
  const double w = std::min(profile.width_mm, b.x1 + 5), h = std::min(profile.length_mm, b.y1 + 5);
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fmt(w, 3) +
                    "mm\" height=\"" + fmt(h, 3) + "mm\" viewBox=\"0 0 " + fmt(w, 3) + " " + fmt(h, 3) + "\">\n";
  out += "<rect x=\"0\" y=\"0\" width=\"" + fmt(w, 3) + "\" height=\"" + fmt(h, 3) + "\" fill=\"none\" stroke=\"#999\" stroke-width=\"0.3\"/>\n";
  auto poly = [&](const PolylineMm& p, const char* style) {
    out += "<polyline fill=\"none\" ";
    out += style;
    out += " points=\"";
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (i) out += ' ';
      out += fmt(p[i].x, 3) + "," + fmt(p[i].y, 3);
    }
    out += "\"/>\n";
  };
  out += "<g id=\"travel\">\n";
  for (const PolylineMm& t : plan.travel) poly(t, "stroke=\"#888\" stroke-width=\"0.15\" stroke-dasharray=\"1,1\"");
  out += "</g>\n";
  for (std::size_t s = 0; s < plan.steps.size(); ++s) {
    const Tool* t = profile.find_tool(plan.steps[s].tool);
    const bool cuts = t && t->cuts;
    out += std::string("<g id=\"") + (cuts ? "cut" : "pen") + "\">\n";
    for (std::size_t i = 0; i < plan.steps[s].polylines.size(); ++i) {
      const bool pre = s < plan.owners.size() && i < plan.owners[s].size() && plan.owners[s][i] == SIZE_MAX && cuts;
      poly(plan.steps[s].polylines[i], pre ? "stroke=\"#f80\" stroke-width=\"0.25\"" : cuts ? "stroke=\"#d00\" stroke-width=\"0.2\"" : "stroke=\"#080\" stroke-width=\"0.15\"");
    }
    out += "</g>\n";
  }
  out += "</svg>\n";
  return out;
}

}  // namespace coverit::devices
