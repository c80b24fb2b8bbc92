// Chart boundaries as polylines, and their transfer onto the print.
#include "core/print/seams.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <string>
#include <unordered_map>
#include <utility>

#include "core/common/error.hpp"
#include "core/print/detail/normals.hpp"
#include "core/print/detail/surface_distance.hpp"

namespace coverit {

namespace {

std::uint64_t edge_key(VertexIndex a, VertexIndex b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

struct PointHash {
  std::size_t operator()(const Vec3& p) const noexcept {
    std::uint64_t h = std::bit_cast<std::uint64_t>(p.x) * 0x9E3779B97F4A7C15ull;
    h ^= std::bit_cast<std::uint64_t>(p.y) + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2);
    h ^= std::bit_cast<std::uint64_t>(p.z) + 0x94D049BB133111EBull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

/// One Laplacian step with weight w on the points of a chain (ends of open chains fixed).
void laplacian_step(std::vector<Vec3>& p, bool closed, double w) {
  const std::size_t n = p.size();
  if (n < 3) return;
  const std::vector<Vec3> q = p;
  for (std::size_t i = 0; i < n; ++i) {
    if (!closed && (i == 0 || i + 1 == n)) continue;
    const Vec3& a = q[(i + n - 1) % n];
    const Vec3& b = q[(i + 1) % n];
    p[i] = q[i] + ((a + b) * 0.5 - q[i]) * w;
  }
}

}  // namespace

double polyline_length(const Polyline3& p) {
  double l = 0;
  for (std::size_t i = 1; i < p.points.size(); ++i) l += norm(p.points[i] - p.points[i - 1]);
  if (p.closed && p.points.size() > 2) l += norm(p.points.front() - p.points.back());
  return l;
}

std::vector<Polyline3> chart_seams(const Mesh& m, const std::vector<std::uint32_t>& chart_of_face) {
  if (chart_of_face.size() != m.faces.size())
    throw UserError("charts", 0,
                    std::to_string(chart_of_face.size()) + " chart ids for a mesh of " + std::to_string(m.faces.size()) +
                        " faces: there must be one id per face");
  // Edges with the faces around them.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> he;
  he.reserve(m.faces.size() * 3);
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    for (int i = 0; i < 3; ++i) {
      const VertexIndex a = m.faces[f][i], b = m.faces[f][(i + 1) % 3];
      if (a != b) he.emplace_back(edge_key(a, b), static_cast<std::uint32_t>(f));
    }
  std::sort(he.begin(), he.end());
  struct SeamEdge {
    VertexIndex a, b;
    std::int64_t ca, cb;
  };
  std::vector<SeamEdge> edges;
  for (std::size_t i = 0; i < he.size();) {
    std::size_t j = i;
    while (j < he.size() && he[j].first == he[i].first) ++j;
    const std::uint32_t c0 = chart_of_face[he[i].second];
    std::int64_t other = -1;
    for (std::size_t k = i + 1; k < j && other < 0; ++k)
      if (chart_of_face[he[k].second] != c0) other = chart_of_face[he[k].second];
    if (other >= 0)
      edges.push_back({static_cast<VertexIndex>(he[i].first >> 32), static_cast<VertexIndex>(he[i].first & 0xffffffffu),
                       std::min<std::int64_t>(c0, other), std::max<std::int64_t>(c0, other)});
    i = j;
  }
  // Walk the chains.
  std::unordered_map<VertexIndex, std::vector<std::size_t>> incident;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    incident[edges[e].a].push_back(e);
    incident[edges[e].b].push_back(e);
  }
  std::vector<char> used(edges.size(), 0);
  std::vector<Polyline3> out;
  auto walk = [&](VertexIndex start, std::size_t first) {
    Polyline3 pl;
    pl.chart_a = edges[first].ca;
    pl.chart_b = edges[first].cb;
    pl.points.push_back(m.vertices[start]);
    VertexIndex v = start;
    std::size_t e = first;
    while (true) {
      used[e] = 1;
      v = edges[e].a == v ? edges[e].b : edges[e].a;
      if (v == start) {
        pl.closed = true;
        break;
      }
      pl.points.push_back(m.vertices[v]);
      const auto& inc = incident[v];
      if (inc.size() != 2) break;
      const std::size_t next = inc[0] == e ? inc[1] : inc[0];
      if (used[next]) break;
      e = next;
    }
    out.push_back(std::move(pl));
  };
  // Deterministic order: by vertex index.
  std::vector<VertexIndex> verts;
  verts.reserve(incident.size());
  for (const auto& [v, inc] : incident) verts.push_back(v);
  std::sort(verts.begin(), verts.end());
  for (VertexIndex v : verts)
    if (incident[v].size() != 2)
      for (std::size_t e : incident[v])
        if (!used[e]) walk(v, e);
  for (VertexIndex v : verts)
    for (std::size_t e : incident[v])
      if (!used[e]) walk(v, e);
  return out;
}

SeamTransferResult transfer_seams(const Mesh& model, const std::vector<Polyline3>& seams, const Mesh& print,
                                  const SeamTransferOptions& o) {
  if (!(o.offset_mm >= 0) || !std::isfinite(o.offset_mm))
    throw UserError("SeamTransferOptions.offset_mm", 0, "must be a number of millimetres ≥ 0");
  if (o.smoothing_passes < 0) throw UserError("SeamTransferOptions.smoothing_passes", 0, "must be ≥ 0");
  if (!(o.max_snap_mm >= 0) || !std::isfinite(o.max_snap_mm))
    throw UserError("SeamTransferOptions.max_snap_mm", 0, "must be 0 (automatic) or a positive number of millimetres");
  if (!(o.spacing_mm > 0) || !std::isfinite(o.spacing_mm))
    throw UserError("SeamTransferOptions.spacing_mm", 0, "must be a positive number of millimetres");
  SeamTransferResult r;
  if (print.faces.empty() || seams.empty()) return r;
  const std::vector<Vec3> normals = detail::angle_weighted_normals(model);
  std::unordered_map<Vec3, Vec3, PointHash> normal_at;
  normal_at.reserve(model.vertices.size());
  for (std::size_t v = 0; v < model.vertices.size(); ++v) normal_at.emplace(model.vertices[v], normals[v]);
  const detail::SurfaceDistance model_d(model);
  const detail::SurfaceDistance print_d(print);
  detail::SurfaceDistance::Hint mh, ph;

  std::size_t done = 0;
  for (const Polyline3& s : seams) {
    report_progress(o.progress, "grooves: seams", double(done++) / double(seams.size()));
    if (s.points.empty()) continue;
    // Normals of the model at the seam points.
    std::vector<Vec3> n(s.points.size());
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const auto it = normal_at.find(s.points[i]);
      if (it != normal_at.end()) {
        n[i] = it->second;
      } else if (!model_d.empty()) {
        const auto hit = model_d.closest(s.points[i], &mh);
        n[i] = normalized(face_area_vector(model, hit.face));
      }
    }
    // Taubin smoothing (λ|μ) removes the mesh-edge zigzag without shrinking loops.
    std::vector<Vec3> p = s.points;
    for (int k = 0; k < o.smoothing_passes; ++k) {
      laplacian_step(p, s.closed, 0.5);
      laplacian_step(p, s.closed, -0.53);
    }
    for (std::size_t i = 0; i < p.size(); ++i) r.max_smoothing_shift_mm = std::max(r.max_smoothing_shift_mm, norm(p[i] - s.points[i]));
    // Onto the print, resampled; points with no print beneath split the chain.
    const double limit = o.max_snap_mm > 0 ? o.max_snap_mm : o.offset_mm + 1.0;
    auto map = [&](const Vec3& x, const Vec3& nx, bool& ok) {
      const Vec3 target = x - normalized(nx) * o.offset_mm;
      const auto hit = print_d.closest(target, &ph);
      ok = hit.distance <= limit;
      if (ok) r.max_snap_mm = std::max(r.max_snap_mm, hit.distance);
      else ++r.dropped_points;
      return hit.point;
    };
    const bool closed = s.closed && p.size() > 2;
    const std::size_t segs = closed ? p.size() : p.size() - 1;
    std::vector<std::vector<Vec3>> runs(1);
    bool all_kept = true;
    auto add = [&](const Vec3& q, bool ok) {
      if (!ok) {
        all_kept = false;
        if (!runs.back().empty()) runs.emplace_back();
        return;
      }
      if (runs.back().empty() || norm(q - runs.back().back()) > 1e-9) runs.back().push_back(q);
    };
    bool ok0 = false;
    Vec3 prev = map(p[0], n[0], ok0);
    add(prev, ok0);
    for (std::size_t i = 0; i < segs; ++i) {
      const std::size_t j = (i + 1) % p.size();
      bool okj = false;
      const Vec3 qj = map(p[j], n[j], okj);
      const double len = norm(qj - prev);
      const int k = std::max(1, static_cast<int>(std::ceil(len / o.spacing_mm)));
      for (int q = 1; q < k; ++q) {
        const double a = double(q) / k;
        bool ok = false;
        const Vec3 x = map(p[i] * (1 - a) + p[j] * a, n[i] * (1 - a) + n[j] * a, ok);
        add(x, ok);
      }
      if (!(closed && j == 0)) add(qj, okj);
      prev = qj;
    }
    if (closed && all_kept) {
      Polyline3 t;
      t.points = std::move(runs.front());
      if (t.points.size() > 1 && norm(t.points.front() - t.points.back()) <= 1e-9) t.points.pop_back();
      t.closed = t.points.size() >= 3;
      t.chart_a = s.chart_a;
      t.chart_b = s.chart_b;
      r.length_mm += polyline_length(t);
      r.seams.push_back(std::move(t));
      continue;
    }
    // A closed chain broken somewhere: its last run continues into its first.
    if (closed && runs.size() > 1 && !runs.back().empty() && !runs.front().empty()) {
      runs.back().insert(runs.back().end(), runs.front().begin(), runs.front().end());
      runs.front().clear();
    }
    for (auto& run : runs) {
      if (run.size() < 2) continue;
      Polyline3 t;
      t.points = std::move(run);
      t.chart_a = s.chart_a;
      t.chart_b = s.chart_b;
      r.length_mm += polyline_length(t);
      r.seams.push_back(std::move(t));
    }
  }
  return r;
}

}  // namespace coverit
