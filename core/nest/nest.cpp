// nest(), the baseline, the exact layout check, polygon cleaning and layout edits.
#include "core/nest/nest.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <exception>
#include <sstream>
#include <thread>

#include "core/common/error.hpp"
#include "core/nest/engine.hpp"

namespace coverit::nest {

using namespace detail;

double polygon_area(const Polygon& p) {
  double a = 0;
  for (std::size_t i = 0, n = p.size(); i < n; ++i) {
    const Point& u = p[i];
    const Point& v = p[(i + 1) % n];
    a += u.x * v.y - v.x * u.y;
  }
  return std::abs(a) * 0.5;
}

Polygon placed_shape(const Problem& problem, const Placement& p) {
  if (p.item >= problem.items.size()) throw UserError("placement of item " + std::to_string(p.item) + ": no such item");
  return transform(problem.items[p.item].shape, p.rotation_deg, p.mirrored, p.translation);
}

Polygon clean_polygon(const Polygon& in, const std::string& what) {
  for (const Point& q : in)
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) throw UserError(what + ": a coordinate is not a finite number");
  if (in.size() < 3) throw UserError(what + ": outline has fewer than 3 points");
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Point& q : in) {
    x0 = std::min(x0, q.x); x1 = std::max(x1, q.x);
    y0 = std::min(y0, q.y); y1 = std::max(y1, q.y);
  }
  const double size = std::max(x1 - x0, y1 - y0);
  if (!(size > 0)) throw UserError(what + ": outline has zero area (all points coincide)");
  const double eps = size * 1e-9;
  Polygon p;
  for (const Point& q : in) {
    if (!p.empty() && std::abs(p.back().x - q.x) <= eps && std::abs(p.back().y - q.y) <= eps) continue;
    p.push_back(q);
  }
  while (p.size() > 1 && std::abs(p.back().x - p.front().x) <= eps && std::abs(p.back().y - p.front().y) <= eps)
    p.pop_back();
  // Collinear runs and spikes (back-and-forth along a line, zero-area slivers).
  const double eps_area = size * size * 1e-12;
  bool changed = true;
  while (changed && p.size() >= 3) {
    changed = false;
    for (std::size_t i = 0; i < p.size() && p.size() >= 3; ++i) {
      const Point& a = p[(i + p.size() - 1) % p.size()];
      const Point& b = p[i];
      const Point& c = p[(i + 1) % p.size()];
      const double cr = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
      const bool dup = std::abs(b.x - c.x) <= eps && std::abs(b.y - c.y) <= eps;
      if (std::abs(cr) <= eps_area || dup) {
        p.erase(p.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        --i;
      }
    }
  }
  if (p.size() < 3) throw UserError(what + ": outline has zero area (its points lie on a line)");
  double signed_area = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Point& u = p[i];
    const Point& v = p[(i + 1) % p.size()];
    signed_area += u.x * v.y - v.x * u.y;
  }
  signed_area *= 0.5;
  if (signed_area < 0) std::reverse(p.begin(), p.end());

  // Self-intersections and self-touching: resolve on a fine integer grid.
  const double s = 1e9 / size;
  Path ip;
  for (const Point& q : p) ip.push_back({static_cast<cInt>(std::llround((q.x - x0) * s)), static_cast<cInt>(std::llround((q.y - y0) * s))});
  Paths pieces;
  ClipperLib::SimplifyPolygon(ip, pieces, ClipperLib::pftNonZero);
  const double total = std::abs(ClipperLib::Area(ip));
  std::vector<const Path*> outers;
  bool holes = false;
  for (const Path& q : pieces) {
    const double a = ClipperLib::Area(q);
    if (std::abs(a) < total * 1e-9) continue;  // sliver
    if (a > 0) outers.push_back(&q);
    else holes = true;
  }
  if (outers.size() > 1) {
    throw UserError(what + ": outline crosses or touches itself, splitting into " + std::to_string(outers.size()) +
                    " pieces; give each piece as its own item");
  }
  if (outers.empty() || std::abs(signed_area) <= eps_area * 10) throw UserError(what + ": outline has zero area");
  const double a_out = ClipperLib::Area(*outers[0]);
  if (!holes && pieces.size() == 1 && std::abs(a_out - total) <= total * 1e-9) return p;
  // Keep the outer boundary of the resolved outline (holes are treated as solid).
  Polygon out;
  for (const IntPoint& q : *outers[0]) out.push_back({static_cast<double>(q.X) / s + x0, static_cast<double>(q.Y) / s + y0});
  return out;
}

