// Vertex-removal simplification with Delaunay refill (see simplify.hpp). No CGAL here:
// an array halfedge structure whose face slots are reused, so the main loop does not
// allocate.
#include "core/print/simplify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <queue>
#include <unordered_map>

#include "core/common/error.hpp"

namespace coverit {

namespace {

constexpr int kMaxRing = 32;  // vertices of larger degree are kept
constexpr std::int32_t kNone = -1;

struct Entry {
  double cost;
  VertexIndex v;
  std::uint32_t stamp;
  bool operator<(const Entry& o) const { return cost > o.cost; }  // min-heap
};

double orient2(const double* a, const double* b, const double* c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/// > 0 when d lies inside the circumcircle of the counter-clockwise triangle abc.
double incircle(const double* a, const double* b, const double* c, const double* d) {
  const double adx = a[0] - d[0], ady = a[1] - d[1];
  const double bdx = b[0] - d[0], bdy = b[1] - d[1];
  const double cdx = c[0] - d[0], cdy = c[1] - d[1];
  const double ad = adx * adx + ady * ady, bd = bdx * bdx + bdy * bdy, cd = cdx * cdx + cdy * cdy;
  return adx * (bdy * cd - bd * cdy) - ady * (bdx * cd - bd * cdx) + ad * (bdx * cdy - bdy * cdx);
}

/// Whether the closed segments ab and cd meet.
bool segments_meet(const double* a, const double* b, const double* c, const double* d) {
  const double d1 = orient2(a, b, c), d2 = orient2(a, b, d), d3 = orient2(c, d, a), d4 = orient2(c, d, b);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on = [](const double* p, const double* q, const double* r, double o) {
    return o == 0 && std::min(p[0], q[0]) <= r[0] && r[0] <= std::max(p[0], q[0]) && std::min(p[1], q[1]) <= r[1] &&
           r[1] <= std::max(p[1], q[1]);
  };
  return on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4);
}

double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Ericson, Real-Time Collision Detection, closest point on triangle (Voronoi regions).
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return norm(p - a);
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return norm(p - b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return norm(p - (a + ab * (d1 / (d1 - d3))));
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return norm(p - c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return norm(p - (a + ac * (d2 / (d2 - d6))));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return norm(p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))));
  const double denom = 1 / (va + vb + vc);
  return norm(p - (a + ab * (vb * denom) + ac * (vc * denom)));
}

class Simplifier {
public:
  Simplifier(const Mesh& m, const SimplifyOptions& o) : o_(o), pos_(m.vertices) {
    const std::size_t nf = m.faces.size(), nv = m.vertices.size();
    fv_.resize(nf * 3);
    opp_.assign(nf * 3, kNone);
    alive_.assign(nf, 1);
    err_.assign(nf, 0.0);
    head_.assign(nf, kNone);
    link_.assign(nv, kNone);
    out_.assign(nv, kNone);
    locked_.assign(nv, 0);
    stamp_.assign(nv, 0);
    mark_.assign(nv, 0);
    std::vector<std::uint32_t> degree(nv, 0);
    faces_ = nf;
    for (std::size_t f = 0; f < nf; ++f)
      for (int i = 0; i < 3; ++i) {
        fv_[3 * f + std::size_t(i)] = m.faces[f][std::size_t(i)];
        ++degree[m.faces[f][std::size_t(i)]];
      }
    // Pair halfedges; an edge used more than once per direction, or by more than two
    // faces, is non-manifold: its vertices are locked and it stays unpaired.
    std::unordered_map<std::uint64_t, std::int32_t> directed;
    directed.reserve(nf * 3);
    for (std::size_t h = 0; h < nf * 3; ++h) {
      const VertexIndex a = fv_[h], b = fv_[next(h)];
      if (a == b) {
        locked_[a] = 1;
        continue;
      }
      const auto [it, inserted] = directed.try_emplace((std::uint64_t(a) << 32) | b, std::int32_t(h));
      if (!inserted) {
        locked_[a] = locked_[b] = 1;
        it->second = kNone;
      }
    }
    for (const auto& [key, h] : directed) {
      if (h == kNone) continue;
      const VertexIndex a = VertexIndex(key >> 32), b = VertexIndex(key & 0xffffffffu);
      const auto it = directed.find((std::uint64_t(b) << 32) | a);
      if (it != directed.end() && it->second != kNone) opp_[std::size_t(h)] = it->second;
    }
    for (std::size_t h = 0; h < nf * 3; ++h) {
      const VertexIndex a = fv_[h];
      if (out_[a] == kNone) out_[a] = std::int32_t(h);
      if (opp_[h] == kNone) locked_[a] = locked_[fv_[next(h)]] = 1;  // boundary (or bad) edge
    }
    // A vertex whose faces form more than one fan is non-manifold: lock it.
    for (std::size_t v = 0; v < nv; ++v) {
      if (out_[v] == kNone || locked_[v]) continue;
      std::uint32_t n = 0;
      std::int32_t h = out_[v];
      do {
        ++n;
        h = opp_[prev(std::size_t(h))];
      } while (h != kNone && h != out_[v] && n <= degree[v]);
      if (h != out_[v] || n != degree[v]) locked_[v] = 1;
    }
    for (const auto& e : o.hard_edges)
      for (VertexIndex v : e)
        if (v < nv) locked_[v] = 1;
    cos_normal_ = std::cos(o.max_normal_deviation_deg * std::numbers::pi / 180.0);
  }

