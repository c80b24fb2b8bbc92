// The nesting engine: shapes on an integer grid, no-fit polygons (Clipper Minkowski
// sums), bottom-left fill, and the strip-shrinking overlap-minimisation search.
//
// The search follows the public state of the art for irregular strip packing (guided
// local search for overlap minimisation, as in Umetani et al. 2009, Imamichi et al.
// 2009, Egeblad et al. 2007 and Gardeyn & Wauters 2024): from a feasible layout, shrink
// the strip, push the parts beyond the cut inside, then repeatedly move each overlapping
// part to the position of least weighted overlap among positions sampled over the whole
// strip and around the part (refined by coordinate descent), raising the weights of the
// pairs that keep overlapping, until no overlap is left (success: shrink again) or the
// search stalls (failure: back to the last feasible layout, shrink by less).
#include "core/nest/engine.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>
#include <thread>

#include "core/common/error.hpp"

namespace coverit::nest::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

double norm_angle(double a) {
  double r = std::fmod(a, 360.0);
  if (r < 0) r += 360.0;
  if (r >= 360.0 - 1e-9) r = 0;
  return r;
}

bool near_multiple(double a, double step) {
  const double q = a / step;
  return std::abs(q - std::round(q)) < 1e-7;
}

// cos/sin exact for multiples of 90 degrees.
void cos_sin(double deg, double& c, double& s) {
  const double a = norm_angle(deg);
  if (a == 0) { c = 1; s = 0; return; }
  if (std::abs(a - 90) < 1e-12) { c = 0; s = 1; return; }
  if (std::abs(a - 180) < 1e-12) { c = -1; s = 0; return; }
  if (std::abs(a - 270) < 1e-12) { c = 0; s = -1; return; }
  c = std::cos(a * kPi / 180);
  s = std::sin(a * kPi / 180);
}

void bbox(const Path& p, cInt& x0, cInt& y0, cInt& x1, cInt& y1) {
  x0 = y0 = std::numeric_limits<cInt>::max();
  x1 = y1 = std::numeric_limits<cInt>::min();
  for (const IntPoint& q : p) {
    x0 = std::min(x0, q.X); x1 = std::max(x1, q.X);
    y0 = std::min(y0, q.Y); y1 = std::max(y1, q.Y);
  }
}

// Small deterministic generator helpers (independent of the standard library's
// distributions, which differ between implementations).
struct Rng {
  std::mt19937_64 g;
  explicit Rng(std::uint64_t seed) : g(seed * 0x9E3779B97F4A7C15ULL + 12345) {}
  std::uint64_t next() { return g(); }
  /// Uniform in [lo, hi].
  cInt range(cInt lo, cInt hi) {
    if (hi <= lo) return lo;
    const std::uint64_t span = static_cast<std::uint64_t>(hi - lo) + 1;
    return lo + static_cast<cInt>(next() % span);
  }
  std::size_t index(std::size_t n) { return static_cast<std::size_t>(next() % n); }
  double unit() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
};

void build_grid(Nfp& f);
double boundary_distance(const Nfp& f, double px, double py);

}  // namespace

// ---- orientations and geometry ------------------------------------------------------

std::vector<Orientation> allowed_orientations(const Item& item, Grain grain, double continuous_step_deg) {
  std::vector<double> angles;
  switch (item.rotations.kind) {
    case RotationKind::List: angles = item.rotations.angles_deg; break;
    case RotationKind::Step: {
      const double s = item.rotations.step_deg;
      if (!(s > 0) || !std::isfinite(s)) throw UserError("item " + item.id + ": rotation step must be > 0 degrees");
      for (double a = 0; a < 360.0 - 1e-9; a += s) angles.push_back(a);
      break;
    }
    case RotationKind::Continuous: {
      const double s = continuous_step_deg > 0 ? continuous_step_deg : 15;
      for (double a = 0; a < 360.0 - 1e-9; a += s) angles.push_back(a);
      if (grain == Grain::Along) angles.push_back(180);
      break;
    }
  }
  std::vector<double> kept;
  for (double a : angles) {
    if (!std::isfinite(a)) throw UserError("item " + item.id + ": rotation angle is not a number");
    const double n = norm_angle(a);
    if (grain == Grain::Along && !(std::abs(n) < 1e-7 || std::abs(n - 180) < 1e-7)) continue;
    bool dup = false;
    for (double k : kept) dup = dup || std::abs(k - n) < 1e-9;
    if (!dup) kept.push_back(n);
  }
  if (kept.empty()) {
    throw UserError("item " + item.id +
                    (grain == Grain::Along ? ": none of its allowed rotations is 0 or 180 degrees to the grain"
                                           : ": no allowed rotation"));
  }
  std::vector<Orientation> out;
  for (double a : kept) out.push_back({a, false});
  if (item.mirror) {
    for (double a : kept) out.push_back({a, true});
  }
  return out;
}

bool orientation_allowed(const Item& item, Grain grain, double rotation_deg, bool mirrored) {
  if (!std::isfinite(rotation_deg)) return false;
  if (mirrored && !item.mirror) return false;
  const double n = norm_angle(rotation_deg);
  const double tol = 1e-6;
  if (grain == Grain::Along && !(std::abs(n) < tol || std::abs(n - 180) < tol || std::abs(n - 360) < tol)) return false;
  switch (item.rotations.kind) {
    case RotationKind::Continuous: return true;
    case RotationKind::Step: return near_multiple(n, item.rotations.step_deg) || std::abs(n - 360) < tol;
    case RotationKind::List:
      for (double a : item.rotations.angles_deg) {
        const double d = std::abs(norm_angle(a) - n);
        if (d < tol || std::abs(d - 360) < tol) return true;
      }
      return false;
  }
  return false;
}

Polygon transform(const Polygon& p, double rotation_deg, bool mirrored, Point t) {
  double c, s;
  cos_sin(rotation_deg, c, s);
  Polygon out;
  out.reserve(p.size());
  for (Point q : p) {
    const double x = mirrored ? -q.x : q.x;
    out.push_back({c * x - s * q.y + t.x, s * x + c * q.y + t.y});
  }
  if (mirrored) std::reverse(out.begin(), out.end());  // keep the orientation
  return out;
}

Path to_path(const Polygon& p, double scale) {
  Path out;
  out.reserve(p.size());
  for (Point q : p) {
    const IntPoint ip{static_cast<cInt>(std::llround(q.x * scale)), static_cast<cInt>(std::llround(q.y * scale))};
    if (!out.empty() && out.back() == ip) continue;
    out.push_back(ip);
  }
  while (out.size() > 1 && out.front() == out.back()) out.pop_back();
  if (out.size() >= 3 && !ClipperLib::Orientation(out)) ClipperLib::ReversePath(out);
  return out;
}

// Clipper's round joins are chords inside the arc. It steps a fixed angle (sagitta =
// the arc tolerance) and ends with one chord for what is left of the corner, which can be
// up to 1.5 steps (the step count is rounded): a sagitta of up to 2.25 tolerances. Growing
// by 2.5 tolerances (+1 unit for the rounded vertices) keeps every chord outside the true
// offset; with 1 tolerance a patch pair on the bunny came out 0.0007 mm closer than the
// spacing and failed the exact check.
constexpr double kArcSlack = 2.5;