// ---- exact check ----------------------------------------------------------------------

LayoutCheck check_layout(const Problem& problem, const Layout& layout, const CheckOptions& opt) {
  LayoutCheck r;
  auto fault = [&r](const std::string& m) {
    r.valid = false;
    if (r.problems.size() < 50) r.problems.push_back(m);
  };
  const double W = problem.container.width_mm;
  const double tol_frac = opt.tolerance > 0 ? opt.tolerance : 1e-6;
  const double tol = 4;  // units
  const double s = tol / (tol_frac * W);
  const double m = problem.margin_mm * s;
  // Grown by half the spacing less half the tolerance: overlap of two such outlines is a
  // violation of the spacing by more than the tolerance.
  const double grow = problem.spacing_mm * 0.5 * s - tol * 0.5;

  struct Part {
    Path q;
    cInt x0, y0, x1, y1;
    std::size_t sheet;
    bool region;
    std::string name;
  };
  std::vector<Part> parts;
  std::vector<std::size_t> count(problem.items.size(), 0);
  for (std::size_t i = 0; i < layout.placements.size(); ++i) {
    const Placement& p = layout.placements[i];
    const std::string name = "placement " + std::to_string(i);
    if (p.item >= problem.items.size()) {
      fault(name + ": no item " + std::to_string(p.item));
      continue;
    }
    const Item& it = problem.items[p.item];
    if (!orientation_allowed(it, problem.grain, p.rotation_deg, p.mirrored)) {
      ++r.bad_orientation;
      fault(name + " (item " + it.id + "): rotation " + std::to_string(p.rotation_deg) +
            (p.mirrored ? " mirrored" : "") + " is not allowed");
    }
    if (++count[p.item] == it.demand + 1) {
      ++r.demand_exceeded;
      fault("item " + it.id + ": placed more often than its demand " + std::to_string(it.demand));
    }
    if (!std::isfinite(p.translation.x) || !std::isfinite(p.translation.y)) {
      fault(name + ": translation is not finite");
      continue;
    }
    const Path outline = to_path(placed_shape(problem, p), s);
    cInt x0 = std::numeric_limits<cInt>::max(), y0 = x0, x1 = std::numeric_limits<cInt>::min(), y1 = x1;
    for (const IntPoint& q : outline) {
      x0 = std::min(x0, q.X); x1 = std::max(x1, q.X);
      y0 = std::min(y0, q.Y); y1 = std::max(y1, q.Y);
    }
    bool inside = static_cast<double>(x0) >= m - tol && static_cast<double>(y0) >= m - tol &&
                  static_cast<double>(y1) <= W * s - m + tol;
    if (problem.container.sheet_length_mm) {
      inside = inside && static_cast<double>(x1) <= *problem.container.sheet_length_mm * s - m + tol &&
               p.sheet < problem.container.max_sheets;
    }
    if (!inside) {
      ++r.outside;
      double out = std::max({m - tol - static_cast<double>(x0), m - tol - static_cast<double>(y0),
                             static_cast<double>(y1) - (W * s - m + tol)});
      if (problem.container.sheet_length_mm)
        out = std::max(out, static_cast<double>(x1) - (*problem.container.sheet_length_mm * s - m + tol));
      char by[64];
      std::snprintf(by, sizeof by, "%.6g", std::max(out, 0.0) / s);
      fault(name + " (item " + it.id + "): not inside the sheet minus the margin (by " + by + " mm)");
    }
    Path q = offset_path(outline, grow);
    if (q.size() < 3) continue;
    Part part{std::move(q), 0, 0, 0, 0, p.sheet, false, name + " (item " + it.id + ")"};
    part.x0 = part.y0 = std::numeric_limits<cInt>::max();
    part.x1 = part.y1 = std::numeric_limits<cInt>::min();
    for (const IntPoint& v : part.q) {
      part.x0 = std::min(part.x0, v.X); part.x1 = std::max(part.x1, v.X);
      part.y0 = std::min(part.y0, v.Y); part.y1 = std::max(part.y1, v.Y);
    }
    parts.push_back(std::move(part));
  }
  for (std::size_t i = 0; i < problem.forbidden.size(); ++i) {
    const Path outline = to_path(problem.forbidden[i].shape, s);
    Path q = offset_path(outline, grow);
    if (q.size() < 3) continue;
    Part part{std::move(q), 0, 0, 0, 0, problem.forbidden[i].sheet, true, "forbidden region " + std::to_string(i)};
    part.x0 = part.y0 = std::numeric_limits<cInt>::max();
    part.x1 = part.y1 = std::numeric_limits<cInt>::min();
    for (const IntPoint& v : part.q) {
      part.x0 = std::min(part.x0, v.X); part.x1 = std::max(part.x1, v.X);
      part.y0 = std::min(part.y0, v.Y); part.y1 = std::max(part.y1, v.Y);
    }
    parts.push_back(std::move(part));
  }
  std::vector<std::size_t> order(parts.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return parts[a].x0 < parts[b].x0; });
  for (std::size_t a = 0; a < order.size(); ++a) {
    const Part& A = parts[order[a]];
    for (std::size_t b = a + 1; b < order.size(); ++b) {
      const Part& B = parts[order[b]];
      if (B.x0 >= A.x1) break;
      if (A.region && B.region) continue;
      if (A.sheet != B.sheet) continue;
      if (B.y0 >= A.y1 || A.y0 >= B.y1) continue;
      ClipperLib::Clipper clip;
      clip.AddPath(A.q, ClipperLib::ptSubject, true);
      clip.AddPath(B.q, ClipperLib::ptClip, true);
      Paths inter;
      clip.Execute(ClipperLib::ctIntersection, inter, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
      if (std::abs(path_area(inter)) > 0) {
        ++r.overlaps;
        fault(A.name + " and " + B.name + " overlap" + (problem.spacing_mm > 0 ? " (or are closer than the spacing)" : ""));
      }
    }
  }
  return r;
}

