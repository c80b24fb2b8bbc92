#include "core/mesh/validate.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>

#include "core/common/error.hpp"

namespace coverit {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
constexpr std::string_view kStage = "validate";

/// Union-find with path halving over 0..n-1.
class DisjointSets {
public:
  explicit DisjointSets(std::size_t n) : parent_(n) {
    for (std::size_t i = 0; i < n; ++i) parent_[i] = static_cast<std::uint32_t>(i);
  }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent_[a] = b;  // the smaller index is the root: roots are stable and deterministic
  }
  bool same(std::uint32_t a, std::uint32_t b) { return find(a) == find(b); }

private:
  std::vector<std::uint32_t> parent_;
};

bool repeats_vertex(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

/// Half-edge h = 3f + k runs from corner h to corner next(h) of face f.
constexpr std::uint32_t next_corner(std::uint32_t h) { return h % 3 == 2 ? h - 2 : h + 1; }

struct HalfEdge {
  std::uint64_t key;  ///< (min vertex << 32) | max vertex
  std::uint32_t he;   ///< 3 × face + corner of its origin
  bool operator<(const HalfEdge& o) const { return key != o.key ? key < o.key : he < o.he; }
};

/// Undirected edges as runs of the half-edge array sorted by vertex pair.
struct EdgeTable {
  std::vector<HalfEdge> half_edges;  ///< sorted; the faces of an edge are consecutive
  std::vector<std::uint32_t> first;  ///< per edge: its first entry in half_edges; + sentinel
  std::size_t size() const { return first.size() - 1; }
  std::uint32_t count(std::size_t e) const { return first[e + 1] - first[e]; }
};

/// Faces repeating a vertex have no proper edges and take no part in the topology.
EdgeTable build_edge_table(const Mesh& m) {
  EdgeTable t;
  t.half_edges.reserve(3 * m.faces.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const Triangle& tri = m.faces[f];
    if (repeats_vertex(tri)) continue;
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint64_t a = tri[k], b = tri[(k + 1) % 3];
      t.half_edges.push_back({a < b ? (a << 32 | b) : (b << 32 | a),
                              static_cast<std::uint32_t>(3 * f + k)});
    }
  }
  std::sort(t.half_edges.begin(), t.half_edges.end());
  t.first.reserve(t.half_edges.size() / 2 + 2);
  for (std::size_t i = 0; i < t.half_edges.size(); ++i)
    if (i == 0 || t.half_edges[i].key != t.half_edges[i - 1].key)
      t.first.push_back(static_cast<std::uint32_t>(i));
  t.first.push_back(static_cast<std::uint32_t>(t.half_edges.size()));
  return t;
}

struct SortedFace {
  Triangle v;
  std::uint32_t face;
  bool operator<(const SortedFace& o) const { return v != o.v ? v < o.v : face < o.face; }
};

std::size_t count_duplicate_faces(const Mesh& m) {
  std::vector<SortedFace> s(m.faces.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    Triangle t = m.faces[f];
    std::sort(t.begin(), t.end());
    s[f] = {t, static_cast<std::uint32_t>(f)};
  }
  std::sort(s.begin(), s.end());
  std::size_t dup = 0;
  for (std::size_t i = 1; i < s.size(); ++i)
    if (s[i].v == s[i - 1].v) ++dup;
  return dup;
}

void check_indices(const Mesh& m) {
  if (3 * m.faces.size() >= kNone)
    throw InternalError("validate: too many faces (" + std::to_string(m.faces.size()) + ")");
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    for (VertexIndex v : m.faces[f])
      if (v >= m.vertices.size())
        throw InternalError("validate: face " + std::to_string(f) + " uses vertex " +
                            std::to_string(v) + " of " + std::to_string(m.vertices.size()));
}

}  // namespace

bool is_degenerate_face(const Mesh& m, std::size_t f, double relative_area) {
  const Triangle& t = m.faces[f];
  if (repeats_vertex(t)) return true;
  const Vec3 a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
  const double longest2 = std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)});
  const double area = 0.5 * norm(cross(b - a, c - a));
  return !(area > relative_area * longest2);  // also true for coincident corners and NaN
}

