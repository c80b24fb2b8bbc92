// Etched grooves: local refinement, level-set cuts at the walls, inward push, checks,
// and measurement by cross-sections.
#include "core/print/groove.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "core/common/error.hpp"
#include "core/print/detail/normals.hpp"
#include "core/print/detail/ray_cast.hpp"
#include "core/print/detail/surface_distance.hpp"

namespace coverit {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint64_t edge_key(VertexIndex a, VertexIndex b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

std::string fmt(double v, int digits = 3) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s.precision(digits);
  s << std::fixed << v;
  return s.str();
}

double point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = squared_norm(ab);
  const double s = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return norm(p - (a + ab * s));
}

/// Distance to the seams' segments, exact within `radius` (farther: +inf or a value
/// > radius). A uniform grid; each segment is listed in every cell within radius of it.
class SeamIndex {
public:
  SeamIndex(const std::vector<Polyline3>& seams, double radius) : radius_(radius), cell_(std::max(radius * 0.5, 0.25)) {
    for (std::size_t l = 0; l < seams.size(); ++l) {
      const auto& pts = seams[l].points;
      const std::size_t n = pts.size();
      const auto line = static_cast<std::uint32_t>(l);
      double arc = 0;
      if (n == 1) segs_.push_back({pts[0], pts[0], line, 0});
      for (std::size_t i = 0; i + 1 < n; ++i) {
        segs_.push_back({pts[i], pts[i + 1], line, arc});
        arc += norm(pts[i + 1] - pts[i]);
      }
      if (seams[l].closed && n > 2) {
        segs_.push_back({pts[n - 1], pts[0], line, arc});
        arc += norm(pts[0] - pts[n - 1]);
      }
      length_.push_back(seams[l].closed && n > 2 ? arc : -1.0);  // closed: its length (arc wraps)
    }
    for (std::uint32_t s = 0; s < segs_.size(); ++s) {
      int lo[3], hi[3];
      for (int k = 0; k < 3; ++k) {
        lo[k] = coord(std::min(segs_[s].a[k], segs_[s].b[k]) - radius_);
        hi[k] = coord(std::max(segs_[s].a[k], segs_[s].b[k]) + radius_);
      }
      for (int x = lo[0]; x <= hi[0]; ++x)
        for (int y = lo[1]; y <= hi[1]; ++y)
          for (int z = lo[2]; z <= hi[2]; ++z) cells_[key(x, y, z)].push_back(s);
    }
  }
  bool empty() const { return segs_.empty(); }
  /// Nearest point on the seams within the radius; false when there is none.
  bool closest(const Vec3& p, Vec3& out) const {
    const auto it = cells_.find(key(coord(p.x), coord(p.y), coord(p.z)));
    if (it == cells_.end()) return false;
    double best = kInf;
    for (std::uint32_t s : it->second) {
      const Vec3 ab = segs_[s].b - segs_[s].a;
      const double l2 = squared_norm(ab);
      const double t = l2 > 0 ? std::clamp(dot(p - segs_[s].a, ab) / l2, 0.0, 1.0) : 0.0;
      const Vec3 q = segs_[s].a + ab * t;
      const double d = squared_norm(p - q);
      if (d < best) {
        best = d;
        out = q;
      }
    }
    return best < kInf;
  }
  /// Nearest seam distance.
  double distance(const Vec3& p) const {
    const auto it = cells_.find(key(coord(p.x), coord(p.y), coord(p.z)));
    if (it == cells_.end()) return kInf;
    double best = kInf;
    for (std::uint32_t s : it->second) best = std::min(best, point_segment_distance(p, segs_[s].a, segs_[s].b));
    return best;
  }