void measure_layout(const Problem& problem, NestResult& r) {
  const Container& c = problem.container;
  r.demanded = 0;
  double demanded_area = 0;
  for (const Item& it : problem.items) {
    r.demanded += it.demand;
    demanded_area += polygon_area(it.shape) * static_cast<double>(it.demand);
  }
  r.placed = r.layout.placements.size();
  std::size_t nsheets = 1;
  for (const Placement& p : r.layout.placements) nsheets = std::max(nsheets, p.sheet + 1);
  std::vector<double> len(nsheets, 0), area(nsheets, 0);
  std::vector<bool> used(nsheets, false);
  for (const Placement& p : r.layout.placements) {
    const Polygon q = placed_shape(problem, p);
    for (const Point& v : q) len[p.sheet] = std::max(len[p.sheet], v.x);
    area[p.sheet] += polygon_area(problem.items[p.item].shape);
    used[p.sheet] = true;
  }
  r.sheets.clear();
  double total_len = 0, placed_area = 0;
  for (std::size_t s = 0; s < nsheets; ++s) {
    SheetUse u;
    u.length_mm = used[s] ? len[s] + problem.margin_mm : 0;
    if (c.sheet_length_mm && s + 1 < nsheets) u.length_mm = *c.sheet_length_mm;
    u.utilization = u.length_mm > 0 ? area[s] / (c.width_mm * u.length_mm) : 0;
    total_len += u.length_mm;
    placed_area += area[s];
    r.sheets.push_back(u);
  }
  r.strip_length_mm = r.sheets.back().length_mm;
  if (c.sheet_length_mm) r.density = total_len > 0 ? placed_area / (c.width_mm * total_len) : 0;
  else r.density = r.strip_length_mm > 0 ? demanded_area / (c.width_mm * r.strip_length_mm) : 0;
}

// ---- nest -----------------------------------------------------------------------------