MeshReport validate(const Mesh& m, const ValidateOptions& options) {
  report_progress(options.progress, kStage, 0.0);
  check_indices(m);

  MeshReport r;
  const std::size_t nv = m.vertices.size();
  const std::size_t nf = m.faces.size();
  r.vertices = nv;
  r.faces = nf;
  r.bbox = bounding_box(m);
  r.area_mm2 = surface_area(m);

  std::vector<std::uint8_t> used(nv, 0);
  std::size_t topology_faces = 0;  // faces that repeat no vertex
  for (std::size_t f = 0; f < nf; ++f) {
    for (VertexIndex v : m.faces[f]) used[v] = 1;
    if (is_degenerate_face(m, f, options.degenerate_relative_area)) ++r.degenerate_faces;
    if (!repeats_vertex(m.faces[f])) ++topology_faces;
  }
  r.isolated_vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
  r.duplicate_faces = count_duplicate_faces(m);
  report_progress(options.progress, kStage, 0.15);

  const EdgeTable edges = build_edge_table(m);
  r.edges = edges.size();
  report_progress(options.progress, kStage, 0.4);

  // One pass over the edges: face components, the orientation double cover (face f is
  // node 2f, f flipped is 2f+1), and fans (corners around a vertex joined through the
  // vertex's manifold edges).
  DisjointSets components(nf);
  DisjointSets cover(2 * nf);
  DisjointSets fans(3 * nf);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const std::uint32_t begin = edges.first[e], n = edges.count(e);
    const std::uint32_t f0 = edges.half_edges[begin].he / 3;
    for (std::uint32_t i = 1; i < n; ++i) components.unite(f0, edges.half_edges[begin + i].he / 3);
    if (n == 1) {
      ++r.boundary_edges;
    } else if (n > 2) {
      ++r.non_manifold_edges;
    } else {
      const std::uint32_t h1 = edges.half_edges[begin].he, h2 = edges.half_edges[begin + 1].he;
      const std::uint32_t f1 = h1 / 3, f2 = h2 / 3;
      const bool same_direction = m.faces[f1][h1 % 3] == m.faces[f2][h2 % 3];
      if (same_direction) {
        ++r.orientation_conflicts;
        cover.unite(2 * f1, 2 * f2 + 1);
        cover.unite(2 * f1 + 1, 2 * f2);
        fans.unite(h1, h2);
        fans.unite(next_corner(h1), next_corner(h2));
      } else {
        cover.unite(2 * f1, 2 * f2);
        cover.unite(2 * f1 + 1, 2 * f2 + 1);
        fans.unite(h1, next_corner(h2));
        fans.unite(next_corner(h1), h2);
      }
    }
  }
  r.consistently_oriented = r.orientation_conflicts == 0;
  report_progress(options.progress, kStage, 0.6);

  // Fans per vertex: a corner is the root of its fan (roots are corners of the same
  // vertex, since only corners of one vertex are ever joined).
  std::vector<std::uint32_t> fan_count(nv, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    if (repeats_vertex(m.faces[f])) continue;
    const std::uint32_t orientable_root = cover.find(static_cast<std::uint32_t>(2 * f));
    if (orientable_root == cover.find(static_cast<std::uint32_t>(2 * f + 1))) r.orientable = false;
    for (std::uint32_t k = 0; k < 3; ++k) {
      const auto c = static_cast<std::uint32_t>(3 * f + k);
      if (fans.find(c) == c) ++fan_count[m.faces[f][k]];
    }
  }
  for (std::uint32_t n : fan_count)
    if (n > 1) ++r.non_manifold_vertices;
  r.manifold = r.non_manifold_edges == 0 && r.non_manifold_vertices == 0;

  // Boundary loops: boundary edges joined when they meet at a vertex within one fan
  // there. Around a manifold boundary vertex the fan has exactly two boundary edges; at
  // a bow-tie vertex each fan pairs its own two, so the loops stay apart.
  std::vector<std::uint32_t> boundary_edge_of_fan(3 * nf, kNone);
  std::vector<std::uint32_t> boundary_he;  // per boundary edge, its half-edge
  boundary_he.reserve(r.boundary_edges);
  for (std::size_t e = 0; e < edges.size(); ++e)
    if (edges.count(e) == 1) boundary_he.push_back(edges.half_edges[edges.first[e]].he);
  DisjointSets loops(boundary_he.size());
  for (std::uint32_t b = 0; b < boundary_he.size(); ++b) {
    for (std::uint32_t corner : {boundary_he[b], next_corner(boundary_he[b])}) {
      std::uint32_t& other = boundary_edge_of_fan[fans.find(corner)];
      if (other == kNone)
        other = b;
      else
        loops.unite(b, other);
    }
  }
  for (std::uint32_t b = 0; b < boundary_he.size(); ++b)
    if (loops.find(b) == b) ++r.boundary_loops;
  report_progress(options.progress, kStage, 0.75);

  // Components, numbered in order of their first face; V, E, F, b for Euler.
  std::vector<std::uint32_t> component_of(nf, kNone);
  std::vector<std::uint32_t> root_to_component(nf, kNone);
  for (std::size_t f = 0; f < nf; ++f) {
    if (repeats_vertex(m.faces[f])) continue;
    std::uint32_t& c = root_to_component[components.find(static_cast<std::uint32_t>(f))];
    if (c == kNone) c = static_cast<std::uint32_t>(r.components++);
    component_of[f] = c;
  }
  r.closed = r.boundary_edges == 0 && topology_faces > 0;

  if (r.manifold && r.orientable && r.components > 0) {
    // Manifold: every used vertex has one fan, so one component.
    std::vector<std::int64_t> chi_plus_b(r.components, 0);  // V − E + F + b
    std::vector<std::uint8_t> counted(nv, 0);
    for (std::size_t f = 0; f < nf; ++f) {
      const std::uint32_t c = component_of[f];
      if (c == kNone) continue;
      ++chi_plus_b[c];
      for (VertexIndex v : m.faces[f])
        if (!counted[v]) {
          counted[v] = 1;
          ++chi_plus_b[c];
        }
    }
    for (std::size_t e = 0; e < edges.size(); ++e)
      --chi_plus_b[component_of[edges.half_edges[edges.first[e]].he / 3]];
    for (std::uint32_t b = 0; b < boundary_he.size(); ++b)
      if (loops.find(b) == b) ++chi_plus_b[component_of[boundary_he[b] / 3]];
    int genus = 0;
    bool defined = true;
    for (std::int64_t x : chi_plus_b) {
      const std::int64_t twice_g = 2 - x;  // χ + b = 2 − 2g
      if (twice_g < 0 || twice_g % 2 != 0) defined = false;
      genus += static_cast<int>(twice_g / 2);
    }
    if (defined) r.genus = genus;
  }

  if (r.closed && r.manifold && r.consistently_oriented) r.volume_mm3 = signed_volume(m);
  report_progress(options.progress, kStage, options.self_intersections ? 0.8 : 1.0);

  if (options.self_intersections) {
    ProgressFn inner;
    if (options.progress)
      inner = [&](std::string_view stage, double fraction) {
        return options.progress(stage, 0.8 + 0.2 * fraction);
      };
    r.self_intersections = self_intersecting_pairs(m, 0, inner).size();
    report_progress(options.progress, kStage, 1.0);
  }
  return r;
}

}  // namespace coverit