  /// Nearest distance to another seam or to a stretch of seam `line` farther than
  /// `min_arc` along it from arc length `arc` (where a seam doubles back), mm.
  double distance_elsewhere(const Vec3& p, std::uint32_t line, double arc, double min_arc) const {
    const auto it = cells_.find(key(coord(p.x), coord(p.y), coord(p.z)));
    if (it == cells_.end()) return kInf;
    double best = kInf;
    for (std::uint32_t s : it->second) {
      const Seg& g = segs_[s];
      if (g.line == line) {
        // Arc distance from `arc` to the segment's span [a0, a0 + |ab|].
        const double a0 = g.arc0, a1 = g.arc0 + norm(g.b - g.a);
        double gap = arc < a0 ? a0 - arc : (arc > a1 ? arc - a1 : 0.0);
        if (const double L = length_[line]; L > 0) gap = std::min(gap, std::max(0.0, L - (std::max(arc, a1) - std::min(arc, a0))));
        if (gap <= min_arc) continue;
      }
      best = std::min(best, point_segment_distance(p, g.a, g.b));
    }
    return best;
  }

private:
  struct Seg {
    Vec3 a, b;
    std::uint32_t line;
    double arc0;  ///< arc length along its polyline at a, mm
  };
  int coord(double v) const { return static_cast<int>(std::floor(v / cell_)); }
  static std::uint64_t key(int x, int y, int z) {
    auto u = [](int v) { return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v + (1 << 20)) & 0x1fffffu); };
    return (u(x) << 42) | (u(y) << 21) | u(z);
  }
  double radius_, cell_;
  std::vector<Seg> segs_;
  std::vector<double> length_;  ///< per polyline: its length when closed, −1 when open
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

/// Longest-edge bisection of the faces near the seams until no edge within `radius` of
/// them is longer than max_edge. New vertices lie on the edges: the shape is unchanged.
void refine_near_seams(Mesh& m, const SeamIndex& idx, double max_edge, double radius, const ProgressFn& progress) {
  for (int round = 0; round < 64; ++round) {
    report_progress(progress, "grooves: refining", std::min(0.3, 0.01 * round));
    auto len2 = [&](VertexIndex a, VertexIndex b) { return squared_norm(m.vertices[a] - m.vertices[b]); };
    std::unordered_set<std::uint64_t> marked;
    for (const Triangle& t : m.faces)
      for (int i = 0; i < 3; ++i) {
        const VertexIndex a = t[i], b = t[(i + 1) % 3];
        if (a > b) continue;  // each interior edge once (its other face sees b → a)
        const double l = std::sqrt(len2(a, b));
        if (l <= max_edge) continue;
        if (idx.distance((m.vertices[a] + m.vertices[b]) * 0.5) <= radius + 0.5 * l) marked.insert(edge_key(a, b));
      }
    if (marked.empty()) return;
    // Closure: a face with a marked edge has its longest edge marked too.
    auto longest = [&](const Triangle& t) {
      int k = 0;
      double best = -1;
      std::uint64_t best_key = 0;
      for (int i = 0; i < 3; ++i) {
        const double l = len2(t[i], t[(i + 1) % 3]);
        const std::uint64_t key = edge_key(t[i], t[(i + 1) % 3]);
        if (l > best || (l == best && key < best_key)) best = l, k = i, best_key = key;
      }
      return k;
    };
    for (bool changed = true; changed;) {
      changed = false;
      for (const Triangle& t : m.faces) {
        bool any = false;
        for (int i = 0; i < 3 && !any; ++i) any = marked.count(edge_key(t[i], t[(i + 1) % 3])) > 0;
        if (!any) continue;
        const int k = longest(t);
        if (marked.insert(edge_key(t[k], t[(k + 1) % 3])).second) changed = true;
      }
    }
    std::unordered_map<std::uint64_t, VertexIndex> mid;
    mid.reserve(marked.size());
    auto midpoint = [&](VertexIndex a, VertexIndex b) {
      const auto [it, fresh] = mid.emplace(edge_key(a, b), 0);
      if (fresh) {
        it->second = static_cast<VertexIndex>(m.vertices.size());
        m.vertices.push_back((m.vertices[a] + m.vertices[b]) * 0.5);
      }
      return it->second;
    };
    std::vector<Triangle> faces;
    faces.reserve(m.faces.size() + 3 * marked.size());
    for (const Triangle& t : m.faces) {
      const int k = longest(t);
      const VertexIndex A = t[k], B = t[(k + 1) % 3], C = t[(k + 2) % 3];
      if (!marked.count(edge_key(A, B))) {
        faces.push_back(t);
        continue;
      }
      const VertexIndex M = midpoint(A, B);
      // (A, M, C) and (M, B, C), each split again where its outer edge is marked.
      if (marked.count(edge_key(C, A))) {
        const VertexIndex P = midpoint(C, A);
        faces.push_back({A, M, P});
        faces.push_back({P, M, C});
      } else {
        faces.push_back({A, M, C});
      }
      if (marked.count(edge_key(B, C))) {
        const VertexIndex N = midpoint(B, C);
        faces.push_back({M, B, N});
        faces.push_back({M, N, C});
      } else {
        faces.push_back({M, B, C});
      }
    }
    m.faces = std::move(faces);
  }
}