namespace {

struct FixedPart {
  Placed p;
  std::size_t sheet = 0;
  std::size_t locked_index = 0;
  bool region = false;
};

Placement to_placement(const Engine& e, const Placed& q, std::size_t sheet, bool locked) {
  const Shape& s = e.shapes[q.shape];
  Placement p;
  p.item = s.item;
  p.rotation_deg = s.orientation.rotation_deg;
  p.mirrored = s.orientation.mirrored;
  p.translation = {static_cast<double>(q.x) / e.scale, static_cast<double>(q.y) / e.scale};
  p.sheet = sheet;
  p.locked = locked;
  return p;
}

/// A trivially valid strip layout: every part in its own column right of everything fixed.
std::vector<Placed> row_layout(const Engine& e, const std::vector<std::uint32_t>& copies,
                               const std::vector<Placed>& fixed) {
  cInt cursor = 0;
  for (const Placed& q : fixed) cursor = std::max(cursor, q.x + e.shapes[q.shape].maxx);
  cursor = std::max(cursor, e.margin);
  const cInt gap = static_cast<cInt>(std::ceil(e.problem().spacing_mm * e.scale)) + 64;
  std::vector<Placed> out;
  for (std::uint32_t it : copies) {
    const std::uint32_t k = e.item_shapes[it][0];
    const Shape& s = e.shapes[k];
    const cInt x = cursor + gap - s.minx;
    out.push_back({k, x, e.margin - s.miny + 8});
    cursor = x + s.maxx;
  }
  return out;
}

}  // namespace

