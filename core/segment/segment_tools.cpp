// Pieces of segmentation that are not the growth itself: seams (user polylines snapped to
// edge paths, feature edges), snapping points to faces, plane visibility, topology and
// the measures used by tests and the benchmark.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <unordered_set>

#include "core/segment/detail/region_topology.hpp"
#include "core/segment/segment.hpp"

namespace coverit {

namespace {

/// Squared distance from p to triangle abc (closest point by Voronoi regions).
double point_triangle_distance2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return squared_norm(ap);
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return squared_norm(bp);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return squared_norm(p - (a + ab * v));
  }
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return squared_norm(cp);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return squared_norm(p - (a + ac * w));
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return squared_norm(p - (b + (c - b) * w));
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return squared_norm(p - (a + ab * v + ac * w));
}

std::uint64_t edge_key(std::uint64_t a, std::uint64_t b) { return a < b ? (a << 32 | b) : (b << 32 | a); }

}  // namespace

std::vector<std::uint32_t> snap_to_faces(const Mesh& m, const std::vector<Vec3>& points_mm) {
  std::vector<std::uint32_t> out;
  out.reserve(points_mm.size());
  for (const Vec3& p : points_mm) {
    double best = std::numeric_limits<double>::infinity();
    std::uint32_t bf = 0;
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
      const Triangle& t = m.faces[f];
      const double d = point_triangle_distance2(p, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]);
      if (d < best) {
        best = d;
        bf = static_cast<std::uint32_t>(f);
      }
    }
    out.push_back(bf);
  }
  return out;
}

std::vector<char> hard_edges(const Mesh& m, const FaceGraph& g, const std::vector<SeamPolyline>& seams,
                             double feature_angle_deg) {
  const std::size_t nf = g.num_faces();
  std::vector<char> hard(3 * nf, 0);
  if (feature_angle_deg > 0) {
    for (std::uint32_t f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k)
        if (g.neighbour[f][k] != kNoFace && dihedral_deg(g, f, k) > feature_angle_deg) hard[3 * f + k] = 1;
  }
  if (seams.empty()) return hard;

  // Vertex graph (CSR) for shortest edge paths between snapped seam points.
  const std::size_t nv = m.vertices.size();
  std::vector<std::uint32_t> start(nv + 1, 0), adj;
  for (const Triangle& t : m.faces)
    for (int k = 0; k < 3; ++k) ++start[t[k] + 1], ++start[t[(k + 1) % 3] + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  adj.resize(start[nv]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (const Triangle& t : m.faces)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      adj[fill[a]++] = b;
      adj[fill[b]++] = a;
    }
  std::unordered_set<std::uint64_t> path_edges;
  std::vector<double> dist(nv, std::numeric_limits<double>::infinity());
  std::vector<std::uint32_t> prev(nv, kNoFace), touched;
  using Item = std::pair<double, std::uint32_t>;
  auto nearest_vertex = [&](const Vec3& p) {
    std::uint32_t best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (std::uint32_t v = 0; v < nv; ++v) {
      const double d = squared_norm(m.vertices[v] - p);
      if (d < bd) bd = d, best = v;
    }
    return best;
  };
  for (const SeamPolyline& s : seams) {
    if (s.points_mm.size() < 2) continue;
    std::uint32_t from = nearest_vertex(s.points_mm.front());
    for (std::size_t i = 1; i < s.points_mm.size(); ++i) {
      const std::uint32_t to = nearest_vertex(s.points_mm[i]);
      if (to == from) continue;
      for (std::uint32_t v : touched) dist[v] = std::numeric_limits<double>::infinity(), prev[v] = kNoFace;
      touched.clear();
      std::priority_queue<Item, std::vector<Item>, std::greater<>> pq;
      dist[from] = 0;
      touched.push_back(from);
      pq.push({0, from});
      while (!pq.empty()) {
        const auto [d, v] = pq.top();
        pq.pop();
        if (d > dist[v]) continue;
        if (v == to) break;
        for (std::uint32_t j = start[v]; j < start[v + 1]; ++j) {
          const std::uint32_t w = adj[j];
          const double nd = d + norm(m.vertices[w] - m.vertices[v]);
          if (nd < dist[w]) {
            if (!std::isfinite(dist[w])) touched.push_back(w);
            dist[w] = nd;
            prev[w] = v;
            pq.push({nd, w});
          }
        }
      }
      if (std::isfinite(dist[to]))
        for (std::uint32_t v = to; v != from; v = prev[v]) path_edges.insert(edge_key(v, prev[v]));
      from = to;
    }
  }
  for (std::uint32_t f = 0; f < nf; ++f) {
    const Triangle& t = m.faces[f];
    for (int k = 0; k < 3; ++k)
      if (path_edges.count(edge_key(t[k], t[(k + 1) % 3]))) hard[3 * f + k] = 1;
  }
  return hard;
}

std::vector<double> plane_visibility(const FaceGraph& g, const std::vector<VisibilityPlane>& planes) {
  std::vector<double> v(g.num_faces(), 1.0);
  if (planes.empty()) return v;
  for (std::size_t f = 0; f < g.num_faces(); ++f) {
    double best = 1.0;
    for (const VisibilityPlane& p : planes) {
      const double c = std::clamp(dot(g.normal[f], normalized(p.normal)), -1.0, 1.0);
      best = std::min(best, std::acos(c) / std::numbers::pi);
    }
    v[f] = best;
  }
  return v;
}

std::vector<ChartTopology> chart_topology(const Mesh& m, const FaceGraph& g,
                                          const std::vector<std::uint32_t>& chart_of_face,
                                          std::size_t num_charts) {
  std::vector<std::vector<std::uint32_t>> faces(num_charts);
  for (std::uint32_t f = 0; f < chart_of_face.size(); ++f)
    if (chart_of_face[f] < num_charts) faces[chart_of_face[f]].push_back(f);
  std::vector<ChartTopology> out(num_charts);
  detail::RegionTopology rt;
  for (std::size_t c = 0; c < num_charts; ++c)
    out[c] = rt.compute(m, g, faces[c], [&](std::uint32_t f) { return chart_of_face[f] == c; });
  return out;
}

double area_weighted_dev_error(const FaceGraph& g, const std::vector<std::uint32_t>& chart_of_face,
                               std::size_t num_charts) {
  std::vector<ConeSums> sums(num_charts);
  for (std::size_t f = 0; f < g.num_faces(); ++f) sums[chart_of_face[f]].add(g.normal[f], g.area[f]);
  std::vector<Cone> cones(num_charts);
  for (std::size_t c = 0; c < num_charts; ++c) cones[c] = fit_cone(sums[c]);
  double e = 0, a = 0;
  for (std::size_t f = 0; f < g.num_faces(); ++f) {
    e += g.area[f] * cones[chart_of_face[f]].error(g.normal[f]);
    a += g.area[f];
  }
  return a > 0 ? e / a : 0;
}

double seam_length_facing(const FaceGraph& g, const std::vector<std::uint32_t>& chart_of_face, const Vec3& up,
                          double min_dot) {
  double len = 0;
  for (std::uint32_t f = 0; f < g.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t n = g.neighbour[f][k];
      if (n == kNoFace || n < f || chart_of_face[n] == chart_of_face[f]) continue;
      if (dot(g.normal[f], up) > min_dot && dot(g.normal[n], up) > min_dot) len += g.edge_length[f][k];
    }
  return len;
}

}  // namespace coverit