  void run(SimplifyResult& r) {
    const std::size_t nv = pos_.size();
    for (VertexIndex v = 0; v < nv; ++v) push(v);
    const std::size_t start_faces = faces_;
    const std::size_t target = o_.target_faces;
    const double span = start_faces > target ? double(start_faces - target) : 1.0;
    std::size_t steps = 0;
    while (!heap_.empty() && (target == 0 || faces_ > target)) {
      const Entry e = heap_.top();
      heap_.pop();
      if (e.stamp != stamp_[e.v] || out_[e.v] == kNone) continue;
      if (remove(e.v)) {
        ++r.removed_vertices;
        for (int i = 0; i < ring_n_; ++i) push(ring_[i]);
      } else {
        ++r.rejected_removals;
      }
      if ((++steps & 0x3ff) == 0) report_progress(o_.progress, "simplify", double(start_faces - faces_) / span * 0.9);
    }
    r.reached_target = target == 0 || faces_ <= target;
    for (std::size_t f = 0; f < alive_.size(); ++f)
      if (alive_[f]) r.estimated_error_mm = std::max(r.estimated_error_mm, err_[f]);
    // Compact.
    std::vector<VertexIndex> remap(nv, VertexIndex(-1));
    for (std::size_t f = 0; f < alive_.size(); ++f) {
      if (!alive_[f]) continue;
      Triangle t;
      for (int i = 0; i < 3; ++i) {
        const VertexIndex v = fv_[3 * f + std::size_t(i)];
        if (remap[v] == VertexIndex(-1)) {
          remap[v] = VertexIndex(r.mesh.vertices.size());
          r.mesh.vertices.push_back(pos_[v]);
        }
        t[std::size_t(i)] = remap[v];
      }
      r.mesh.faces.push_back(t);
    }
  }

private:
  static std::size_t next(std::size_t h) { return h - h % 3 + (h + 1) % 3; }
  static std::size_t prev(std::size_t h) { return h - h % 3 + (h + 2) % 3; }

  /// Collects the ring of an interior vertex (CCW), its faces and outer halfedges.
  bool collect_ring(VertexIndex v) {
    ring_n_ = 0;
    std::int32_t h = out_[v];
    if (h == kNone) return false;
    do {
      if (ring_n_ >= kMaxRing) return false;
      const std::size_t hu = std::size_t(h);
      ring_[ring_n_] = fv_[next(hu)];
      ring_face_[ring_n_] = std::int32_t(hu / 3);
      outer_[ring_n_] = opp_[next(hu)];
      ++ring_n_;
      h = opp_[prev(hu)];
    } while (h != kNone && h != out_[v]);
    return h == out_[v] && ring_n_ >= 3;
  }

  double cost(VertexIndex v) {
    double angles = 0, area = 0, err = 0;
    Vec3 n{}, centre{};
    for (int i = 0; i < ring_n_; ++i) {
      const Vec3 a = pos_[ring_[i]] - pos_[v], b = pos_[ring_[(i + 1) % ring_n_]] - pos_[v];
      const Vec3 c = cross(a, b);
      const double s = norm(c);
      n += c;
      centre += pos_[ring_[i]];
      area += 0.5 * s;
      angles += std::atan2(s, dot(a, b));
      err = std::max(err, err_[std::size_t(ring_face_[i])]);
    }
    // The height of v over its ring's plane, plus the error already carried by its
    // faces: what removing v would add to the distance from the input.
    const double height = std::abs(dot(pos_[v] - centre / double(ring_n_), normalized(n)));
    return area * (std::abs(2 * std::numbers::pi - angles) + o_.flat_weight) +
           o_.height_weight * (height + err) * std::sqrt(area);
  }

