#include "core/segment/face_graph.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace coverit {

namespace {

struct EdgeKey {
  std::uint64_t key;  ///< (min vertex << 32) | max vertex
  std::uint32_t he;   ///< 3 × face + corner
  bool operator<(const EdgeKey& o) const { return key != o.key ? key < o.key : he < o.he; }
};

double corner_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = b - a, v = c - a;
  return std::atan2(norm(cross(u, v)), dot(u, v));
}

}  // namespace

FaceGraph build_face_graph(const Mesh& m) {
  FaceGraph g;
  const std::size_t nf = m.faces.size();
  g.normal.resize(nf);
  g.area.resize(nf);
  g.centroid.resize(nf);
  g.neighbour.assign(nf, {kNoFace, kNoFace, kNoFace});
  g.edge_length.resize(nf);
  g.centroid_distance.assign(nf, {0.0, 0.0, 0.0});
  g.angle_defect.assign(m.vertices.size(), 2 * std::numbers::pi);

  for (std::size_t f = 0; f < nf; ++f) {
    const Triangle& t = m.faces[f];
    const Vec3& a = m.vertices[t[0]];
    const Vec3& b = m.vertices[t[1]];
    const Vec3& c = m.vertices[t[2]];
    const Vec3 av = cross(b - a, c - a);
    g.area[f] = 0.5 * norm(av);
    g.normal[f] = normalized(av);
    g.centroid[f] = (a + b + c) / 3.0;
    g.total_area_mm2 += g.area[f];
    for (int k = 0; k < 3; ++k) g.edge_length[f][k] = norm(m.vertices[t[(k + 1) % 3]] - m.vertices[t[k]]);
    if (g.area[f] > 0) {
      g.angle_defect[t[0]] -= corner_angle(a, b, c);
      g.angle_defect[t[1]] -= corner_angle(b, c, a);
      g.angle_defect[t[2]] -= corner_angle(c, a, b);
    }
  }

  std::vector<EdgeKey> keys;
  keys.reserve(3 * nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const Triangle& t = m.faces[f];
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint64_t a = t[k], b = t[(k + 1) % 3];
      if (a == b) continue;
      keys.push_back({a < b ? (a << 32 | b) : (b << 32 | a), static_cast<std::uint32_t>(3 * f + k)});
    }
  }
  std::sort(keys.begin(), keys.end());
  std::vector<char> boundary_vertex(m.vertices.size(), 0);
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i + 1;
    while (j < keys.size() && keys[j].key == keys[i].key) ++j;
    if (j - i == 2) {
      const std::uint32_t f0 = keys[i].he / 3, k0 = keys[i].he % 3;
      const std::uint32_t f1 = keys[i + 1].he / 3, k1 = keys[i + 1].he % 3;
      if (f0 != f1) {
        g.neighbour[f0][k0] = f1;
        g.neighbour[f1][k1] = f0;
        const double d = norm(g.centroid[f0] - g.centroid[f1]);
        g.centroid_distance[f0][k0] = d;
        g.centroid_distance[f1][k1] = d;
      }
    } else {
      if (j - i == 1) ++g.boundary_edges; else ++g.non_manifold_edges;
      boundary_vertex[keys[i].key >> 32] = 1;
      boundary_vertex[keys[i].key & 0xffffffffu] = 1;
    }
    i = j;
  }
  for (std::size_t v = 0; v < m.vertices.size(); ++v)
    if (boundary_vertex[v]) g.angle_defect[v] = 0;

  // Components by flood fill.
  std::vector<char> seen(nf, 0);
  std::vector<std::uint32_t> stack;
  stack.reserve(nf);
  for (std::size_t s = 0; s < nf; ++s) {
    if (seen[s]) continue;
    ++g.components;
    seen[s] = 1;
    stack.push_back(static_cast<std::uint32_t>(s));
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      for (std::uint32_t n : g.neighbour[f])
        if (n != kNoFace && !seen[n]) {
          seen[n] = 1;
          stack.push_back(n);
        }
    }
  }
  return g;
}

double dihedral_deg(const FaceGraph& g, std::uint32_t f, int k) {
  const std::uint32_t n = g.neighbour[f][k];
  if (n == kNoFace) return 0;
  const double c = std::clamp(dot(g.normal[f], g.normal[n]), -1.0, 1.0);
  return std::acos(c) * 180.0 / std::numbers::pi;
}

}  // namespace coverit