/// Cuts the mesh along the level set val = c: a vertex on every crossed edge, every
/// crossed face split into convex pieces. Crossings closer than snap·(edge length) to an
/// end move the level set onto that vertex instead (no slivers). `val` grows with the
/// new vertices (their value is c).
void cut_level(Mesh& m, std::vector<double>& val, double c, double snap) {
  // Snap first (only ever removes crossings).
  for (const Triangle& t : m.faces)
    for (int i = 0; i < 3; ++i) {
      const VertexIndex a = t[i], b = t[(i + 1) % 3];
      const double da = val[a] - c, db = val[b] - c;
      if (!(da * db < 0)) continue;
      const double s = da / (da - db);
      if (s < snap) val[a] = c;
      else if (s > 1 - snap) val[b] = c;
    }
  std::unordered_map<std::uint64_t, VertexIndex> cross;
  auto crossing = [&](VertexIndex a, VertexIndex b) {
    const auto [it, fresh] = cross.emplace(edge_key(a, b), 0);
    if (fresh) {
      const VertexIndex lo = std::min(a, b), hi = std::max(a, b);  // same point from both faces
      const double s = (val[lo] - c) / (val[lo] - val[hi]);
      it->second = static_cast<VertexIndex>(m.vertices.size());
      m.vertices.push_back(m.vertices[lo] + (m.vertices[hi] - m.vertices[lo]) * s);
      val.push_back(c);
    }
    return it->second;
  };
  std::vector<Triangle> faces;
  faces.reserve(m.faces.size() + m.faces.size() / 8);
  auto emit = [&](const std::vector<VertexIndex>& poly) {
    if (poly.size() < 3) return;
    bool all_on = true;
    for (VertexIndex v : poly) all_on = all_on && val[v] == c;
    if (all_on) return;  // the piece of a face lying on the level set (kept by the other side)
    if (poly.size() == 3) {
      faces.push_back({poly[0], poly[1], poly[2]});
    } else if (poly.size() == 4) {
      // The shorter diagonal.
      const double d02 = squared_norm(m.vertices[poly[0]] - m.vertices[poly[2]]);
      const double d13 = squared_norm(m.vertices[poly[1]] - m.vertices[poly[3]]);
      if (d02 <= d13) {
        faces.push_back({poly[0], poly[1], poly[2]});
        faces.push_back({poly[0], poly[2], poly[3]});
      } else {
        faces.push_back({poly[0], poly[1], poly[3]});
        faces.push_back({poly[1], poly[2], poly[3]});
      }
    } else {
      for (std::size_t i = 1; i + 1 < poly.size(); ++i) faces.push_back({poly[0], poly[i], poly[i + 1]});
    }
  };
  const std::size_t nf = m.faces.size();
  for (std::size_t f = 0; f < nf; ++f) {
    const Triangle t = m.faces[f];
    std::vector<VertexIndex> poly;
    bool crossed = false;
    for (int i = 0; i < 3; ++i) {
      const VertexIndex a = t[i], b = t[(i + 1) % 3];
      poly.push_back(a);
      if ((val[a] - c) * (val[b] - c) < 0) {
        poly.push_back(crossing(a, b));
        crossed = true;
      }
    }
    if (!crossed) {
      faces.push_back(t);
      continue;
    }
    std::vector<VertexIndex> below, above;
    for (VertexIndex v : poly) {
      if (val[v] <= c) below.push_back(v);
      if (val[v] >= c) above.push_back(v);
    }
    emit(below);
    emit(above);
  }
  m.faces = std::move(faces);
}