  void push(VertexIndex v) {
    ++stamp_[v];
    if (locked_[v] || out_[v] == kNone) return;
    if (!collect_ring(v)) return;
    heap_.push({cost(v), v, stamp_[v]});
  }

  /// Whether the edge a–b exists (rotating around a both ways).
  bool is_edge(VertexIndex a, VertexIndex b) const {
    const std::int32_t start = out_[a];
    std::int32_t h = start;
    do {
      if (fv_[next(std::size_t(h))] == b) return true;
      if (fv_[prev(std::size_t(h))] == b) return true;
      h = opp_[prev(std::size_t(h))];
    } while (h != kNone && h != start);
    if (h == start) return false;
    h = start;
    while (true) {
      const std::int32_t o = opp_[std::size_t(h)];
      if (o == kNone) return false;
      h = std::int32_t(next(std::size_t(o)));
      if (h == start) return false;
      if (fv_[next(std::size_t(h))] == b || fv_[prev(std::size_t(h))] == b) return true;
    }
  }

  /// Ear clipping of the projected ring into tri_ (indices into the ring), then Lawson
  /// flips to the constrained Delaunay triangulation. False when the polygon has no ear.
  bool triangulate() {
    const int k = ring_n_;
    int idx[kMaxRing];
    int n = k;
    for (int i = 0; i < k; ++i) idx[i] = i;
    ntri_ = 0;
    int guard = 0;
    while (n > 3) {
      bool clipped = false;
      for (int s = 0; s < n; ++s) {
        const int a = idx[(s + n - 1) % n], b = idx[s], c = idx[(s + 1) % n];
        if (orient2(q_[a], q_[b], q_[c]) <= area_eps_) continue;
        bool empty = true;
        for (int t = 0; t < n && empty; ++t) {
          const int p = idx[t];
          if (p == a || p == b || p == c) continue;
          if (orient2(q_[a], q_[b], q_[p]) >= 0 && orient2(q_[b], q_[c], q_[p]) >= 0 && orient2(q_[c], q_[a], q_[p]) >= 0)
            empty = false;
        }
        if (!empty) continue;
        tri_[ntri_++] = {a, b, c};
        for (int t = s; t + 1 < n; ++t) idx[t] = idx[t + 1];
        --n;
        clipped = true;
        break;
      }
      if (!clipped || ++guard > 4 * kMaxRing) return false;
    }
    if (orient2(q_[idx[0]], q_[idx[1]], q_[idx[2]]) <= area_eps_) return false;
    tri_[ntri_++] = {idx[0], idx[1], idx[2]};
    // Lawson flips on interior edges (an edge is interior when two triangles share it).
    for (int iter = 0; iter < 4 * kMaxRing; ++iter) {
      bool flipped = false;
      for (int x = 0; x < ntri_ && !flipped; ++x)
        for (int ex = 0; ex < 3 && !flipped; ++ex) {
          const int a = tri_[x][ex], b = tri_[x][(ex + 1) % 3], c = tri_[x][(ex + 2) % 3];
          if ((b - a + k) % k == 1 || (a - b + k) % k == 1) continue;  // polygon edge
          for (int y = 0; y < ntri_; ++y) {
            if (y == x) continue;
            int ey = -1;
            for (int j = 0; j < 3; ++j)
              if (tri_[y][j] == b && tri_[y][(j + 1) % 3] == a) ey = j;
            if (ey < 0) continue;
            const int d = tri_[y][(ey + 2) % 3];
            if (incircle(q_[a], q_[b], q_[c], q_[d]) > 0 && orient2(q_[c], q_[a], q_[d]) > area_eps_ &&
                orient2(q_[d], q_[b], q_[c]) > area_eps_) {
              tri_[x] = {c, a, d};
              tri_[y] = {d, b, c};
              flipped = true;
            }
            break;
          }
        }
      if (!flipped) break;
    }
    return true;
  }