NestResult nest(const Problem& problem, const NestOptions& opt) {
  const auto t0 = Clock::now();
  if (opt.threads == 0 || opt.threads > 256) throw UserError("nest: threads must be 1..256");
  if (!opt.bottom_left_only && !(opt.seconds > 0) && opt.max_attempts == 0)
    throw UserError("nest: give a time budget (seconds > 0) or an attempt budget");
  report_progress(opt.progress, "nest", 0);
  Engine e(problem, opt);
  NestResult result;
  result.diagnostics = e.notes;

  // Locked parts and forbidden regions: fixed obstacles.
  std::vector<FixedPart> fixed_parts;
  std::vector<std::size_t> locked_count(problem.items.size(), 0);
  for (std::size_t i = 0; i < problem.locked.size(); ++i) {
    const LockedPart& l = problem.locked[i];
    const std::string name = "locked part " + std::to_string(i);
    if (l.item >= problem.items.size()) throw UserError(name + ": no item " + std::to_string(l.item));
    const Item& it = problem.items[l.item];
    if (!orientation_allowed(it, problem.grain, l.rotation_deg, l.mirrored))
      throw UserError(name + " (item " + it.id + "): rotation not allowed for the item or the grain");
    if (++locked_count[l.item] > it.demand) throw UserError("item " + it.id + ": more locked parts than its demand");
    if (!std::isfinite(l.translation.x) || !std::isfinite(l.translation.y)) throw UserError(name + ": translation is not finite");
    FixedPart f;
    f.p.shape = e.shape_of(static_cast<std::uint32_t>(l.item), {l.rotation_deg, l.mirrored});
    f.p.x = static_cast<cInt>(std::llround(l.translation.x * e.scale));
    f.p.y = static_cast<cInt>(std::llround(l.translation.y * e.scale));
    f.sheet = problem.container.sheet_length_mm ? l.sheet : 0;
    f.locked_index = i;
    fixed_parts.push_back(f);
  }
  for (const ForbiddenRegion& fr : problem.forbidden) {
    FixedPart f;
    f.p.shape = e.add_region(fr.shape);
    f.sheet = problem.container.sheet_length_mm ? fr.sheet : 0;
    f.region = true;
    fixed_parts.push_back(f);
  }
  e.freeze();
  e.nfp_threads = std::max(1u, opt.threads);
  if (!problem.locked.empty()) {
    Layout locked_layout;
    for (const LockedPart& l : problem.locked)
      locked_layout.placements.push_back({l.item, l.rotation_deg, l.mirrored, l.translation,
                                          problem.container.sheet_length_mm ? l.sheet : 0, true});
    const LayoutCheck c = check_layout(problem, locked_layout);
    if (!c.valid) throw UserError("locked parts: " + c.problems.front());
  }

  std::vector<std::uint32_t> copies;
  for (std::uint32_t i = 0; i < problem.items.size(); ++i)
    for (std::size_t k = locked_count[i]; k < problem.items[i].demand; ++k) copies.push_back(i);
  std::stable_sort(copies.begin(), copies.end(), [&](std::uint32_t a, std::uint32_t b) {
    return e.shapes[e.item_shapes[a][0]].area_mm2 > e.shapes[e.item_shapes[b][0]].area_mm2;
  });

  std::atomic<bool> stop{false};
  std::atomic<std::size_t> attempts{0};
  const auto deadline = opt.seconds > 0 ? t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt.seconds))
                                        : Clock::time_point::max();

  // Runs the search on every thread, reporting progress from this one.
  auto search = [&](const std::vector<std::uint32_t>& items, const std::vector<Placed>& fixed,
                    const std::vector<Placed>& initial, cInt max_len) {
    std::vector<SearchOutcome> outcomes(opt.threads);
    std::vector<std::exception_ptr> errors(opt.threads);
    SearchLimits lim;
    lim.deadline = deadline;
    lim.max_attempts = opt.max_attempts;
    lim.stop = &stop;
    lim.attempts_counter = &attempts;
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < opt.threads; ++t) {
      pool.emplace_back([&, t] {
        try {
          outcomes[t] = strip_search(e, items, fixed, initial, max_len, opt.seed * 1000003ULL + t, lim);
        } catch (...) {
          errors[t] = std::current_exception();
          stop = true;
        }
      });
    }
    bool cancelled = false;
    if (opt.progress) {
      while (true) {
        double frac = 0;
        if (opt.seconds > 0)
          frac = std::chrono::duration<double>(Clock::now() - t0).count() / opt.seconds;
        else if (opt.max_attempts)
          frac = static_cast<double>(attempts.load()) / static_cast<double>(opt.max_attempts * opt.threads);
        if (!opt.progress("nest", std::clamp(frac, 0.0, 1.0))) {
          cancelled = true;
          stop = true;
          break;
        }
        if (Clock::now() >= deadline || stop.load()) break;
        if (opt.max_attempts && attempts.load() >= opt.max_attempts * opt.threads) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    }
    for (std::thread& th : pool) th.join();
    if (cancelled) throw Cancelled();
    for (auto& err : errors)
      if (err) std::rethrow_exception(err);
    std::size_t best = 0;
    for (unsigned t = 0; t < opt.threads; ++t) {
      result.attempts += outcomes[t].attempts;
      result.improvements += outcomes[t].improvements;
      if (outcomes[t].length < outcomes[best].length) best = t;
    }
    result.diagnostics.push_back("search: best of " + std::to_string(opt.threads) + " threads from thread " +
                                 std::to_string(best));
    return outcomes[best].best;
  };

  // Candidate layouts in order of preference; the first that passes the exact check wins.
  std::vector<Layout> candidates;
  auto add_locked = [&](Layout& l) {
    for (const FixedPart& f : fixed_parts) {
      if (f.region) continue;
      const LockedPart& lp = problem.locked[f.locked_index];
      l.placements.push_back({lp.item, lp.rotation_deg, lp.mirrored, lp.translation, f.sheet, true});
    }
  };

  if (!problem.container.sheet_length_mm) {
    std::vector<Placed> fixed;
    for (const FixedPart& f : fixed_parts) fixed.push_back(f.p);
    const std::vector<Placed> initial = bottom_left(e, copies, fixed, e.max_length, &stop);
    for (std::size_t c = 0; c < initial.size(); ++c)
      if (initial[c].shape == kNoItem)
        throw UserError("item " + problem.items[copies[c]].id + " cannot be placed anywhere on the strip");
    report_progress(opt.progress, "nest", 0.02);
    if (!opt.bottom_left_only) {
      const std::vector<Placed> best = search(copies, fixed, initial, e.max_length);
      Layout l;
      for (const Placed& q : best) l.placements.push_back(to_placement(e, q, 0, false));
      add_locked(l);
      candidates.push_back(std::move(l));
    }
    Layout blf;
    for (const Placed& q : initial) blf.placements.push_back(to_placement(e, q, 0, false));
    add_locked(blf);
    candidates.push_back(std::move(blf));
    Layout row;
    for (const Placed& q : row_layout(e, copies, fixed)) row.placements.push_back(to_placement(e, q, 0, false));
    add_locked(row);
    candidates.push_back(std::move(row));
  } else {
    // Sheets: fill one sheet after the other by bottom-left fill; then compact the last.
    std::vector<std::uint32_t> remaining = copies;
    Layout l;
    std::size_t last_sheet = 0;
    std::vector<std::uint32_t> last_items;
    std::vector<Placed> last_placed, last_fixed;
    int empty_run = 0;
    for (std::size_t s = 0; s < problem.container.max_sheets && !remaining.empty(); ++s) {
      std::vector<Placed> fixed;
      for (const FixedPart& f : fixed_parts)
        if (f.sheet == s) fixed.push_back(f.p);
      const std::vector<Placed> put = bottom_left(e, remaining, fixed, e.max_length, &stop);
      std::vector<std::uint32_t> left, here_items;
      std::vector<Placed> here;
      for (std::size_t c = 0; c < put.size(); ++c) {
        if (put[c].shape == kNoItem) left.push_back(remaining[c]);
        else { here.push_back(put[c]); here_items.push_back(remaining[c]); }
      }
      if (here.empty()) {
        if (++empty_run >= 3) break;
        continue;
      }
      empty_run = 0;
      for (const Placed& q : here) l.placements.push_back(to_placement(e, q, s, false));
      last_sheet = s;
      last_items = here_items;
      last_placed = here;
      last_fixed = fixed;
      remaining = left;
    }
    if (!remaining.empty())
      result.diagnostics.push_back(std::to_string(remaining.size()) + " copies did not fit on " +
                                   std::to_string(problem.container.max_sheets) + " sheets");
    Layout blf = l;
    add_locked(blf);
    if (!opt.bottom_left_only && !last_items.empty()) {
      const std::vector<Placed> best = search(last_items, last_fixed, last_placed, e.max_length);
      Layout c2;
      for (const Placement& p : l.placements)
        if (p.sheet != last_sheet) c2.placements.push_back(p);
      for (const Placed& q : best) c2.placements.push_back(to_placement(e, q, last_sheet, false));
      add_locked(c2);
      candidates.push_back(std::move(c2));
    }
    candidates.push_back(std::move(blf));
  }

  bool done = false;
  for (std::size_t c = 0; c < candidates.size() && !done; ++c) {
    const LayoutCheck chk = check_layout(problem, candidates[c]);
    if (chk.valid) {
      result.layout = std::move(candidates[c]);
      result.valid = true;
      result.overlaps = 0;
      done = true;
      if (c > 0) result.diagnostics.push_back("fell back to layout candidate " + std::to_string(c) + ": " +
                                              (chk.problems.empty() ? "" : chk.problems.front()));
    } else {
      result.diagnostics.push_back("layout candidate " + std::to_string(c) + " failed the exact check: " +
                                   chk.problems.front());
    }
  }
  if (!done) throw InternalError("nest: no layout passed the exact check");
  measure_layout(problem, result);
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  report_progress(opt.progress, "nest", 1);
  return result;
}