Path offset_path(const Path& p, double delta, double arc_tol) {
  if (delta == 0 || p.size() < 3) return p;
  ClipperLib::ClipperOffset co(2.0, arc_tol);
  co.AddPath(p, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
  Paths out;
  // Round joins put their vertices on the arc, chords inside it: grow by the arc
  // tolerance too so that the offset always contains the true one.
  co.Execute(out, delta > 0 ? delta + kArcSlack * arc_tol + 1 : delta);
  Path best;
  double best_area = 0;
  for (Path& q : out) {
    const double a = std::abs(ClipperLib::Area(q));
    if (a > best_area) { best_area = a; best = std::move(q); }
  }
  if (best.size() >= 3 && !ClipperLib::Orientation(best)) ClipperLib::ReversePath(best);
  return best;
}

double path_area(const Paths& p) {
  double a = 0;
  for (const Path& q : p) a += ClipperLib::Area(q);
  return a;
}

// ---- Engine ------------------------------------------------------------------------

Engine::Engine(const Problem& problem, const NestOptions& options)
    : problem_(problem), continuous_step_deg_(options.continuous_step_deg) {
  const Container& c = problem.container;
  if (!(c.width_mm > 0) || !std::isfinite(c.width_mm)) throw UserError("container width must be > 0 mm");
  if (c.sheet_length_mm && (!(*c.sheet_length_mm > 0) || !std::isfinite(*c.sheet_length_mm)))
    throw UserError("sheet length must be > 0 mm");
  if (!(problem.spacing_mm >= 0) || !std::isfinite(problem.spacing_mm)) throw UserError("spacing must be >= 0 mm");
  if (!(problem.margin_mm >= 0) || !std::isfinite(problem.margin_mm)) throw UserError("margin must be >= 0 mm");
  if (2 * problem.margin_mm >= c.width_mm) throw UserError("margin leaves no room across the container width");
  if (problem.items.empty()) throw UserError("no items to nest");

  cleaned.reserve(problem.items.size());
  double length_mm = 2 * problem.margin_mm + c.width_mm;
  for (const Item& it : problem.items) {
    cleaned.push_back(clean_polygon(it.shape, "item " + it.id));
    {
      std::size_t n_in = it.shape.size();
      if (n_in > 1 && it.shape.front() == it.shape.back()) --n_in;
      if (cleaned.back().size() != n_in)
        notes.push_back("item " + it.id + ": outline cleaned (" + std::to_string(n_in - cleaned.back().size()) +
                        " points dropped)");
    }
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (Point q : cleaned.back()) {
      x0 = std::min(x0, q.x); x1 = std::max(x1, q.x);
      y0 = std::min(y0, q.y); y1 = std::max(y1, q.y);
    }
    const double ext = std::max(x1 - x0, y1 - y0) + problem.spacing_mm;
    length_mm += ext * static_cast<double>(std::max<std::size_t>(it.demand, 1));
  }
  if (c.sheet_length_mm) length_mm = *c.sheet_length_mm;
  // Max coordinate magnitude: the strip length bound plus item offsets from their origin.
  double max_abs = length_mm + c.width_mm;
  for (const Polygon& p : cleaned)
    for (Point q : p) max_abs = std::max(max_abs, length_mm + std::abs(q.x) + std::abs(q.y));
  scale = kUnitsPerWidth / c.width_mm;
  if (max_abs * scale > kMaxCoordinate) scale = kMaxCoordinate / max_abs;
  width = static_cast<cInt>(std::llround(c.width_mm * scale));
  margin = static_cast<cInt>(std::ceil(problem.margin_mm * scale));
  max_length = static_cast<cInt>(std::floor(length_mm * scale));

  item_shapes.resize(problem.items.size());
  for (std::uint32_t i = 0; i < problem.items.size(); ++i) {
    const Item& it = problem.items[i];
    for (const Orientation& o : allowed_orientations(it, problem.grain, continuous_step_deg_)) {
      const std::uint32_t k = add_shape(i, o);
      cInt x0, x1, y0, y1;
      if (ifr(k, max_length, x0, x1, y0, y1)) item_shapes[i].push_back(k);
    }
    if (item_shapes[i].empty()) {
      double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
      for (Point q : cleaned[i]) {
        x0 = std::min(x0, q.x); x1 = std::max(x1, q.x);
        y0 = std::min(y0, q.y); y1 = std::max(y1, q.y);
      }
      std::ostringstream m;
      m << "item " << it.id << " (" << (x1 - x0) << " x " << (y1 - y0) << " mm) is larger than the "
        << (c.sheet_length_mm ? "sheet" : "strip width") << " minus the margin in every allowed rotation";
      throw UserError(m.str());
    }
  }
}

namespace {

__extension__ typedef __int128 Wide;

// Twice the signed area of (a, b, c): > 0 when c is left of a→b.
Wide cross3(const IntPoint& a, const IntPoint& b, const IntPoint& c) {
  return static_cast<Wide>(b.X - a.X) * (c.Y - a.Y) - static_cast<Wide>(b.Y - a.Y) * (c.X - a.X);
}

// p in the closed triangle (a, b, c), CCW.
bool in_triangle(const IntPoint& p, const IntPoint& a, const IntPoint& b, const IntPoint& c) {
  return cross3(a, b, p) >= 0 && cross3(b, c, p) >= 0 && cross3(c, a, p) >= 0;
}

bool convex_ring(const Path& pts, const std::vector<std::uint32_t>& ring) {
  const std::size_t n = ring.size();
  for (std::size_t i = 0; i < n; ++i)
    if (cross3(pts[ring[(i + n - 1) % n]], pts[ring[i]], pts[ring[(i + 1) % n]]) < 0) return false;
  return true;
}

}  // namespace

Paths convex_pieces(const Path& polygon) {
  // Distinct consecutive vertices, CCW.
  Path pts;
  pts.reserve(polygon.size());
  for (const IntPoint& q : polygon)
    if (pts.empty() || q.X != pts.back().X || q.Y != pts.back().Y) pts.push_back(q);
  while (pts.size() > 1 && pts.front().X == pts.back().X && pts.front().Y == pts.back().Y) pts.pop_back();
  if (pts.size() < 3) return {};
  if (ClipperLib::Area(pts) < 0) std::reverse(pts.begin(), pts.end());
  const std::size_t n = pts.size();

  // Ear clipping (O(n²) per ear at worst; outlines here have a few hundred vertices).
  std::vector<std::uint32_t> left(n);
  std::iota(left.begin(), left.end(), 0u);
  std::vector<std::vector<std::uint32_t>> pieces;
  std::size_t guard = 0;
  while (left.size() > 3) {
    const std::size_t m = left.size();
    bool clipped = false;
    for (std::size_t k = 0; k < m && !clipped; ++k) {
      const std::size_t i = (k + guard) % m;
      const std::uint32_t a = left[(i + m - 1) % m], b = left[i], c = left[(i + 1) % m];
      const Wide turn = cross3(pts[a], pts[b], pts[c]);
      if (turn < 0) continue;
      if (turn == 0) {  // a straight (or folded-back) corner: drop the vertex, no triangle
        const bool straight = (static_cast<Wide>(pts[b].X - pts[a].X) * (pts[c].X - pts[b].X) +
                               static_cast<Wide>(pts[b].Y - pts[a].Y) * (pts[c].Y - pts[b].Y)) > 0;
        if (!straight) continue;
        left.erase(left.begin() + static_cast<std::ptrdiff_t>(i));
        clipped = true;
        break;
      }
      bool empty = true;
      for (std::size_t j = 0; j < m && empty; ++j) {
        const std::uint32_t r = left[j];
        if (r == a || r == b || r == c) continue;
        const IntPoint& q = pts[r];
        if ((q.X == pts[a].X && q.Y == pts[a].Y) || (q.X == pts[c].X && q.Y == pts[c].Y)) continue;
        if (in_triangle(q, pts[a], pts[b], pts[c])) empty = false;
      }
      if (!empty) continue;
      pieces.push_back({a, b, c});
      left.erase(left.begin() + static_cast<std::ptrdiff_t>(i));
      guard = i;
      clipped = true;
    }
    if (!clipped) return {};  // not simple: the caller sweeps the boundary instead
  }
  if (left.size() == 3 && cross3(pts[left[0]], pts[left[1]], pts[left[2]]) > 0) pieces.push_back(left);

  // Hertel–Mehlhorn: remove a diagonal when the merged piece is convex; repeat.
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t p = 0; p < pieces.size(); ++p) {
      if (pieces[p].empty()) continue;
      for (std::size_t q = p + 1; q < pieces.size() && !merged; ++q) {
        if (pieces[q].empty()) continue;
        const auto& P = pieces[p];
        const auto& Q = pieces[q];
        // A directed edge u→v of P that Q has as v→u.
        for (std::size_t i = 0; i < P.size() && !merged; ++i) {
          const std::uint32_t u = P[i], v = P[(i + 1) % P.size()];
          for (std::size_t j = 0; j < Q.size(); ++j) {
            if (Q[j] != v || Q[(j + 1) % Q.size()] != u) continue;
            // P from v round to u, then Q from u round to v (without repeating them).
            std::vector<std::uint32_t> ring;
            for (std::size_t t = 0; t < P.size(); ++t) ring.push_back(P[(i + 1 + t) % P.size()]);
            for (std::size_t t = 2; t < Q.size(); ++t) ring.push_back(Q[(j + t) % Q.size()]);
            if (convex_ring(pts, ring)) {
              pieces[p] = std::move(ring);
              pieces[q].clear();
              merged = true;
            }
            break;
          }
        }
      }
    }
  }
  Paths out;
  for (const auto& ring : pieces) {
    if (ring.size() < 3) continue;
    Path piece;
    for (std::uint32_t k : ring) piece.push_back(pts[k]);
    out.push_back(std::move(piece));
  }
  return out;
}