void check_options(const EtchOptions& o) {
  if (!(o.width_mm > 0) || !std::isfinite(o.width_mm))
    throw UserError("EtchOptions.width_mm", 0, "the groove width must be a positive number of millimetres (got " + fmt(o.width_mm) + ")");
  if (!(o.depth_mm > 0) || !std::isfinite(o.depth_mm))
    throw UserError("EtchOptions.depth_mm", 0, "the groove depth must be a positive number of millimetres (got " + fmt(o.depth_mm) + ")");
  if (!(o.wall_run_mm >= 0) || !(o.wall_run_mm < o.width_mm))
    throw UserError("EtchOptions.wall_run_mm", 0, "must be ≥ 0 and less than the groove width");
  if (!(o.max_edge_mm >= 0) || !std::isfinite(o.max_edge_mm))
    throw UserError("EtchOptions.max_edge_mm", 0, "must be 0 (automatic) or a positive number of millimetres");
  if (o.max_repair_passes < 1) throw UserError("EtchOptions.max_repair_passes", 0, "must be at least 1");
  if (!(o.normal_radius_mm >= 0) || !std::isfinite(o.normal_radius_mm))
    throw UserError("EtchOptions.normal_radius_mm", 0, "must be 0 (automatic) or a positive number of millimetres");
  if (!(o.measure.spacing_mm > 0)) throw UserError("EtchOptions.measure.spacing_mm", 0, "must be > 0 mm");
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - double(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

/// Point at arc length s along a chain (wrapping when closed, clamped when open).
Vec3 point_at(const Polyline3& pl, const std::vector<double>& cum, double s) {
  const double L = cum.back();
  if (pl.closed) {
    s = std::fmod(s, L);
    if (s < 0) s += L;
  } else {
    s = std::clamp(s, 0.0, L);
  }
  const std::size_t n = pl.points.size();
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin());
  if (i == 0) return pl.points.front();
  if (i >= cum.size()) return pl.closed ? pl.points.front() : pl.points.back();
  const double seg = cum[i] - cum[i - 1];
  const double a = seg > 0 ? (s - cum[i - 1]) / seg : 0;
  return pl.points[(i - 1) % n] * (1 - a) + pl.points[i % n] * a;
}

}  // namespace