  bool remove(VertexIndex v) {
    if (!collect_ring(v)) return false;
    const int k = ring_n_;
    // Distinct ring vertices.
    ++mark_stamp_;
    for (int i = 0; i < k; ++i) {
      if (mark_[ring_[i]] == mark_stamp_) return false;
      mark_[ring_[i]] = mark_stamp_;
    }
    if (k == 3) {
      // The hole is one triangle: it must not exist already (a tetrahedron).
      if (outer_[0] != kNone && outer_[1] != kNone && outer_[2] != kNone && outer_[0] / 3 == outer_[1] / 3 &&
          outer_[1] / 3 == outer_[2] / 3)
        return false;
    }
    // Projection plane: the area-weighted normal of the fan.
    Vec3 n{};
    double total = 0;
    Vec3 centre{};
    for (int i = 0; i < k; ++i) {
      const Vec3 c = cross(pos_[ring_[i]] - pos_[v], pos_[ring_[(i + 1) % k]] - pos_[v]);
      n += c;
      total += norm(c);
      centre += pos_[ring_[i]];
    }
    const double nn = norm(n);
    if (!(nn > 0.5 * total) || !(nn > 0)) return false;  // a folded fan has no projection plane
    n = n / nn;
    centre = centre / double(k);
    const Vec3 e1 = normalized(std::abs(n.x) < 0.9 ? cross(n, Vec3{1, 0, 0}) : cross(n, Vec3{0, 1, 0}));
    const Vec3 e2 = cross(n, e1);
    double scale = 0;
    for (int i = 0; i < k; ++i) {
      const Vec3 d = pos_[ring_[i]] - centre;
      q_[i][0] = dot(d, e1);
      q_[i][1] = dot(d, e2);
      scale = std::max(scale, q_[i][0] * q_[i][0] + q_[i][1] * q_[i][1]);
    }
    area_eps_ = 1e-12 * scale;
    // Simple and counter-clockwise.
    double area2 = 0;
    for (int i = 0; i < k; ++i) area2 += q_[i][0] * q_[(i + 1) % k][1] - q_[(i + 1) % k][0] * q_[i][1];
    if (area2 <= area_eps_) return false;
    for (int i = 0; i < k; ++i)
      for (int j = i + 2; j < k; ++j) {
        if (i == 0 && j == k - 1) continue;
        if (segments_meet(q_[i], q_[(i + 1) % k], q_[j], q_[(j + 1) % k])) return false;
      }
    if (!triangulate()) return false;

    // 3D checks on the new triangles.
    for (int t = 0; t < ntri_; ++t) {
      const Vec3 a = pos_[ring_[tri_[t][0]]], b = pos_[ring_[tri_[t][1]]], c = pos_[ring_[tri_[t][2]]];
      const Vec3 cn = cross(b - a, c - a);
      const double len = norm(cn);
      if (!(len > 0)) return false;
      tn_[t] = cn / len;
      if (dot(tn_[t], n) < cos_normal_) return false;
      for (int j = 0; j < 3; ++j) {
        const int p = tri_[t][j], q = tri_[t][(j + 1) % 3];
        if ((q - p + k) % k == 1) {
          // Polygon edge p → p+1: compare with the face across it.
          const std::int32_t o = outer_[p];
          if (o == kNone) continue;
          const std::size_t of = std::size_t(o) / 3;
          const Vec3 on = face_normal(of);
          const Vec3 old_n = face_normal(std::size_t(ring_face_[p]));
          if (dot(tn_[t], on) < std::min(dot(old_n, on), 0.0) - 1e-12) return false;
        } else if (p < q && is_edge(ring_[p], ring_[q])) {
          return false;  // the diagonal exists elsewhere: the result would be non-manifold
        }
      }
    }
    // Interior edges between new triangles must not crease sharply.
    for (int x = 0; x < ntri_; ++x)
      for (int y = x + 1; y < ntri_; ++y)
        if (dot(tn_[x], tn_[y]) < 0) return false;
    // The removed input vertices the fan carried, and v itself, move to their nearest
    // new triangle; the largest distance is the new error.
    pts_.clear();
    pts_.push_back(v);
    for (int i = 0; i < k; ++i)
      for (std::int32_t x = head_[std::size_t(ring_face_[i])]; x != kNone; x = link_[std::size_t(x)]) pts_.push_back(VertexIndex(x));
    pt_tri_.resize(pts_.size());
    pt_dist_.resize(pts_.size());
    double new_err = 0;
    for (std::size_t i = 0; i < pts_.size(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      int arg = 0;
      for (int t = 0; t < ntri_; ++t) {
        const double d = point_triangle_distance(pos_[pts_[i]], pos_[ring_[tri_[t][0]]], pos_[ring_[tri_[t][1]]],
                                                 pos_[ring_[tri_[t][2]]]);
        if (d < best) {
          best = d;
          arg = t;
        }
      }
      pt_tri_[i] = arg;
      pt_dist_[i] = best;
      new_err = std::max(new_err, best);
    }
    // Both surfaces between the vertices: the fan's triangle centres to the new patch,
    // the new triangles' centres and diagonal midpoints to the fan (plus the error the
    // fan already carried).
    double fan_err = 0;
    for (int i = 0; i < k; ++i) fan_err = std::max(fan_err, err_[std::size_t(ring_face_[i])]);
    auto to_new = [&](const Vec3& p) {
      double best = std::numeric_limits<double>::infinity();
      for (int t = 0; t < ntri_; ++t)
        best = std::min(best, point_triangle_distance(p, pos_[ring_[tri_[t][0]]], pos_[ring_[tri_[t][1]]], pos_[ring_[tri_[t][2]]]));
      return best;
    };
    auto to_fan = [&](const Vec3& p) {
      double best = std::numeric_limits<double>::infinity();
      for (int i = 0; i < k; ++i)
        best = std::min(best, point_triangle_distance(p, pos_[v], pos_[ring_[i]], pos_[ring_[(i + 1) % k]]));
      return best;
    };
    for (int i = 0; i < k; ++i)
      new_err = std::max(new_err, fan_err + to_new((pos_[v] + pos_[ring_[i]] + pos_[ring_[(i + 1) % k]]) / 3.0));
    for (int t = 0; t < ntri_; ++t) {
      const Vec3 a = pos_[ring_[tri_[t][0]]], b = pos_[ring_[tri_[t][1]]], c = pos_[ring_[tri_[t][2]]];
      new_err = std::max(new_err, fan_err + to_fan((a + b + c) / 3.0));
      for (int j = 0; j < 3; ++j) {
        const int p = tri_[t][j], q = tri_[t][(j + 1) % 3];
        if (p < q && (q - p) % k != 1 && (p - q + k) % k != 1)
          new_err = std::max(new_err, fan_err + to_fan((pos_[ring_[p]] + pos_[ring_[q]]) * 0.5));
      }
    }
    if (o_.max_hausdorff_mm > 0 && new_err > o_.max_hausdorff_mm) return false;
    surface_err_ = new_err;

    // Commit: new faces take the first k−2 face slots of the fan.
    std::int32_t diag_he[kMaxRing][kMaxRing];
    for (int t = 0; t < ntri_; ++t)
      for (int j = 0; j < 3; ++j) diag_he[tri_[t][j]][tri_[t][(j + 1) % 3]] = kNone;
    for (int i = 0; i < k; ++i) head_[std::size_t(ring_face_[i])] = kNone;
    for (int t = 0; t < ntri_; ++t) err_[std::size_t(ring_face_[t])] = 0;
    for (std::size_t i = 0; i < pts_.size(); ++i) {
      const std::size_t f = std::size_t(ring_face_[pt_tri_[i]]);
      link_[pts_[i]] = head_[f];
      head_[f] = std::int32_t(pts_[i]);
      err_[f] = std::max(err_[f], pt_dist_[i]);
    }
    for (int t = 0; t < ntri_; ++t) err_[std::size_t(ring_face_[t])] = std::max(err_[std::size_t(ring_face_[t])], surface_err_);
    for (int t = 0; t < ntri_; ++t) {
      const std::size_t f = std::size_t(ring_face_[t]);
      for (int j = 0; j < 3; ++j) {
        const std::size_t h = 3 * f + std::size_t(j);
        const int p = tri_[t][j], q = tri_[t][(j + 1) % 3];
        fv_[h] = ring_[p];
        out_[ring_[p]] = std::int32_t(h);
        if ((q - p + k) % k == 1) {
          opp_[h] = outer_[p];
          if (outer_[p] != kNone) opp_[std::size_t(outer_[p])] = std::int32_t(h);
        } else {
          diag_he[p][q] = std::int32_t(h);
          const std::int32_t o = diag_he[q][p];
          opp_[h] = o;
          if (o != kNone) opp_[std::size_t(o)] = std::int32_t(h);
        }
      }
    }
    for (int t = ntri_; t < k; ++t) alive_[std::size_t(ring_face_[t])] = 0;
    out_[v] = kNone;
    faces_ -= 2;
    return true;
  }

  Vec3 face_normal(std::size_t f) const {
    return normalized(cross(pos_[fv_[3 * f + 1]] - pos_[fv_[3 * f]], pos_[fv_[3 * f + 2]] - pos_[fv_[3 * f]]));
  }

  const SimplifyOptions& o_;
  std::vector<Vec3> pos_;
  std::vector<VertexIndex> fv_;        // halfedge h: origin vertex; face h / 3
  std::vector<std::int32_t> opp_;      // opposite halfedge or kNone
  std::vector<std::uint8_t> alive_;    // per face slot
  std::vector<double> err_;            // per face: largest distance of its removed vertices, mm
  std::vector<std::int32_t> head_;     // per face: first removed input vertex it carries
  std::vector<std::int32_t> link_;     // per vertex: next removed vertex on the same face
  std::vector<VertexIndex> pts_;       // scratch of one removal (kept, so no reallocation)
  std::vector<int> pt_tri_;
  std::vector<double> pt_dist_;
  double surface_err_ = 0;             // error estimate of the removal being committed
  std::vector<std::int32_t> out_;      // per vertex: an outgoing halfedge (kNone = removed)
  std::vector<std::uint8_t> locked_;
  std::vector<std::uint32_t> stamp_;
  std::vector<std::uint32_t> mark_;
  std::uint32_t mark_stamp_ = 0;
  std::priority_queue<Entry> heap_;
  std::size_t faces_ = 0;
  double cos_normal_ = 0.5;
  double area_eps_ = 0;
  // Scratch of one removal.
  int ring_n_ = 0;
  VertexIndex ring_[kMaxRing];
  std::int32_t ring_face_[kMaxRing];
  std::int32_t outer_[kMaxRing];
  double q_[kMaxRing][2];
  std::array<int, 3> tri_[kMaxRing];
  Vec3 tn_[kMaxRing];
  int ntri_ = 0;
};

}  // namespace