Paths union_balanced(const Paths& polygons) {
  // Unions of neighbours first, then of those: every level drops the inner edges, so
  // no sweep sees all the overlapping pieces at once (their crossings are what costs).
  std::vector<Paths> level;
  level.reserve(polygons.size());
  for (const Path& p : polygons) level.push_back(Paths{p});
  if (level.empty()) return {};
  while (level.size() > 1) {
    std::vector<Paths> next;
    next.reserve((level.size() + 1) / 2);
    for (std::size_t i = 0; i < level.size(); i += 2) {
      if (i + 1 == level.size()) {
        next.push_back(std::move(level[i]));
        break;
      }
      ClipperLib::Clipper clip;
      clip.AddPaths(level[i], ClipperLib::ptSubject, true);
      clip.AddPaths(level[i + 1], ClipperLib::ptClip, true);
      Paths u;
      clip.Execute(ClipperLib::ctUnion, u, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
      next.push_back(std::move(u));
    }
    level = std::move(next);
  }
  if (level.front().size() == 1 && polygons.size() == 1) {  // a single convex piece: orient it
    Paths one = std::move(level.front());
    if (!ClipperLib::Orientation(one.front())) ClipperLib::ReversePath(one.front());
    return one;
  }
  return std::move(level.front());
}

Path convex_sum(const Path& a, const Path& b) {
  std::vector<IntPoint> sums;
  sums.reserve(a.size() * b.size());
  for (const IntPoint& p : a)
    for (const IntPoint& q : b) sums.push_back({p.X + q.X, p.Y + q.Y});
  std::sort(sums.begin(), sums.end(), [](const IntPoint& l, const IntPoint& r) { return l.X < r.X || (l.X == r.X && l.Y < r.Y); });
  sums.erase(std::unique(sums.begin(), sums.end(), [](const IntPoint& l, const IntPoint& r) { return l.X == r.X && l.Y == r.Y; }),
             sums.end());
  if (sums.size() < 3) return sums;
  // Andrew's monotone chain, strictly convex, CCW.
  Path hull(2 * sums.size());
  std::size_t k = 0;
  for (const IntPoint& p : sums) {
    while (k >= 2 && cross3(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = sums.size() - 1, lower = k + 1; i-- > 0;) {
    const IntPoint& p = sums[i];
    while (k >= lower && cross3(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  hull.resize(k - 1);
  return hull;
}

Engine::~Engine() {
  for (auto& p : cache_) delete p.load();
}

std::uint32_t Engine::add_shape(std::uint32_t item, Orientation o) {
  if (frozen_) throw InternalError("nest: shape added after freeze");
  Shape s;
  s.item = item;
  s.orientation = o;
  s.outline = to_path(transform(cleaned[item], o.rotation_deg, o.mirrored, {0, 0}), scale);
  if (s.outline.size() < 3) throw UserError("item " + problem_.items[item].id + ": too small to nest");
  s.inflated = offset_path(s.outline, problem_.spacing_mm * 0.5 * scale, std::max(0.25, problem_.spacing_mm * 0.5 * scale * 0.005));
  s.convex = convex_pieces(s.outline);
  bbox(s.outline, s.minx, s.miny, s.maxx, s.maxy);
  bbox(s.inflated, s.iminx, s.iminy, s.imaxx, s.imaxy);
  s.size = static_cast<double>(std::max(s.imaxx - s.iminx, s.imaxy - s.iminy));
  s.area_mm2 = polygon_area(cleaned[item]);
  shapes.push_back(std::move(s));
  return static_cast<std::uint32_t>(shapes.size() - 1);
}

std::uint32_t Engine::shape_of(std::uint32_t item, Orientation o) {
  const double n = norm_angle(o.rotation_deg);
  for (std::uint32_t k = 0; k < shapes.size(); ++k) {
    const Shape& s = shapes[k];
    if (s.item == item && s.orientation.mirrored == o.mirrored && std::abs(s.orientation.rotation_deg - n) < 1e-9)
      return k;
  }
  return add_shape(item, {n, o.mirrored});
}

std::uint32_t Engine::add_region(const Polygon& region) {
  if (frozen_) throw InternalError("nest: region added after freeze");
  Shape s;
  s.item = kNoItem;
  s.outline = to_path(clean_polygon(region, "forbidden region"), scale);
  if (s.outline.size() < 3) throw UserError("forbidden region: too small");
  s.inflated = offset_path(s.outline, problem_.spacing_mm * 0.5 * scale, std::max(0.25, problem_.spacing_mm * 0.5 * scale * 0.005));
  s.convex = convex_pieces(s.outline);
  bbox(s.outline, s.minx, s.miny, s.maxx, s.maxy);
  bbox(s.inflated, s.iminx, s.iminy, s.imaxx, s.imaxy);
  s.size = static_cast<double>(std::max(s.maxx - s.minx, s.maxy - s.miny));
  shapes.push_back(std::move(s));
  return static_cast<std::uint32_t>(shapes.size() - 1);
}

void Engine::freeze() {
  frozen_ = shapes.size();
  cache_ = std::vector<std::atomic<const Nfp*>>(frozen_ * frozen_);
  for (auto& p : cache_) p.store(nullptr);
}

bool Engine::ifr(std::uint32_t k, cInt length, cInt& x0, cInt& x1, cInt& y0, cInt& y1) const {
  const Shape& s = shapes[k];
  x0 = margin - s.minx;
  x1 = length - margin - s.maxx;
  y0 = margin - s.miny;
  y1 = width - margin - s.maxy;
  return x0 <= x1 && y0 <= y1;
}

const Nfp& Engine::nfp(std::uint32_t fixed, std::uint32_t moving) const {
  const std::size_t idx = static_cast<std::size_t>(fixed) * frozen_ + moving;
  if (const Nfp* p = cache_[idx].load(std::memory_order_acquire)) return *p;
  // NFP(A + D, B + D) = NFP(A, B) + D(spacing) for a disc D of radius spacing/2: the
  // sum is taken on the outlines (few vertices) and offset once at the end.
  const Path& a = shapes[fixed].outline;
  const Path& b = shapes[moving].outline;
  auto out = std::make_unique<Nfp>();
  const Paths& ca = shapes[fixed].convex;
  const Paths& cb = shapes[moving].convex;
  if (!ca.empty() && !cb.empty()) {
    // A ⊕ −B is the union of the sums of their convex pieces: few small convex polygons
    // instead of |A|·|B| overlapping quads (whose union is what costs).
    Paths sums;
    sums.reserve(ca.size() * cb.size());
    Path neg;
    for (const Path& pb : cb) {
      neg.resize(pb.size());
      for (std::size_t i = 0; i < pb.size(); ++i) neg[pb.size() - 1 - i] = IntPoint{-pb[i].X, -pb[i].Y};  // CCW again
      for (const Path& pa : ca) {
        Path h = convex_sum(pa, neg);
        if (h.size() >= 3) sums.push_back(std::move(h));
      }
    }
    out->paths = union_balanced(sums);
  } else {
    Path nb(b.size());
    for (std::size_t i = 0; i < b.size(); ++i) nb[i] = IntPoint{-b[i].X, -b[i].Y};
    Paths sum;
    // Boundary of A swept by -B: every relative position where the boundaries meet.
    ClipperLib::MinkowskiSum(nb, a, sum, true);
    // The positions where one lies wholly inside the other: A - b0 and a0 - B.
    Path a_shift(a.size()), b_shift(nb.size());
    for (std::size_t i = 0; i < a.size(); ++i) a_shift[i] = IntPoint{a[i].X - b[0].X, a[i].Y - b[0].Y};
    for (std::size_t i = 0; i < nb.size(); ++i) b_shift[i] = IntPoint{nb[i].X + a[0].X, nb[i].Y + a[0].Y};
    ClipperLib::Clipper clip;
    clip.AddPaths(sum, ClipperLib::ptSubject, true);
    clip.AddPath(a_shift, ClipperLib::ptClip, true);
    clip.AddPath(b_shift, ClipperLib::ptClip, true);
    clip.Execute(ClipperLib::ctUnion, out->paths, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  }
  // Holes are positions where the moving shape fits inside a pocket of the fixed one.
  // Rounding in the union of the Minkowski quads also leaves sliver holes that are not
  // feasible: keep a hole only when the shapes placed at one of its vertices do not overlap.
  const double area_a = std::abs(ClipperLib::Area(a)), area_b = std::abs(ClipperLib::Area(b));
  const double tiny = 1e-6 * std::min(area_a, area_b);
  std::erase_if(out->paths, [&](const Path& ring) {
    if (ring.size() < 3) return true;
    if (ClipperLib::Area(ring) >= 0) return false;
    for (std::size_t v = 0; v < ring.size(); v += std::max<std::size_t>(1, ring.size() / 3)) {
      Path moved(b.size());
      for (std::size_t i = 0; i < b.size(); ++i) moved[i] = IntPoint{b[i].X + ring[v].X, b[i].Y + ring[v].Y};
      ClipperLib::Clipper ci;
      ci.AddPath(a, ClipperLib::ptSubject, true);
      ci.AddPath(moved, ClipperLib::ptClip, true);
      Paths inter;
      ci.Execute(ClipperLib::ctIntersection, inter, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
      if (std::abs(path_area(inter)) > tiny) return true;
    }
    return false;
  });
  const double grow = problem_.spacing_mm * scale;
  if (grow > 0) {
    const double arc_tol = std::max(0.25, grow * 0.005);
    ClipperLib::ClipperOffset co(2.0, arc_tol);
    co.AddPaths(out->paths, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
    Paths grown;
    co.Execute(grown, grow + kArcSlack * arc_tol + 1);  // chords inside the arcs (kArcSlack)
    out->paths = std::move(grown);
  }
  finish_nfp(*out);
  const Nfp* expected = nullptr;
  Nfp* fresh = out.release();
  if (!cache_[idx].compare_exchange_strong(expected, fresh, std::memory_order_acq_rel)) {
    delete fresh;
    return *expected;
  }
  return *fresh;
}

void Engine::prefetch(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs) const {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> todo;
  for (const auto& [f, m] : pairs)
    if (!cache_[static_cast<std::size_t>(f) * frozen_ + m].load(std::memory_order_acquire)) todo.push_back({f, m});
  if (todo.size() < 2 || nfp_threads < 2) return;  // nfp() computes them when asked
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(nfp_threads);
  auto work = [&](unsigned t) {
    try {
      for (std::size_t i; (i = next.fetch_add(1)) < todo.size();) nfp(todo[i].first, todo[i].second);
    } catch (...) {
      errors[t] = std::current_exception();
      next = todo.size();
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < nfp_threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& th : pool) th.join();
  for (auto& err : errors)
    if (err) std::rethrow_exception(err);
}

namespace {

// One edge's contribution to the horizontal-ray inside test at (dx, dy): 1 flips the
// parity, 0 does nothing, -1 means (dx, dy) lies on the edge.
inline int ray_step(const IntPoint& a, const IntPoint& b, cInt dx, cInt dy) {
  const bool ua = a.Y > dy, ub = b.Y > dy;
  if (ua != ub) {
    const cInt cr = (b.X - a.X) * (dy - a.Y) - (dx - a.X) * (b.Y - a.Y);
    if (cr == 0) return -1;
    return ((cr > 0) == (b.Y > a.Y)) ? 1 : 0;
  }
  if (a.Y == dy && b.Y == dy) return ((a.X <= dx && dx <= b.X) || (b.X <= dx && dx <= a.X)) ? -1 : 0;
  if (a.Y == dy && a.X == dx) return -1;
  return 0;
}

inline double seg_dist2(const IntPoint& a, const IntPoint& b, double px, double py) {
  const double ux = static_cast<double>(b.X - a.X), uy = static_cast<double>(b.Y - a.Y);
  const double wx = px - static_cast<double>(a.X), wy = py - static_cast<double>(a.Y);
  const double uu = ux * ux + uy * uy;
  double t = uu > 0 ? (wx * ux + wy * uy) / uu : 0;
  t = std::clamp(t, 0.0, 1.0);
  const double ex = wx - t * ux, ey = wy - t * uy;
  return ex * ex + ey * ey;
}

// -1: on the boundary, 0: outside, 1: inside (exact).
int classify(const Nfp& f, cInt dx, cInt dy) {
  const IntPoint* pts = f.pts.data();
  bool inside = false;
  std::uint32_t start = 0;
  for (std::uint32_t end : f.ring_end) {
    for (std::uint32_t i = start; i < end; ++i) {
      const int r = ray_step(pts[i], pts[i + 1 == end ? start : i + 1], dx, dy);
      if (r < 0) return -1;
      if (r) inside = !inside;
    }
    start = end;
  }
  return inside ? 1 : 0;
}

double boundary_distance(const Nfp& f, double px, double py) {
  const IntPoint* pts = f.pts.data();
  std::uint32_t start = 0;
  double best = std::numeric_limits<double>::max();
  for (std::uint32_t end : f.ring_end) {
    for (std::uint32_t i = start; i < end; ++i) best = std::min(best, seg_dist2(pts[i], pts[i + 1 == end ? start : i + 1], px, py));
    start = end;
  }
  return std::sqrt(best);
}

// classify() on the grid: only the edges of the point's row can meet its ray.
int classify_grid(const Nfp& f, cInt dx, cInt dy) {
  const std::size_t row = static_cast<std::size_t>((dy - f.miny) / f.cell_h);
  bool inside = false;
  for (std::uint32_t i = f.row_first[row], e = f.row_first[row + 1]; i < e; ++i) {
    const auto& s = f.segs[f.row_segs[i]];
    const int r = ray_step(s.first, s.second, dx, dy);
    if (r < 0) return -1;
    if (r) inside = !inside;
  }
  return inside ? 1 : 0;
}

// boundary_distance() on the grid: rings of cells around the point's cell, until the
// nearest edge found is closer than any cell not yet visited.
double distance_grid(const Nfp& f, cInt dx, cInt dy) {
  const int g = f.grid;
  const int cx = static_cast<int>((dx - f.minx) / f.cell_w), cy = static_cast<int>((dy - f.miny) / f.cell_h);
  const double px = static_cast<double>(dx), py = static_cast<double>(dy);
  const double cw = static_cast<double>(f.cell_w), ch = static_cast<double>(f.cell_h);
  const double ox = px - static_cast<double>(f.minx), oy = py - static_cast<double>(f.miny);
  double best = std::numeric_limits<double>::max();
  auto visit = [&](int x, int y) {
    const std::size_t c = static_cast<std::size_t>(y) * g + x;
    for (std::uint32_t i = f.cell_first[c], e = f.cell_first[c + 1]; i < e; ++i) {
      const auto& s = f.segs[f.cell_segs[i]];
      best = std::min(best, seg_dist2(s.first, s.second, px, py));
    }
  };
  for (int r = 0;; ++r) {
    const int x0 = cx - r, x1 = cx + r, y0 = cy - r, y1 = cy + r;
    if (r == 0) {
      visit(cx, cy);
    } else {
      for (int x = std::max(0, x0); x <= std::min(g - 1, x1); ++x) {
        if (y0 >= 0) visit(x, y0);
        if (y1 < g) visit(x, y1);
      }
      for (int y = std::max(0, y0 + 1); y <= std::min(g - 1, y1 - 1); ++y) {
        if (x0 >= 0) visit(x0, y);
        if (x1 < g) visit(x1, y);
      }
    }
    if (x0 <= 0 && y0 <= 0 && x1 >= g - 1 && y1 >= g - 1) break;  // every cell visited
    // Distance from the point to the nearest side of the visited block that has cells
    // beyond it: every unvisited edge is at least that far.
    double lb = std::numeric_limits<double>::max();
    if (x0 > 0) lb = std::min(lb, ox - x0 * cw);
    if (x1 < g - 1) lb = std::min(lb, (x1 + 1) * cw - ox);
    if (y0 > 0) lb = std::min(lb, oy - y0 * ch);
    if (y1 < g - 1) lb = std::min(lb, (y1 + 1) * ch - oy);
    if (best <= lb * lb) break;
  }
  return std::sqrt(best);
}

void build_grid(Nfp& f) {
  const std::size_t edges = f.pts.size();
  if (edges < 8) return;
  const int g = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(edges)) * 3), 8, 64);
  f.grid = g;
  f.cell_w = (f.maxx - f.minx) / g + 1;
  f.cell_h = (f.maxy - f.miny) / g + 1;
  f.cells.assign(static_cast<std::size_t>(g) * g, 0);
  f.segs.clear();
  f.segs.reserve(edges);
  std::uint32_t start = 0;
  for (std::uint32_t end : f.ring_end) {
    for (std::uint32_t i = start; i < end; ++i) f.segs.push_back({f.pts[i], f.pts[i + 1 == end ? start : i + 1]});
    start = end;
  }
  // Cell and row ranges of each edge (one unit of slack each side), counted, then filled.
  const std::size_t ncell = static_cast<std::size_t>(g) * g;
  f.cell_first.assign(ncell + 1, 0);
  f.row_first.assign(static_cast<std::size_t>(g) + 1, 0);
  auto range = [&](const std::pair<IntPoint, IntPoint>& s, int& cx0, int& cx1, int& cy0, int& cy1) {
    const IntPoint a = s.first, b = s.second;
    cx0 = std::max(0, static_cast<int>((std::min(a.X, b.X) - 1 - f.minx) / f.cell_w));
    cx1 = std::min(g - 1, static_cast<int>((std::max(a.X, b.X) + 1 - f.minx) / f.cell_w));
    cy0 = std::max(0, static_cast<int>((std::min(a.Y, b.Y) - 1 - f.miny) / f.cell_h));
    cy1 = std::min(g - 1, static_cast<int>((std::max(a.Y, b.Y) + 1 - f.miny) / f.cell_h));
  };
  // Cells an edge meets: per row of its box, the columns its (slightly widened) span
  // over that row's y-range covers.
  auto for_cells = [&](const std::pair<IntPoint, IntPoint>& s, auto&& fn) {
    int cx0, cx1, cy0, cy1;
    range(s, cx0, cx1, cy0, cy1);
    const double ax = static_cast<double>(s.first.X), ay = static_cast<double>(s.first.Y);
    const double bx = static_cast<double>(s.second.X), by = static_cast<double>(s.second.Y);
    for (int cy = cy0; cy <= cy1; ++cy) {
      int lo = cx0, hi = cx1;
      if (ay != by && cx1 > cx0) {
        const double y0 = static_cast<double>(f.miny + static_cast<cInt>(cy) * f.cell_h) - 1;
        const double y1 = y0 + static_cast<double>(f.cell_h) + 2;
        double t0 = (y0 - ay) / (by - ay), t1 = (y1 - ay) / (by - ay);
        if (t0 > t1) std::swap(t0, t1);
        t0 = std::clamp(t0, 0.0, 1.0);
        t1 = std::clamp(t1, 0.0, 1.0);
        const double xa = ax + t0 * (bx - ax), xb = ax + t1 * (bx - ax);
        const double xl = std::min(xa, xb) - 2, xr = std::max(xa, xb) + 2;
        lo = std::max(cx0, static_cast<int>(std::floor((xl - static_cast<double>(f.minx)) / static_cast<double>(f.cell_w))));
        hi = std::min(cx1, static_cast<int>(std::floor((xr - static_cast<double>(f.minx)) / static_cast<double>(f.cell_w))));
      }
      for (int cx = lo; cx <= hi; ++cx) fn(cy, cx);
    }
  };
  for (const auto& s : f.segs) {
    int cx0, cx1, cy0, cy1;
    range(s, cx0, cx1, cy0, cy1);
    for (int cy = cy0; cy <= cy1; ++cy) ++f.row_first[static_cast<std::size_t>(cy) + 1];
    for_cells(s, [&](int cy, int cx) { ++f.cell_first[static_cast<std::size_t>(cy) * g + cx + 1]; });
  }
  for (std::size_t i = 0; i < ncell; ++i) f.cell_first[i + 1] += f.cell_first[i];
  for (int i = 0; i < g; ++i) f.row_first[static_cast<std::size_t>(i) + 1] += f.row_first[static_cast<std::size_t>(i)];
  f.cell_segs.assign(f.cell_first[ncell], 0);
  f.row_segs.assign(f.row_first[static_cast<std::size_t>(g)], 0);
  std::vector<std::uint32_t> cfill(f.cell_first.begin(), f.cell_first.end() - 1);
  std::vector<std::uint32_t> rfill(f.row_first.begin(), f.row_first.end() - 1);
  for (std::uint32_t si = 0; si < f.segs.size(); ++si) {
    const auto& s = f.segs[si];
    int cx0, cx1, cy0, cy1;
    range(s, cx0, cx1, cy0, cy1);
    for (int cy = cy0; cy <= cy1; ++cy) f.row_segs[rfill[static_cast<std::size_t>(cy)]++] = si;
    for_cells(s, [&](int cy, int cx) {
      const std::size_t c = static_cast<std::size_t>(cy) * g + cx;
      f.cell_segs[cfill[c]++] = si;
      f.cells[c] = 2;
    });
  }
  for (int cy = 0; cy < g; ++cy)
    for (int cx = 0; cx < g; ++cx) {
      std::uint8_t& c = f.cells[static_cast<std::size_t>(cy) * g + cx];
      if (c == 2) continue;
      const cInt px = f.minx + cx * f.cell_w + f.cell_w / 2, py = f.miny + cy * f.cell_h + f.cell_h / 2;
      c = classify_grid(f, px, py) == 1 ? 1 : 0;
    }
}


}  // namespace

void finish_nfp(Nfp& f) {
  f.pts.clear();
  f.ring_end.clear();
  f.minx = f.miny = std::numeric_limits<cInt>::max();
  f.maxx = f.maxy = std::numeric_limits<cInt>::min();
  for (const Path& r : f.paths) {
    if (r.size() < 3) continue;
    for (const IntPoint& q : r) {
      f.pts.push_back(q);
      f.minx = std::min(f.minx, q.X); f.maxx = std::max(f.maxx, q.X);
      f.miny = std::min(f.miny, q.Y); f.maxy = std::max(f.maxy, q.Y);
    }
    f.ring_end.push_back(static_cast<std::uint32_t>(f.pts.size()));
  }
  f.grid = 0;
  if (f.pts.empty()) f.minx = f.miny = f.maxx = f.maxy = 0;
  else build_grid(f);
}

double penetration_reference(const Nfp& f, cInt dx, cInt dy) {
  if (dx <= f.minx || dx >= f.maxx || dy <= f.miny || dy >= f.maxy) return 0;
  if (classify(f, dx, dy) != 1) return 0;
  return std::max(boundary_distance(f, static_cast<double>(dx), static_cast<double>(dy)), 1e-3);
}

double penetration(const Nfp& f, cInt dx, cInt dy) {
  if (dx <= f.minx || dx >= f.maxx || dy <= f.miny || dy >= f.maxy) return 0;
  if (f.grid) {
    const cInt rx = dx - f.minx, ry = dy - f.miny;
    const cInt cx = rx / f.cell_w, cy = ry / f.cell_h;
    const std::uint8_t c = f.cells[static_cast<std::size_t>(cy) * f.grid + static_cast<std::size_t>(cx)];
    if (c == 0) return 0;
    if (c == 2 && classify_grid(f, dx, dy) != 1) return 0;
    return std::max(distance_grid(f, dx, dy), 1e-3);
  }
  if (classify(f, dx, dy) != 1) return 0;
  return std::max(boundary_distance(f, static_cast<double>(dx), static_cast<double>(dy)), 1e-3);
}

bool feasible_at(const Engine& e, const std::vector<Placed>& placed, std::uint32_t k, cInt x, cInt y) {
  for (const Placed& q : placed)
    if (penetration(e.nfp(q.shape, k), x - q.x, y - q.y) > 0) return false;
  return true;
}

cInt used_length(const Engine& e, const std::vector<Placed>& placed) {
  cInt l = 0;
  bool any = false;
  for (const Placed& q : placed) {
    const Shape& s = e.shapes[q.shape];
    if (s.item == kNoItem) continue;
    l = std::max(l, q.x + s.maxx);
    any = true;
  }
  return any ? l + e.margin : 0;
}

// ---- bottom-left fill -----------------------------------------------------------------

std::vector<Placed> bottom_left(const Engine& e, const std::vector<std::uint32_t>& items,
                                const std::vector<Placed>& fixed, cInt length, const std::atomic<bool>* stop) {
  std::vector<Placed> all = fixed;
  std::vector<Placed> out(items.size(), Placed{kNoItem, 0, 0});
  static constexpr int kNudge[][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {-1, 1}, {1, -1}, {2, 0}, {0, 2},
                                      {2, 1}, {1, 2}, {2, 2}, {-2, 2}, {2, -2}, {3, 3}, {-1, 3}, {3, -1}};
  std::vector<IntPoint> cand;
  for (std::size_t c = 0; c < items.size(); ++c) {
    if (stop && stop->load()) throw Cancelled();
    bool found = false;
    Placed best{kNoItem, 0, 0};
    cInt best_sx = 0, best_sy = 0;
    if (e.nfp_threads > 1) {
      std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
      for (std::uint32_t k : e.item_shapes[items[c]])
        for (const Placed& q : all) pairs.push_back({q.shape, k});
      e.prefetch(pairs);
    }
    for (std::uint32_t k : e.item_shapes[items[c]]) {
      cInt x0, x1, y0, y1;
      if (!e.ifr(k, length, x0, x1, y0, y1)) continue;
      const Shape& s = e.shapes[k];
      // Cannot beat the best so far: skip.
      if (found && x0 + s.minx > best_sx) continue;
      ClipperLib::Clipper clip;
      Path rect{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
      if (x0 == x1 || y0 == y1) {
        // A degenerate inner-fit rectangle (part exactly as wide as the strip): test
        // candidate points along it directly.
        rect = Path{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
      }
      clip.AddPath(rect, ClipperLib::ptSubject, true);
      Path tmp;
      for (const Placed& q : all) {
        const Nfp& f = e.nfp(q.shape, k);
        if (f.pts.empty()) continue;
        if (f.maxx + q.x <= x0 || f.minx + q.x >= x1 || f.maxy + q.y <= y0 || f.miny + q.y >= y1) continue;
        for (const Path& r : f.paths) {
          tmp.resize(r.size());
          for (std::size_t i = 0; i < r.size(); ++i) tmp[i] = IntPoint{r[i].X + q.x, r[i].Y + q.y};
          clip.AddPath(tmp, ClipperLib::ptClip, true);
        }
      }
      Paths free;
      clip.Execute(ClipperLib::ctDifference, free, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
      cand.clear();
      for (const Path& r : free)
        for (const IntPoint& q : r) cand.push_back(q);
      if (x0 == x1 || y0 == y1) {
        cand.push_back({x0, y0});
        cand.push_back({x1, y1});
      }
      std::sort(cand.begin(), cand.end(), [](const IntPoint& a, const IntPoint& b) {
        return a.X != b.X ? a.X < b.X : a.Y < b.Y;
      });
      int tried = 0;
      for (const IntPoint& q : cand) {
        if (found && q.X + s.minx > best_sx) break;
        if (++tried > 400) break;
        bool ok = false;
        cInt px = 0, py = 0;
        for (const auto& d : kNudge) {
          px = q.X + d[0];
          py = q.Y + d[1];
          if (px < x0 || px > x1 || py < y0 || py > y1) continue;
          if (feasible_at(e, all, k, px, py)) { ok = true; break; }
        }
        if (!ok) continue;
        const cInt sx = px + s.minx, sy = py + s.miny;
        if (!found || sx < best_sx || (sx == best_sx && sy < best_sy)) {
          found = true;
          best = Placed{k, px, py};
          best_sx = sx;
          best_sy = sy;
        }
        break;
      }
    }
    if (found) {
      out[c] = best;
      all.push_back(best);
    }
  }
  return out;
}

// ---- overlap minimisation -------------------------------------------------------------

namespace {

struct SeparatorParams {
  int global_samples = 50;     ///< positions sampled over the whole strip per move
  int focused_samples = 25;    ///< positions sampled within the part's own box per move
  int descents = 3;            ///< best distinct samples refined by coordinate descent
  int max_strikes = 3;         ///< restarts from the best state without real improvement
  int max_no_improve = 200;    ///< sweeps without real (2 %) improvement per strike
  double weight_low = 1.2;     ///< weight factor of the least overlapping pair
  double weight_high = 2.0;    ///< weight factor of the most overlapping pair
  double weight_decay = 0.95;
};

class Separator {
public:
  Separator(const Engine& e, const std::vector<std::uint32_t>& items, const std::vector<Placed>& fixed,
            std::uint64_t seed, const SeparatorParams& p)
      : e_(e), items_(items), fixed_(fixed), rng_(seed), p_(p), n_(items.size()), nf_(fixed.size()) {
    ov_.assign(n_ * n_, 0);
    w_.assign(n_ * n_, 1);
    ovf_.assign(n_ * nf_, 0);
    wf_.assign(n_ * nf_, 1);
    order_.reserve(n_);
    // Shape penalty (Gardeyn & Wauters): an overlap costs more between large parts, so
    // the search moves the small ones into the gaps first. pen = area^(1/4), units^(1/2).
    pen_.resize(e.shapes.size());
    for (std::size_t k = 0; k < e.shapes.size(); ++k) {
      double a = e.shapes[k].area_mm2 * e.scale * e.scale;
      if (!(a > 0)) a = e.shapes[k].size * e.shapes[k].size;
      pen_[k] = std::sqrt(std::sqrt(a));
    }
  }

  void set_params(const SeparatorParams& p) { p_ = p; }

  std::vector<Placed> cur;
  cInt length = 0;

  void load(const std::vector<Placed>& s, cInt len) {
    cur = s;
    length = len;
  }

  /// Cuts the strip to `target` at a random x: parts right of the cut move left.
  void shrink(cInt target) {
    const cInt delta = length - target;
    const cInt cut = rng_.range(0, length);
    for (std::size_t i = 0; i < n_; ++i) {
      Placed& q = cur[i];
      const Shape& s = e_.shapes[q.shape];
      if (q.x + s.minx >= cut) q.x -= delta;
      cInt x0, x1, y0, y1;
      if (!e_.ifr(q.shape, target, x0, x1, y0, y1)) {
        // Too long for the shorter strip in this orientation: take an allowed one that
        // fits (strip_search never goes below the shortest orientation of any part).
        for (std::uint32_t k : e_.item_shapes[items_[i]])
          if (e_.ifr(k, target, x0, x1, y0, y1)) {
            q.shape = k;
            break;
          }
        if (x0 > x1 || y0 > y1) continue;  // none fits: left where it is, counted as outside by the check
      }
      q.x = std::clamp(q.x, x0, x1);
      q.y = std::clamp(q.y, y0, y1);
    }
    length = target;
  }

  /// Swaps two large parts of different size (box centres exchanged): a disruption that
  /// lets the search leave a local optimum. "Large": the biggest parts that together
  /// make 75 % of the total area. Parts whose centre lay on a swapped part travel with it
  /// (a big part swapped with a small one would otherwise land on all of them).
  void swap_two() {
    if (n_ < 2) return;
    if (large_cutoff_ < 0) {
      std::vector<double> a(n_);
      double total = 0;
      for (std::size_t i = 0; i < n_; ++i) total += a[i] = e_.shapes[cur[i].shape].area_mm2;
      std::sort(a.begin(), a.end(), std::greater<>());
      double acc = 0;
      large_cutoff_ = a.back();
      for (double v : a)
        if ((acc += v) > 0.75 * total) {
          large_cutoff_ = v;
          break;
        }
    }
    large_.clear();
    for (std::size_t i = 0; i < n_; ++i)
      if (e_.shapes[cur[i].shape].area_mm2 >= large_cutoff_) large_.push_back(i);
    if (large_.empty()) return;
    const std::size_t i = large_[rng_.index(large_.size())];
    const double ai = e_.shapes[cur[i].shape].area_mm2;
    other_.clear();
    for (std::size_t j : large_)
      if (std::abs(e_.shapes[cur[j].shape].area_mm2 - ai) > 0.01 * ai) other_.push_back(j);
    std::size_t j = i;
    if (!other_.empty()) j = other_[rng_.index(other_.size())];
    else
      while (j == i) j = rng_.index(n_);
    auto centre = [&](const Placed& q) {
      const Shape& sh = e_.shapes[q.shape];
      return IntPoint{q.x + (sh.minx + sh.maxx) / 2, q.y + (sh.miny + sh.maxy) / 2};
    };
    // Parts carried along: centre inside the outline of i (or j), before the swap.
    auto riders = [&](std::size_t host, std::vector<std::size_t>& out) {
      out.clear();
      const Placed& h = cur[host];
      const Shape& sh = e_.shapes[h.shape];
      for (std::size_t k = 0; k < n_; ++k) {
        if (k == i || k == j) continue;
        const IntPoint c = centre(cur[k]);
        if (c.X <= h.x + sh.minx || c.X >= h.x + sh.maxx || c.Y <= h.y + sh.miny || c.Y >= h.y + sh.maxy) continue;
        if (ClipperLib::PointInPolygon(IntPoint{c.X - h.x, c.Y - h.y}, sh.outline) == 1) out.push_back(k);
      }
    };
    riders(i, ride_i_);
    riders(j, ride_j_);
    const IntPoint ci = centre(cur[i]), cj = centre(cur[j]);
    const cInt dix = cj.X - ci.X, diy = cj.Y - ci.Y;  // i moves by (dix, diy), j by the opposite
    auto shift = [&](std::size_t k, cInt dx, cInt dy) {
      Placed& q = cur[k];
      q.x += dx;
      q.y += dy;
      cInt x0, x1, y0, y1;
      if (!e_.ifr(q.shape, length, x0, x1, y0, y1)) return;
      q.x = std::clamp(q.x, x0, x1);
      q.y = std::clamp(q.y, y0, y1);
    };
    shift(i, dix, diy);
    shift(j, -dix, -diy);
    for (std::size_t k : ride_i_) shift(k, dix, diy);
    for (std::size_t k : ride_j_) shift(k, -dix, -diy);
  }

  /// Guided local search until no overlap (true) or stalled / out of time (false). On
  /// failure `cur` is the least overlapping state found.
  bool separate(const SearchLimits& lim) {
    std::fill(w_.begin(), w_.end(), 1.0);
    std::fill(wf_.begin(), wf_.end(), 1.0);
    recompute_all();
    double total = total_overlap();
    last_overlap = total;
    if (total == 0) return true;
    double best_total = total;
    best_ = cur;
    int strikes = 0;
    while (strikes < p_.max_strikes) {
      const double strike_start = best_total;
      int no_improve = 0;
      while (no_improve < p_.max_no_improve) {
        if (out_of_time(lim)) {
          cur = best_;
          last_overlap = best_total;
          return false;
        }
        order_.clear();
        for (std::size_t i = 0; i < n_; ++i)
          if (item_overlap(i) > 0) order_.push_back(i);
        for (std::size_t i = order_.size(); i > 1; --i) std::swap(order_[i - 1], order_[rng_.index(i)]);
        for (std::size_t i : order_) {
          if (item_overlap(i) > 0) move(i);
        }
        total = total_overlap();
        if (total == 0) {
          last_overlap = 0;
          return true;
        }
        if (total < best_total) {
          // Only a real improvement (2 %) buys more sweeps.
          if (total < best_total * 0.98) no_improve = 0;
          else ++no_improve;
          best_total = total;
          best_ = cur;
        } else {
          ++no_improve;
        }
        update_weights();
      }
      if (best_total < strike_start * 0.98) strikes = 0;
      else ++strikes;
      cur = best_;
      recompute_all();
    }
    last_overlap = best_total;
    return false;
  }

  double last_overlap = 0;  ///< unweighted overlap of `cur` after separate()

private:
  const Engine& e_;
  const std::vector<std::uint32_t>& items_;
  const std::vector<Placed>& fixed_;
  Rng rng_;
  SeparatorParams p_;
  std::size_t n_, nf_;
  std::vector<double> ov_, w_, ovf_, wf_;
  std::vector<double> pen_;  ///< per shape, see the constructor
  double large_cutoff_ = -1;  ///< swap_two(): area (mm²) from which a part is large
  std::vector<std::size_t> large_, other_, ride_i_, ride_j_;
  std::vector<std::size_t> order_;
  std::vector<Placed> best_;



  bool out_of_time(const SearchLimits& lim) {
    if (lim.stop && lim.stop->load(std::memory_order_relaxed)) return true;
    return Clock::now() >= lim.deadline;
  }

  double pd(const Placed& fixed, std::uint32_t k, cInt x, cInt y) const {
    const Nfp& f = e_.nfp(fixed.shape, k);
    const cInt dx = x - fixed.x, dy = y - fixed.y;
    if (dx <= f.minx || dx >= f.maxx || dy <= f.miny || dy >= f.maxy) return 0;
    const double v = penetration(f, dx, dy);
    if (v == 0) return 0;
    // A floor of 1 % of the larger part's extent: a barely overlapping position is not
    // almost free, so the search does not settle for it.
    const double eps = 0.01 * std::max(e_.shapes[fixed.shape].size, e_.shapes[k].size);
    return std::sqrt(v * v + eps * eps) * pen_[fixed.shape] * pen_[k];
  }

  struct Box {
    cInt x0, y0, x1, y1;
  };
  std::vector<Box> box_, fbox_;

  Box box_of(std::uint32_t k, cInt x, cInt y) const {
    const Shape& s = e_.shapes[k];
    return {x + s.iminx, y + s.iminy, x + s.imaxx, y + s.imaxy};
  }
  static bool apart(const Box& a, const Box& b) {
    return a.x0 >= b.x1 || b.x0 >= a.x1 || a.y0 >= b.y1 || b.y0 >= a.y1;
  }
  void refresh_boxes() {
    box_.resize(n_);
    fbox_.resize(nf_);
    for (std::size_t i = 0; i < n_; ++i) box_[i] = box_of(cur[i].shape, cur[i].x, cur[i].y);
    for (std::size_t f = 0; f < nf_; ++f) fbox_[f] = box_of(fixed_[f].shape, fixed_[f].x, fixed_[f].y);
    grid_build();
  }

  // Uniform grid over the strip: the parts whose boxes meet each cell.
  cInt cs_ = 1;
  int gx_ = 1, gy_ = 1;
  std::vector<std::vector<std::uint32_t>> cells_;
  mutable std::vector<std::uint32_t> stamp_;
  mutable std::uint32_t stamp_now_ = 0;

  void cell_range(const Box& b, int& cx0, int& cx1, int& cy0, int& cy1) const {
    cx0 = static_cast<int>(std::clamp<cInt>(b.x0 / cs_, 0, gx_ - 1));
    cx1 = static_cast<int>(std::clamp<cInt>(b.x1 / cs_, 0, gx_ - 1));
    cy0 = static_cast<int>(std::clamp<cInt>(b.y0 / cs_, 0, gy_ - 1));
    cy1 = static_cast<int>(std::clamp<cInt>(b.y1 / cs_, 0, gy_ - 1));
  }
  void grid_insert(std::size_t i) {
    int cx0, cx1, cy0, cy1;
    cell_range(box_[i], cx0, cx1, cy0, cy1);
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) cells_[static_cast<std::size_t>(cy) * gx_ + cx].push_back(static_cast<std::uint32_t>(i));
  }
  void grid_erase(std::size_t i) {
    int cx0, cx1, cy0, cy1;
    cell_range(box_[i], cx0, cx1, cy0, cy1);
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) {
        auto& c = cells_[static_cast<std::size_t>(cy) * gx_ + cx];
        for (std::size_t k = 0; k < c.size(); ++k)
          if (c[k] == i) {
            c[k] = c.back();
            c.pop_back();
            break;
          }
      }
  }
  void grid_build() {
    if (cells_.empty()) {
      double avg = 0;
      for (std::size_t i = 0; i < n_; ++i) avg += e_.shapes[cur[i].shape].size;
      avg = n_ ? avg / static_cast<double>(n_) : 1;
      cs_ = std::max<cInt>(1, static_cast<cInt>(avg * 0.75));
      cInt len = 0;
      for (std::size_t i = 0; i < n_; ++i) len = std::max(len, box_[i].x1);
      gx_ = static_cast<int>(std::min<cInt>(4096, len / cs_ + 2));
      gy_ = static_cast<int>(std::min<cInt>(4096, e_.width / cs_ + 2));
      cells_.resize(static_cast<std::size_t>(gx_) * gy_);
      stamp_.assign(n_, 0);
    }
    for (auto& c : cells_) c.clear();
    for (std::size_t i = 0; i < n_; ++i) grid_insert(i);
  }

  double eval(std::size_t i, std::uint32_t k, cInt x, cInt y, double bound) const {
    double c = 0;
    const double* wrow = &w_[i * n_];
    const Box me = box_of(k, x, y);
    const Box* boxes = box_.data();
    if (++stamp_now_ == 0) {
      std::fill(stamp_.begin(), stamp_.end(), 0);
      stamp_now_ = 1;
    }
    std::uint32_t* stamp = stamp_.data();
    int cx0, cx1, cy0, cy1;
    cell_range(me, cx0, cx1, cy0, cy1);
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx)
        for (std::uint32_t j : cells_[static_cast<std::size_t>(cy) * gx_ + cx]) {
          if (stamp[j] == stamp_now_) continue;
          stamp[j] = stamp_now_;
          if (j == i || apart(me, boxes[j])) continue;
          const double v = pd(cur[j], k, x, y);
          if (v > 0) {
            c += wrow[j] * v;
            if (c >= bound) return c;
          }
        }
    const double* wfrow = nf_ ? &wf_[i * nf_] : nullptr;
    for (std::size_t f = 0; f < nf_; ++f) {
      if (apart(me, fbox_[f])) continue;
      const double v = pd(fixed_[f], k, x, y);
      if (v > 0) {
        c += wfrow[f] * v;
        if (c >= bound) return c;
      }
    }
    return c;
  }

  double item_overlap(std::size_t i) const {
    double s = 0;
    for (std::size_t j = 0; j < n_; ++j) s += ov_[i * n_ + j];
    for (std::size_t f = 0; f < nf_; ++f) s += ovf_[i * nf_ + f];
    return s;
  }

  double total_overlap() const {
    double s = 0;
    for (double v : ov_) s += v;
    s *= 0.5;
    for (double v : ovf_) s += v;
    return s;
  }

  void update_row(std::size_t i) {
    const Placed& q = cur[i];
    for (std::size_t j = 0; j < n_; ++j) {
      if (j == i) continue;
      const double v = pd(cur[j], q.shape, q.x, q.y);
      ov_[i * n_ + j] = v;
      ov_[j * n_ + i] = v;
    }
    for (std::size_t f = 0; f < nf_; ++f) ovf_[i * nf_ + f] = pd(fixed_[f], q.shape, q.x, q.y);
  }

  void recompute_all() {
    refresh_boxes();
    std::fill(ov_.begin(), ov_.end(), 0.0);
    for (std::size_t i = 0; i < n_; ++i) {
      const Placed& q = cur[i];
      for (std::size_t j = i + 1; j < n_; ++j) {
        const double v = pd(cur[j], q.shape, q.x, q.y);
        ov_[i * n_ + j] = v;
        ov_[j * n_ + i] = v;
      }
      for (std::size_t f = 0; f < nf_; ++f) ovf_[i * nf_ + f] = pd(fixed_[f], q.shape, q.x, q.y);
    }
  }

  void update_weights() {
    double mx = 0;
    for (double v : ov_) mx = std::max(mx, v);
    for (double v : ovf_) mx = std::max(mx, v);
    if (mx <= 0) return;
    const double span = p_.weight_high - p_.weight_low;
    for (std::size_t i = 0; i < n_; ++i) {
      for (std::size_t j = i + 1; j < n_; ++j) {
        double& w = w_[i * n_ + j];
        const double v = ov_[i * n_ + j];
        if (v > 0) w = std::min(1e9, w * (p_.weight_low + span * v / mx));
        else w = std::max(1.0, w * p_.weight_decay);
        w_[j * n_ + i] = w;
      }
      for (std::size_t f = 0; f < nf_; ++f) {
        double& w = wf_[i * nf_ + f];
        const double v = ovf_[i * nf_ + f];
        if (v > 0) w = std::min(1e9, w * (p_.weight_low + span * v / mx));
        else w = std::max(1.0, w * p_.weight_decay);
      }
    }
  }

  struct Cand {
    Placed p;
    double v;
  };
  static constexpr int kMaxTop = 8;
  Cand top_[kMaxTop];
  int ntop_ = 0;

  // Keeps the `descents` best distinct candidates (sorted); near-duplicates (same
  // orientation, closer than `dup`) keep the better one.
  void report(const Placed& p, double v, double dup) {
    const int cap = std::clamp(p_.descents, 1, kMaxTop);
    for (int t = 0; t < ntop_; ++t) {
      const Placed& q = top_[t].p;
      if (q.shape == p.shape && std::abs(static_cast<double>(q.x - p.x)) < dup && std::abs(static_cast<double>(q.y - p.y)) < dup) {
        if (v >= top_[t].v) return;
        for (int u = t; u + 1 < ntop_; ++u) top_[u] = top_[u + 1];
        --ntop_;
        break;
      }
    }
    if (ntop_ == cap && v >= top_[ntop_ - 1].v) return;
    int at = std::min(ntop_, cap - 1);
    if (ntop_ < cap) ++ntop_;
    while (at > 0 && top_[at - 1].v > v) {
      top_[at] = top_[at - 1];
      --at;
    }
    top_[at] = {p, v};
  }
  double upper_bound() const {
    return ntop_ == std::clamp(p_.descents, 1, kMaxTop) ? top_[ntop_ - 1].v : std::numeric_limits<double>::max();
  }

  // Coordinate descent (after Gardeyn & Wauters): two candidates either side along one
  // axis (horizontal, vertical or a diagonal); a better one is taken and its step grows
  // ×1.1, else the step halves and another axis is drawn; until both steps are below
  // `limit` (units).
  void descend(std::size_t i, Cand& c, double step, double limit) {
    cInt x0, x1, y0, y1;
    if (!e_.ifr(c.p.shape, length, x0, x1, y0, y1)) return;
    limit = std::max(limit, 1.0);
    double sx = step, sy = step;
    int axis = static_cast<int>(rng_.index(4));
    for (int guard = 0; guard < 400 && c.v > 0 && (sx >= limit || sy >= limit); ++guard) {
      const double ax = (axis == 1) ? 0 : (axis == 3 ? -sx : sx);
      const double ay = (axis == 0) ? 0 : sy;
      Placed best = c.p;
      double bv = c.v;
      for (int sgn : {1, -1}) {
        const cInt x = std::clamp(c.p.x + static_cast<cInt>(std::llround(sgn * ax)), x0, x1);
        const cInt y = std::clamp(c.p.y + static_cast<cInt>(std::llround(sgn * ay)), y0, y1);
        if (x == c.p.x && y == c.p.y) continue;
        const double v = eval(i, c.p.shape, x, y, bv);
        if (v < bv) {
          bv = v;
          best = {c.p.shape, x, y};
        }
      }
      const bool better = bv < c.v;
      if (better) c = {best, bv};
      const double m = better ? 1.1 : 0.5;
      if (axis == 0) sx *= m;
      else if (axis == 1) sy *= m;
      else {
        sx *= std::sqrt(m);
        sy *= std::sqrt(m);
      }
      if (!better) axis = static_cast<int>(rng_.index(4));
    }
  }

  void move(std::size_t i) {
    const Placed c = cur[i];
    const std::vector<std::uint32_t>& allowed = e_.item_shapes[items_[i]];
    const double cur_cost = eval(i, c.shape, c.x, c.y, std::numeric_limits<double>::max());
    if (cur_cost == 0) return;
    const Shape& sc = e_.shapes[c.shape];
    const double min_dim = static_cast<double>(std::min(sc.imaxx - sc.iminx, sc.imaxy - sc.iminy));
    const double dup = 0.05 * min_dim;
    ntop_ = 0;
    report(c, cur_cost, dup);
    cInt x0, x1, y0, y1;
    // Around the part: its box centre anywhere within its current box.
    const double ccx = static_cast<double>(c.x) + 0.5 * static_cast<double>(sc.iminx + sc.imaxx);
    const double ccy = static_cast<double>(c.y) + 0.5 * static_cast<double>(sc.iminy + sc.imaxy);
    const double hw = 0.5 * static_cast<double>(sc.imaxx - sc.iminx), hh = 0.5 * static_cast<double>(sc.imaxy - sc.iminy);
    for (int s = 0; s < p_.focused_samples; ++s) {
      const std::uint32_t k = (allowed.size() > 1 && rng_.unit() < 0.25) ? allowed[rng_.index(allowed.size())] : c.shape;
      if (!e_.ifr(k, length, x0, x1, y0, y1)) continue;
      const Shape& sk = e_.shapes[k];
      const double cx = ccx + (rng_.unit() * 2 - 1) * hw, cy = ccy + (rng_.unit() * 2 - 1) * hh;
      const cInt x = std::clamp(static_cast<cInt>(std::llround(cx - 0.5 * static_cast<double>(sk.iminx + sk.imaxx))), x0, x1);
      const cInt y = std::clamp(static_cast<cInt>(std::llround(cy - 0.5 * static_cast<double>(sk.iminy + sk.imaxy))), y0, y1);
      const double v = eval(i, k, x, y, upper_bound());
      report({k, x, y}, v, dup);
      if (v == 0) break;
    }
    for (int s = 0; s < p_.global_samples && top_[0].v > 0; ++s) {
      const std::uint32_t k = allowed[rng_.index(allowed.size())];
      if (!e_.ifr(k, length, x0, x1, y0, y1)) continue;
      const cInt x = rng_.range(x0, x1), y = rng_.range(y0, y1);
      const double v = eval(i, k, x, y, upper_bound());
      report({k, x, y}, v, dup);
    }
    // Refine the best few, then the best of them more finely.
    Cand best = top_[0];
    if (best.v > 0) {
      const int n = ntop_;
      Cand starts[kMaxTop];
      for (int t = 0; t < n; ++t) starts[t] = top_[t];
      for (int t = 0; t < n && best.v > 0; ++t) {
        Cand d = starts[t];
        descend(i, d, 0.25 * min_dim, 0.02 * min_dim);
        if (d.v < best.v) best = d;
      }
      if (best.v > 0) descend(i, best, 0.01 * min_dim, 0.001 * min_dim);
    }
    if (best.v < cur_cost && !(best.p == c)) {
      cur[i] = best.p;
      grid_erase(i);
      box_[i] = box_of(best.p.shape, best.p.x, best.p.y);
      grid_insert(i);
      update_row(i);
    }
  }
};

}  // namespace

SearchOutcome strip_search(const Engine& e, const std::vector<std::uint32_t>& items,
                           const std::vector<Placed>& fixed, const std::vector<Placed>& initial,
                           cInt max_length, std::uint64_t seed, const SearchLimits& limits) {
  SearchOutcome out;
  out.best = initial;
  std::vector<Placed> with_fixed = fixed;
  auto length_of = [&](const std::vector<Placed>& s) {
    with_fixed.resize(fixed.size());
    with_fixed.insert(with_fixed.end(), s.begin(), s.end());
    return used_length(e, with_fixed);
  };
  out.length = length_of(initial);
  if (items.empty()) return out;
  // Lower bounds: the longest part, the area.
  cInt lower = 0;
  double area = 0;
  for (std::uint32_t it : items) {
    cInt m = std::numeric_limits<cInt>::max();
    for (std::uint32_t k : e.item_shapes[it]) m = std::min(m, e.shapes[k].maxx - e.shapes[k].minx);
    lower = std::max(lower, m + 2 * e.margin);
    area += e.shapes[e.item_shapes[it][0]].area_mm2 * e.scale * e.scale;
  }
  lower = std::max(lower, static_cast<cInt>(area / static_cast<double>(e.width - 2 * e.margin)));
  // Fixed parts (locked) bound the length from below too.
  for (const Placed& q : fixed)
    if (e.shapes[q.shape].item != kNoItem) lower = std::max(lower, q.x + e.shapes[q.shape].maxx + e.margin);

  // Two phases (after Gardeyn & Wauters 2025). Exploration, 80 % of the budget: shrink
  // the strip from the last feasible layout; when the overlap cannot be separated, stay
  // at that length and go on from one of the least overlapping layouts found there
  // (drawn with a bias toward the best), disrupted by swapping two large parts. While
  // shrinks keep succeeding the step grows (×1.5, at most 4 %), after a failure it
  // restarts small. Compression, the rest: shrink the best layout by a ratio that
  // decays with time from 0.05 % to 0.001 %, back to the best after each failure.
  const auto t_start = Clock::now();
  // With an attempt budget the phases split the attempts (so the result depends only on
  // the seed), otherwise the time.
  const bool timed = !limits.max_attempts && limits.deadline != Clock::time_point::max();
  const auto explore_end = timed ? t_start + (limits.deadline - t_start) * 4 / 5 : Clock::time_point::max();
  const std::size_t explore_attempts = limits.max_attempts ? std::max<std::size_t>(1, limits.max_attempts * 4 / 5) : 0;
  auto stopped = [&] {
    if (limits.max_attempts && out.attempts >= limits.max_attempts) return true;
    if (limits.stop && limits.stop->load()) return true;
    return Clock::now() >= limits.deadline;
  };
  auto count_attempt = [&] {
    ++out.attempts;
    if (limits.attempts_counter) limits.attempts_counter->fetch_add(1, std::memory_order_relaxed);
  };

  SeparatorParams params;
  Separator sep(e, items, fixed, seed, params);
  Rng pick(seed ^ 0x5DEECE66DULL);
  auto next_target = [&](cInt len, double ratio) {
    return std::max(lower, len - std::max<cInt>(1, static_cast<cInt>(static_cast<double>(len) * ratio)));
  };
  // Loads the best layout into the separator and cuts the strip by `ratio`.
  auto shrink_best = [&](double ratio) {
    sep.load(out.best, std::min(out.length, max_length));
    sep.shrink(next_target(out.length, ratio));
  };
  // Separates the current state; a success becomes the best layout.
  auto attempt = [&] {
    const bool ok = sep.separate(limits);
    count_attempt();
    if (ok) {
      out.best = sep.cur;
      out.length = length_of(out.best);
      ++out.improvements;
    }
    return ok;
  };

  // ---- exploration
  struct Infeasible {
    std::vector<Placed> layout;
    double overlap;
  };
  std::vector<Infeasible> pool;
  double step = 0.01;
  const double step_min = 0.001, step_max = 0.04;
  if (out.length > lower) {
    shrink_best(step);
    while (!stopped() && Clock::now() < explore_end && (!explore_attempts || out.attempts < explore_attempts)) {
      if (attempt()) {
        pool.clear();
        if (out.length <= lower) break;
        step = std::min(step_max, step * 1.5);
        shrink_best(step);
        continue;
      }
      if (stopped()) break;
      step = step_min;
      Infeasible inf{sep.cur, sep.last_overlap};
      auto at = std::upper_bound(pool.begin(), pool.end(), inf.overlap,
                                 [](double v, const Infeasible& x) { return v < x.overlap; });
      pool.insert(at, std::move(inf));
      if (pool.size() > 64) pool.pop_back();
      // |N(0, 0.25)| mapped onto the pool, best first.
      const double u1 = std::max(pick.unit(), 1e-12), u2 = pick.unit();
      const double z = std::abs(std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2)) * 0.25;
      const std::size_t idx = std::min(pool.size() - 1, static_cast<std::size_t>(std::min(z, 0.999) * static_cast<double>(pool.size())));
      const cInt len = sep.length;
      sep.load(pool[idx].layout, len);
      sep.swap_two();
    }
  }

  // ---- compression
  params.max_strikes = 5;
  params.max_no_improve = 100;
  sep.set_params(params);
  const auto comp_start = Clock::now();
  while (!stopped() && out.length > lower) {
    double frac = 0;
    if (timed) {
      const double total = std::chrono::duration<double>(limits.deadline - comp_start).count();
      frac = total > 0 ? std::chrono::duration<double>(Clock::now() - comp_start).count() / total : 1;
    } else if (limits.max_attempts > explore_attempts) {
      frac = static_cast<double>(out.attempts - std::min(out.attempts, explore_attempts)) /
             static_cast<double>(limits.max_attempts - explore_attempts);
    }
    frac = std::clamp(frac, 0.0, 1.0);
    shrink_best(0.0005 * (1 - frac) + 0.00001 * frac);
    attempt();
  }
  return out;
}

}  // namespace coverit::nest::detail