GrooveMeasure measure_grooves(const Mesh& etched, const Mesh& print, const std::vector<Polyline3>& seams, double w,
                              double depth, const GrooveMeasureOptions& o) {
  GrooveMeasure g;
  if (etched.faces.empty() || print.faces.empty() || seams.empty()) return g;
  const detail::RayCaster rays(etched);
  const detail::SurfaceDistance surface(print);
  const std::vector<Vec3> normals = detail::angle_weighted_normals(print);
  const double clear = o.clearance_widths * w;
  const SeamIndex idx(seams, clear + 0.5);
  std::vector<double> widths, depths;
  std::size_t good = 0;
  detail::SurfaceDistance::Hint hint;
  const double cos_turn = std::cos(o.max_turn_deg * std::numbers::pi / 180);
  for (std::size_t l = 0; l < seams.size(); ++l) {
    const Polyline3& pl = seams[l];
    if (pl.points.size() < 2) continue;
    std::vector<double> cum{0};
    for (std::size_t i = 1; i < pl.points.size(); ++i) cum.push_back(cum.back() + norm(pl.points[i] - pl.points[i - 1]));
    if (pl.closed) cum.push_back(cum.back() + norm(pl.points.front() - pl.points.back()));
    const double L = cum.back();
    for (double s = 0.5 * o.spacing_mm; s < L; s += o.spacing_mm) {
      if (!pl.closed && (s < clear || L - s < clear)) continue;
      const Vec3 p = point_at(pl, cum, s);
      const Vec3 a = point_at(pl, cum, s - 1.5 * w), b = point_at(pl, cum, s + 1.5 * w);
      const Vec3 u = normalized(p - a), v = normalized(b - p);
      if (squared_norm(u) == 0 || squared_norm(v) == 0 || dot(u, v) < cos_turn) continue;
      if (idx.distance_elsewhere(p, static_cast<std::uint32_t>(l), s, 1.5 * clear) < clear) continue;
      ++g.sections;
      // The print's normal at the seam point (interpolated vertex normals).
      const auto hit = surface.closest(p, &hint);
      const Triangle& t = print.faces[hit.face];
      const Vec3 A = print.vertices[t[0]], B = print.vertices[t[1]], C = print.vertices[t[2]];
      const Vec3 nf = cross(B - A, C - A);
      const double area = squared_norm(nf);
      if (area <= 0) continue;
      const double ba = dot(cross(C - B, hit.point - B), nf) / area, bb = dot(cross(A - C, hit.point - C), nf) / area;
      const Vec3 n = normalized(normals[t[0]] * ba + normals[t[1]] * bb + normals[t[2]] * (1 - ba - bb));
      if (squared_norm(n) == 0) continue;
      const Vec3 tangent = normalized((b - a) - n * dot(b - a, n));
      const Vec3 side = normalized(cross(n, tangent));
      if (squared_norm(side) == 0) continue;
      // Depth: down the normal from just above the surface.
      const double above = 0.5 * depth + 0.05;
      const auto down = rays.first_hit(hit.point + n * above, n * -1.0, above + 3 * depth + 1);
      if (!down) continue;
      const double d = *down - above;
      // Width: both walls at half that depth.
      const Vec3 c = hit.point - n * (0.5 * d);
      // The width of a channel is its narrowest chord through the point: the seam's mean
      // direction over ±1.5 widths is not the groove's local one near a zigzag corner,
      // and a chord at θ to the perpendicular reads w / cos θ. So chords within ±30° of
      // the perpendicular (5° apart) are cast and the shortest is taken.
      double width = kInf;
      for (int k = -6; k <= 6; ++k) {
        const double th = k * (5.0 * std::numbers::pi / 180);
        const Vec3 dir = side * std::cos(th) + tangent * std::sin(th);
        const auto wa = rays.first_hit(c, dir, 3 * w), wb = rays.first_hit(c, dir * -1.0, 3 * w);
        if (wa && wb) width = std::min(width, *wa + *wb);
      }
      if (!(width < kInf)) continue;
      widths.push_back(width);
      depths.push_back(d);
      if (std::abs(width - w) <= 0.1 * w && std::abs(d - depth) <= 0.1 * depth) ++good;
      g.width_low += width < 0.9 * w;
      g.width_high += width > 1.1 * w;
      g.depth_low += d < 0.9 * depth;
      g.depth_high += d > 1.1 * depth;
    }
  }
  g.measured = widths.size();
  if (g.measured == 0) return g;
  g.width_median_mm = percentile(widths, 0.5);
  g.width_p05_mm = percentile(widths, 0.05);
  g.width_p95_mm = percentile(widths, 0.95);
  g.depth_median_mm = percentile(depths, 0.5);
  g.depth_p05_mm = percentile(depths, 0.05);
  g.depth_p95_mm = percentile(depths, 0.95);
  g.within_10pct = double(good) / double(g.measured);
  return g;
}