NestResult bottom_left_fill(const Problem& problem, const NestOptions& options) {
  NestOptions o = options;
  o.bottom_left_only = true;
  return nest(problem, o);
}

// ---- edits ----------------------------------------------------------------------------

EditResult move_part(const Problem& problem, const NestResult& current, std::size_t index, Point translation,
                     double rotation_deg, const EditOptions& options) {
  const auto& pl = current.layout.placements;
  if (index >= pl.size()) throw UserError("edit: no placement " + std::to_string(index));
  if (pl[index].locked) throw UserError("edit: placement " + std::to_string(index) + " is locked");
  const Item& it = problem.items.at(pl[index].item);
  if (!orientation_allowed(it, problem.grain, rotation_deg, pl[index].mirrored))
    throw UserError("edit: rotation " + std::to_string(rotation_deg) + " is not allowed for item " + it.id);
  EditResult r;
  NestResult edited = current;
  edited.layout.placements[index].translation = translation;
  edited.layout.placements[index].rotation_deg = rotation_deg;
  if (!options.recompact) {
    const LayoutCheck c = check_layout(problem, edited.layout);
    if (c.valid) {
      measure_layout(problem, edited);
      edited.valid = true;
      r.result = std::move(edited);
      r.accepted = true;
    } else {
      r.result = current;
      r.problems = c.problems;
    }
    return r;
  }
  // Re-compaction: hold the edited part (and the locked ones), re-nest the others.
  Problem p2 = problem;
  const Placement& e = edited.layout.placements[index];
  p2.locked.push_back({e.item, e.rotation_deg, e.mirrored, e.translation, e.sheet});
  NestOptions no;
  no.seconds = options.seconds;
  no.threads = options.threads;
  no.seed = options.seed;
  try {
    NestResult n = nest(p2, no);
    for (Placement& q : n.layout.placements)
      if (q.locked && q.item == e.item && q.translation == e.translation && q.rotation_deg == e.rotation_deg) {
        q.locked = false;
        break;
      }
    r.result = std::move(n);
    r.accepted = true;
  } catch (const UserError& err) {
    r.result = current;
    r.problems.push_back(err.what());
  }
  return r;
}

}  // namespace coverit::nest