SimplifyResult simplify(const Mesh& m, const SimplifyOptions& o) {
  if (o.target_faces == 0 && !(o.max_hausdorff_mm > 0))
    throw UserError("SimplifyOptions.target_faces", 0, "give a target face count or a Hausdorff bound (max_hausdorff_mm)");
  if (!(o.max_hausdorff_mm >= 0) || !std::isfinite(o.max_hausdorff_mm))
    throw UserError("SimplifyOptions.max_hausdorff_mm", 0, "must be 0 (no bound) or a positive number of millimetres");
  if (!(o.height_weight >= 0) || !std::isfinite(o.height_weight))
    throw UserError("SimplifyOptions.height_weight", 0, "must be 0 or positive");
  if (!(o.flat_weight >= 0) || !std::isfinite(o.flat_weight))
    throw UserError("SimplifyOptions.flat_weight", 0, "must be 0 or positive");
  if (!(o.max_normal_deviation_deg > 0 && o.max_normal_deviation_deg < 90))
    throw UserError("SimplifyOptions.max_normal_deviation_deg", 0, "must be between 0 and 90 degrees");
  for (const auto& e : o.hard_edges)
    if (e[0] >= m.vertices.size() || e[1] >= m.vertices.size())
      throw UserError("SimplifyOptions.hard_edges", 0, "vertex index out of range");
  for (const Triangle& t : m.faces)
    for (VertexIndex v : t)
      if (v >= m.vertices.size()) throw UserError("simplify: face vertex index out of range");

  SimplifyResult r;
  r.input_faces = m.faces.size();
  report_progress(o.progress, "simplify", 0.0);
  const auto t0 = std::chrono::steady_clock::now();
  {
    Simplifier s(m, o);
    s.run(r);
  }
  r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!r.reached_target)
    r.diagnostics.push_back("stopped at " + std::to_string(r.mesh.faces.size()) + " faces (target " +
                            std::to_string(o.target_faces) + "): no further vertex could be removed " +
                            (o.max_hausdorff_mm > 0 ? "within the Hausdorff bound and the checks" : "without failing a check"));
  const auto t1 = std::chrono::steady_clock::now();
  report_progress(o.progress, "simplify: measuring", 0.9);
  if (o.measure_hausdorff) r.hausdorff = hausdorff_distance(m, r.mesh, o.hausdorff);
  ValidateOptions vo;
  vo.self_intersections = o.check_self_intersections;
  r.report = validate(r.mesh, vo);
  r.measure_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
  report_progress(o.progress, "simplify", 1.0);
  return r;
}

}  // namespace coverit
