#include "core/flatten/charts.hpp"

#include <numeric>
#include <unordered_map>

#include "core/common/error.hpp"

namespace coverit {

int check_charts(const Charts& c, const std::string& source) {
  if (c.face_chart.size() != c.mesh.num_faces())
    throw UserError(source, 0,
                    "has " + std::to_string(c.face_chart.size()) + " chart ids but the mesh has " +
                        std::to_string(c.mesh.num_faces()) + " faces (one id per face is needed)");
  int k = 0;
  for (std::size_t f = 0; f < c.face_chart.size(); ++f) {
    const int id = c.face_chart[f];
    if (id < 0)
      throw UserError(source, 0, "face " + std::to_string(f) + " has negative chart id " + std::to_string(id));
    if (id >= k) k = id + 1;
  }
  return k;
}

std::string ChartMesh::why_not_disk() const {
  if (is_disk()) return "";
  if (faces.empty()) return "no faces";
  if (components != 1) return std::to_string(components) + " disconnected pieces";
  if (non_manifold_edges) return std::to_string(non_manifold_edges) + " non-manifold edges";
  if (non_manifold_vertices) return std::to_string(non_manifold_vertices) + " pinched (non-manifold) vertices";
  if (boundary_loops.empty()) return "closed (no boundary)";
  if (boundary_loops.size() > 1)
    return std::to_string(boundary_loops.size()) + " boundary loops (" +
           (boundary_loops.size() == 2 ? std::string("annulus") : std::string("holes")) + ")";
  return "not simply connected (Euler characteristic " + std::to_string(euler) + ", handles)";
}

namespace {
std::uint64_t edge_key(VertexIndex a, VertexIndex b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}
struct EdgeUse {
  int count = 0;
  std::uint32_t face0 = 0;
  VertexIndex from0 = 0;  // direction of the first use
  bool same_direction = false;
};
std::uint32_t find_root(std::vector<std::uint32_t>& p, std::uint32_t x) {
  while (p[x] != x) x = p[x] = p[p[x]];
  return x;
}
}  // namespace

ChartMesh extract_chart(const Mesh& m, const std::vector<std::uint32_t>& faces) {
  ChartMesh c;
  std::unordered_map<VertexIndex, VertexIndex> local;
  local.reserve(faces.size());
  c.faces.reserve(faces.size());
  c.to_global_face = faces;
  for (std::uint32_t f : faces) {
    Triangle t{};
    for (int k = 0; k < 3; ++k) {
      const VertexIndex g = m.faces[f][k];
      auto [it, inserted] = local.try_emplace(g, static_cast<VertexIndex>(c.vertices.size()));
      if (inserted) {
        c.vertices.push_back(m.vertices[g]);
        c.to_global_vertex.push_back(g);
      }
      t[k] = it->second;
    }
    c.faces.push_back(t);
  }
  std::unordered_map<std::uint64_t, EdgeUse> edges;
  edges.reserve(faces.size() * 2);
  std::vector<std::uint32_t> parent(c.faces.size());
  std::iota(parent.begin(), parent.end(), 0u);
  for (std::uint32_t f = 0; f < c.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const VertexIndex a = c.faces[f][k], b = c.faces[f][(k + 1) % 3];
      EdgeUse& e = edges[edge_key(a, b)];
      if (e.count == 0) {
        e.face0 = f;
        e.from0 = a;
      } else {
        if (e.from0 == a) e.same_direction = true;
        parent[find_root(parent, f)] = find_root(parent, e.face0);
      }
      ++e.count;
    }
  }
  std::size_t comps = 0;
  for (std::uint32_t f = 0; f < parent.size(); ++f)
    if (find_root(parent, f) == f) ++comps;
  c.components = comps;
  // Boundary halfedges in face orientation: next[a] = b.
  std::vector<std::vector<VertexIndex>> out(c.vertices.size());
  std::size_t n_boundary = 0;
  for (std::uint32_t f = 0; f < c.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const VertexIndex a = c.faces[f][k], b = c.faces[f][(k + 1) % 3];
      const EdgeUse& e = edges[edge_key(a, b)];
      if (e.count == 1) {
        out[a].push_back(b);
        ++n_boundary;
      }
    }
  }
  for (const auto& [key, e] : edges)
    if (e.count > 2 || (e.count == 2 && e.same_direction)) ++c.non_manifold_edges;
  for (const auto& o : out)
    if (o.size() > 1) ++c.non_manifold_vertices;
  std::vector<std::size_t> used(c.vertices.size(), 0);
  for (VertexIndex s = 0; s < out.size(); ++s) {
    while (used[s] < out[s].size()) {
      std::vector<VertexIndex> loop;
      VertexIndex v = s;
      while (used[v] < out[v].size() && loop.size() <= n_boundary) {
        loop.push_back(v);
        v = out[v][used[v]++];
      }
      c.boundary_loops.push_back(std::move(loop));
    }
  }
  c.euler = static_cast<int>(c.vertices.size()) - static_cast<int>(edges.size()) + static_cast<int>(c.faces.size());
  return c;
}

}  // namespace coverit