EtchResult etch_grooves(const Mesh& print, const std::vector<Polyline3>& seams, const EtchOptions& o) {
  check_options(o);
  const auto t0 = std::chrono::steady_clock::now();
  EtchResult r;
  r.width_mm = o.width_mm;
  r.depth_mm = o.depth_mm;
  r.mesh = print;
  for (const Polyline3& s : seams) r.seam_length_mm += polyline_length(s);
  ValidateOptions vo;
  vo.self_intersections = o.check_self_intersections;
  if (print.faces.empty()) throw UserError("print", 0, "the print mesh has no faces to etch");
  if (seams.empty() || r.seam_length_mm == 0) {
    r.diagnostics.push_back("no seams: nothing to etch (one chart)");
    r.report = validate(r.mesh, vo);
    r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  {
    ValidateOptions quick;
    quick.self_intersections = false;
    const MeshReport in = validate(print, quick);
    if (!in.closed || !in.manifold || !in.consistently_oriented)
      throw UserError("print", 0,
                      "grooves need a closed, manifold, consistently oriented print (this one has " +
                          std::to_string(in.boundary_edges) + " boundary edges, " + std::to_string(in.non_manifold_edges) +
                          " non-manifold edges, " + std::to_string(in.orientation_conflicts) + " orientation conflicts)");
  }

  auto ts = std::chrono::steady_clock::now();
  auto stage = [&](const char* name) {
    const auto now = std::chrono::steady_clock::now();
    r.stage_ms.emplace_back(name, std::chrono::duration<double, std::milli>(now - ts).count());
    ts = now;
  };
  const double w = o.width_mm, D = o.depth_mm;
  const double run = o.wall_run_mm > 0 ? o.wall_run_mm : 0.25 * w;
  const double r_top = 0.5 * (w + run), r_bot = 0.5 * (w - run);
  const double max_edge = o.max_edge_mm > 0 ? o.max_edge_mm : 0.5 * w;
  double longest = 0;
  for (const Triangle& t : print.faces)
    for (int i = 0; i < 3; ++i) longest = std::max(longest, norm(print.vertices[t[i]] - print.vertices[t[(i + 1) % 3]]));
  const double refine_radius = r_top + max_edge;
  double median_edge = 0;
  {
    std::vector<double> lens;
    for (std::size_t f = 0; f < print.faces.size(); f += 7)
      lens.push_back(norm(print.vertices[print.faces[f][0]] - print.vertices[print.faces[f][1]]));
    std::nth_element(lens.begin(), lens.begin() + static_cast<std::ptrdiff_t>(lens.size() / 2), lens.end());
    median_edge = lens[lens.size() / 2];
  }
  const double rho = o.normal_radius_mm > 0 ? o.normal_radius_mm : std::max(1.5 * median_edge, 2 * max_edge);
  const double check_radius = r_top + D + max_edge + 0.5;
  const SeamIndex idx(seams, std::max({refine_radius + 0.5 * longest, check_radius, r_top + rho}) + 0.1);

  // 1. Refine near the seams (the surface is unchanged).
  Mesh& m = r.mesh;
  if (o.naive) {
    const std::vector<Vec3> n = detail::angle_weighted_normals(m);
    for (std::size_t v = 0; v < m.vertices.size(); ++v)
      if (idx.distance(m.vertices[v]) < 0.5 * w) {
        m.vertices[v] -= n[v] * D;
        ++r.groove_vertices;
      }
    stage("push");
    r.report = validate(m, vo);
    stage("validate");
    r.measured = measure_grooves(m, print, seams, w, D, o.measure);
    stage("measure");
    r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  refine_near_seams(m, idx, max_edge, refine_radius, o.progress);
  r.refined_faces = m.faces.size();
  stage("refine");

  // 2. Cut along both wall lines.
  report_progress(o.progress, "grooves: cutting", 0.35);
  std::vector<double> dist(m.vertices.size());
  // Far vertices get a large finite value (no inf in the interpolation).
  const double far = 1e6;
  for (std::size_t v = 0; v < m.vertices.size(); ++v) dist[v] = std::min(idx.distance(m.vertices[v]), far);
  cut_level(m, dist, r_top, 0.03);
  cut_level(m, dist, r_bot, 0.03);

  // 3. Push inward: depth D inside r_bot, a ramp to 0 at r_top (the walls).
  const std::vector<Vec3> base = m.vertices;
  std::vector<Vec3> normal = detail::angle_weighted_normals(m);
  std::vector<std::vector<std::uint32_t>> faces_of(m.vertices.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    for (VertexIndex v : m.faces[f]) faces_of[v].push_back(static_cast<std::uint32_t>(f));
  // A smooth push direction: the print's face normals averaged over a ball of radius
  // normal_radius (weighted by area and a smooth kernel, faces turned away from the
  // vertex's own normal ignored). Vertex normals of a faceted print jump by several
  // degrees between neighbours; pushed 0.6 mm apart, that folds 0.2 mm triangles.
  stage("cut");
  {
    const double cell = rho;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
    auto key = [&](const Vec3& p) {
      auto u = [&](double v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / cell)) + (1 << 20)) & 0x1fffffu; };
      return (u(p.x) << 42) | (u(p.y) << 21) | u(p.z);
    };
    std::vector<Vec3> centre(print.faces.size()), area(print.faces.size());
    for (std::size_t f = 0; f < print.faces.size(); ++f) {
      const Triangle& t = print.faces[f];
      centre[f] = (print.vertices[t[0]] + print.vertices[t[1]] + print.vertices[t[2]]) / 3.0;
      area[f] = face_area_vector(print, f) * 0.5;
    }
    for (std::size_t f = 0; f < print.faces.size(); ++f)
      if (idx.distance(centre[f]) <= r_top + rho) grid[key(centre[f])].push_back(static_cast<std::uint32_t>(f));
    // The ball average at x, faces turned away from `ref` ignored; false if none.
    auto smooth_normal = [&](const Vec3& x, const Vec3& ref, Vec3& out) {
      Vec3 sum{};
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = grid.find(key(x + Vec3{dx * cell, dy * cell, dz * cell}));
            if (it == grid.end()) continue;
            for (std::uint32_t f : it->second) {
              const double d2 = squared_norm(centre[f] - x) / (rho * rho);
              if (d2 >= 1 || dot(area[f], ref) <= 0) continue;
              sum += area[f] * ((1 - d2) * (1 - d2));
            }
          }
      if (squared_norm(sum) <= 0) return false;
      out = normalized(sum);
      return true;
    };
    std::vector<Vec3> own(m.vertices.size());
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      if (dist[v] >= r_top) continue;  // not pushed
      Vec3 n;
      if (smooth_normal(base[v], normal[v], n)) normal[v] = n;
    }
    if (o.push_along_seam_normal) {
      // Halfway to the same field at the nearest seam point: the walls of a cross-section
      // converge half as much as along the vertices' own normals (about 3 % narrower at
      // 10 mm radius), and the floor folds less often than with the seam's normal alone
      // (measured: bench/print.cpp, docs/print.md).
      own = normal;
      for (std::size_t v = 0; v < m.vertices.size(); ++v) {
        if (dist[v] >= r_top) continue;
        Vec3 q, n;
        if (idx.closest(base[v], q) && smooth_normal(q, own[v], n) && dot(n, own[v]) > 0.5) normal[v] = normalized(n + own[v]);
      }
    }
  }
  stage("normals");
  std::vector<double> push(m.vertices.size(), 0.0);
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    if (dist[v] >= r_top) continue;
    push[v] = dist[v] <= r_bot ? D : D * (r_top - dist[v]) / (r_top - r_bot);
    ++r.groove_vertices;
  }
  std::vector<double> scale(m.vertices.size(), 1.0);
  auto apply = [&] {
    for (std::size_t v = 0; v < m.vertices.size(); ++v) m.vertices[v] = base[v] - normal[v] * (push[v] * scale[v]);
  };
  // Lowers the push (halves it, or removes it on the last pass) on the vertices within
  // soften_radius of the given faces' vertices; returns the vertices changed.
  const double soften_radius = std::max(D, 2 * max_edge);
  std::vector<char> changed(m.vertices.size(), 0);
  auto soften = [&](const std::vector<std::pair<std::size_t, std::size_t>>& pairs, bool last) {
    std::vector<VertexIndex> stack;
    std::unordered_map<VertexIndex, Vec3> seed_of;  // visited vertex → the seed it grew from
    for (const auto& [fa, fb] : pairs)
      for (std::size_t f : {fa, fb})
        for (VertexIndex v : m.faces[f])
          if (seed_of.emplace(v, base[v]).second) stack.push_back(v);
    while (!stack.empty()) {
      const VertexIndex v = stack.back();
      stack.pop_back();
      const Vec3 seed = seed_of[v];
      for (std::uint32_t f : faces_of[v])
        for (VertexIndex u : m.faces[f])
          if (!seed_of.count(u) && norm(base[u] - seed) <= soften_radius) {
            seed_of.emplace(u, seed);
            stack.push_back(u);
          }
    }
    std::fill(changed.begin(), changed.end(), 0);
    std::size_t n = 0;
    for (const auto& [v, seed] : seed_of)
      if (push[v] > 0 && scale[v] > 0) {
        scale[v] = last ? 0.0 : 0.5 * scale[v];
        changed[v] = 1;
        ++n;
      }
    return n;
  };
  apply();

  // 4. Check near the grooves (the rest is the print, already valid), repair, repeat;
  // after the first pass only around what changed (faces farther than the largest move
  // plus an edge from any changed vertex cannot meet a changed face).
  if (o.check_self_intersections) {
    std::vector<char> active(m.vertices.size(), 0);
    for (std::size_t v = 0; v < m.vertices.size(); ++v) active[v] = dist[v] <= check_radius;
    const double reach = D + 2 * longest + max_edge;
    for (int pass = 0; pass < o.max_repair_passes; ++pass) {
      report_progress(o.progress, "grooves: checking", 0.5 + 0.3 * pass / o.max_repair_passes);
      Mesh local;
      local.vertices = m.vertices;
      std::vector<std::size_t> local_to_face;
      for (std::size_t f = 0; f < m.faces.size(); ++f) {
        const Triangle& t = m.faces[f];
        if (active[t[0]] || active[t[1]] || active[t[2]]) {
          local.faces.push_back(t);
          local_to_face.push_back(f);
        }
      }
      auto pairs = self_intersecting_pairs(local);
      if (pairs.empty()) break;
      for (auto& [fa, fb] : pairs) fa = local_to_face[fa], fb = local_to_face[fb];
      const bool last = pass + 1 == o.max_repair_passes;
      const std::size_t n = soften(pairs, last);
      r.diagnostics.push_back("grooves: " + std::to_string(pairs.size()) + " self-intersecting face pairs; depth " +
                              (last ? "removed" : "halved") + " at " + std::to_string(n) + " vertices around them");
      apply();
      // Next pass: faces near the changed vertices.
      const double cell = reach;
      std::unordered_set<std::uint64_t> cells;
      auto key = [&](const Vec3& x, int dx, int dy, int dz) {
        auto u = [&](double v, int d) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / cell)) + d + (1 << 20)) & 0x1fffffu; };
        return (u(x.x, dx) << 42) | (u(x.y, dy) << 21) | u(x.z, dz);
      };
      for (std::size_t v = 0; v < m.vertices.size(); ++v)
        if (changed[v])
          for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dz = -1; dz <= 1; ++dz) cells.insert(key(base[v], dx, dy, dz));
      for (std::size_t v = 0; v < m.vertices.size(); ++v) active[v] = cells.count(key(base[v], 0, 0, 0)) > 0;
    }
  }
  stage("local check");
  report_progress(o.progress, "grooves: validating", 0.85);
  r.report = validate(m, vo);
  for (int extra = 0; extra < 2 && r.report.self_intersections.value_or(0) > 0; ++extra) {
    const auto pairs = self_intersecting_pairs(m);
    const std::size_t n = soften(pairs, true);
    r.diagnostics.push_back("grooves: " + std::to_string(pairs.size()) + " self-intersecting face pairs away from the seams; groove removed at " +
                            std::to_string(n) + " vertices");
    apply();
    r.report = validate(m, vo);
  }
  for (std::size_t v = 0; v < m.vertices.size(); ++v)
    if (push[v] > 0 && scale[v] < 1) ++r.reduced_vertices;
  if (r.reduced_vertices > 0)
    r.diagnostics.push_back("grooves: " + std::to_string(r.reduced_vertices) + " of " + std::to_string(r.groove_vertices) +
                            " groove vertices left shallower than " + fmt(D, 2) + " mm to avoid self-intersections");

  stage("validate");
  // 5. Measure.
  report_progress(o.progress, "grooves: measuring", 0.92);
  r.measured = measure_grooves(m, print, seams, w, D, o.measure);
  stage("measure");
  if (r.measured.measured > 0)
    r.diagnostics.push_back("grooves measured at " + std::to_string(r.measured.measured) + " cross-sections: width " +
                            fmt(r.measured.width_median_mm) + " mm (requested " + fmt(w) + "), depth " +
                            fmt(r.measured.depth_median_mm) + " mm (requested " + fmt(D) + "), " +
                            fmt(100 * r.measured.within_10pct, 1) + " % within 10 %");
  if (!r.ok())
    r.diagnostics.push_back("the etched print failed its check: closed " + std::string(r.report.closed ? "yes" : "no") +
                            ", manifold " + (r.report.manifold ? "yes" : "no") + ", self-intersections " +
                            std::to_string(r.report.self_intersections.value_or(0)));
  report_progress(o.progress, "grooves: done", 1.0);
  r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace coverit
