// Narrow-band marching cubes (see detail/marching_cubes.hpp). No lookup table: each
// crossed cell's loops are derived from its six faces, which keeps the neighbouring cells
// consistent by construction.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "core/print/detail/marching_cubes.hpp"

namespace coverit::detail {

namespace {

constexpr int kTopBlock = 16;       // cells per axis of the coarsest octree block
constexpr double kEdgeMargin = 1e-3;  // vertices stay this fraction of an edge off the nodes

// Corner c of a cell is at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1). Faces list their
// corners counter-clockwise seen from outside the cell.
constexpr int kFaces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};

/// Local edge index 0..11 of the edge between corners a and b (one bit apart).
constexpr int local_edge(int a, int b) {
  const int lo = a < b ? a : b;
  const int diff = a ^ b;
  const int axis = diff == 1 ? 0 : (diff == 2 ? 1 : 2);
  // the two bits of lo other than the axis bit, packed
  int rest = 0, bit = 0;
  for (int i = 0; i < 3; ++i) {
    if (i == axis) continue;
    rest |= ((lo >> i) & 1) << bit;
    ++bit;
  }
  return axis * 4 + rest;
}

/// Bit f set when local edge e lies on cube face f.
struct EdgeFaces {
  int mask[12] = {};
  constexpr EdgeFaces() {
    for (int f = 0; f < 6; ++f)
      for (int s = 0; s < 4; ++s) mask[local_edge(kFaces[f][s], kFaces[f][(s + 1) % 4])] |= 1 << f;
  }
};
constexpr EdgeFaces kEdgeFaces{};

struct CellIndex {
  int i, j, k;
};

class Contourer {
public:
  Contourer(ScalarField& f, const NarrowBandGrid& g) : f_(f), g_(g) {
    nodes_[0] = static_cast<std::uint64_t>(g.cells[0]) + 1;
    nodes_[1] = static_cast<std::uint64_t>(g.cells[1]) + 1;
    nodes_[2] = static_cast<std::uint64_t>(g.cells[2]) + 1;
  }

  ContourResult run() {
    ContourResult r;
    find_candidates();
    evaluate_corners();
    r.candidate_cells = candidates_.size();
    vertex_of_edge_.reserve(candidates_.size() * 2);
    for (std::size_t c = 0; c < candidates_.size(); ++c) {
      if (polygonize(candidates_[c])) ++r.crossed_cells;
      if ((c & 0xffff) == 0) report_progress(g_.progress, "offset: surface", 0.8 + 0.2 * double(c) / double(candidates_.size()));
    }
    r.evaluations = evaluations_;
    r.mesh = std::move(mesh_);
    return r;
  }

private:
  Vec3 node_position(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return g_.origin + Vec3{double(i), double(j), double(k)} * g_.spacing;
  }
  std::uint64_t node_key(std::uint64_t i, std::uint64_t j, std::uint64_t k) const {
    return i + nodes_[0] * (j + nodes_[1] * k);
  }

  void find_candidates() {
    const int bx = (g_.cells[0] + kTopBlock - 1) / kTopBlock;
    const int by = (g_.cells[1] + kTopBlock - 1) / kTopBlock;
    const int bz = (g_.cells[2] + kTopBlock - 1) / kTopBlock;
    const double total = double(bx) * by * bz;
    std::size_t done = 0;
    for (int k = 0; k < bz; ++k)
      for (int j = 0; j < by; ++j)
        for (int i = 0; i < bx; ++i) {
          visit(i * kTopBlock, j * kTopBlock, k * kTopBlock, kTopBlock);
          if ((++done & 63) == 0) report_progress(g_.progress, "offset: distance field", 0.6 * double(done) / total);
        }
  }

  void visit(int i, int j, int k, int size) {
    if (i >= g_.cells[0] || j >= g_.cells[1] || k >= g_.cells[2]) return;
    const double half = 0.5 * size;
    const Vec3 c = g_.origin + Vec3{i + half, j + half, k + half} * g_.spacing;
    const double reach = g_.lipschitz * g_.spacing * half * std::sqrt(3.0) * (1 + 1e-6) + 1e-12;
    ++evaluations_;
    if (std::abs(f_.value(c)) > reach) return;
    if (size == 2) {  // leaf: its cells are candidates (cheaper than testing each centre)
      for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx)
            if (i + dx < g_.cells[0] && j + dy < g_.cells[1] && k + dz < g_.cells[2])
              candidates_.push_back({i + dx, j + dy, k + dz});
      return;
    }
    const int s = size / 2;
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) visit(i + dx * s, j + dy * s, k + dz * s, s);
  }

  void evaluate_corners() {
    keys_.clear();
    keys_.reserve(candidates_.size() * 3);
    for (const CellIndex& c : candidates_)
      for (int v = 0; v < 8; ++v)
        keys_.push_back(node_key(std::uint64_t(c.i + (v & 1)), std::uint64_t(c.j + ((v >> 1) & 1)),
                                 std::uint64_t(c.k + ((v >> 2) & 1))));
    std::sort(keys_.begin(), keys_.end());
    keys_.erase(std::unique(keys_.begin(), keys_.end()), keys_.end());
    values_.resize(keys_.size());
    for (std::size_t n = 0; n < keys_.size(); ++n) {
      const std::uint64_t key = keys_[n];
      const std::uint64_t i = key % nodes_[0];
      const std::uint64_t j = (key / nodes_[0]) % nodes_[1];
      const std::uint64_t k = key / (nodes_[0] * nodes_[1]);
      values_[n] = f_.value(node_position(std::int64_t(i), std::int64_t(j), std::int64_t(k)));
      ++evaluations_;
      if ((n & 0x3fff) == 0) report_progress(g_.progress, "offset: distance field", 0.6 + 0.2 * double(n) / double(keys_.size()));
    }
  }

  double node_value(std::uint64_t key) const {
    const auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
    return values_[static_cast<std::size_t>(it - keys_.begin())];
  }

  /// The mesh vertex on the grid edge from node key `a` along `axis`, created once.
  VertexIndex edge_vertex(const CellIndex& c, int ca, int cb, const double* val) {
    const int lo = std::min(ca, cb), hi = std::max(ca, cb);
    const int axis = (lo ^ hi) == 1 ? 0 : ((lo ^ hi) == 2 ? 1 : 2);
    const std::int64_t i = c.i + (lo & 1), j = c.j + ((lo >> 1) & 1), k = c.k + ((lo >> 2) & 1);
    const std::uint64_t key = node_key(std::uint64_t(i), std::uint64_t(j), std::uint64_t(k)) * 3 + std::uint64_t(axis);
    const auto [it, inserted] = vertex_of_edge_.try_emplace(key, VertexIndex(mesh_.vertices.size()));
    if (inserted) {
      double s = val[lo] / (val[lo] - val[hi]);
      s = std::clamp(s, kEdgeMargin, 1 - kEdgeMargin);
      Vec3 p = node_position(i, j, k);
      p[axis] += s * g_.spacing;
      mesh_.vertices.push_back(p);
    }
    return it->second;
  }

  /// Adds the triangles of one cell; false when the cell is not crossed.
  bool polygonize(const CellIndex& c) {
    double val[8];
    int solid = 0;
    for (int v = 0; v < 8; ++v) {
      val[v] = node_value(node_key(std::uint64_t(c.i + (v & 1)), std::uint64_t(c.j + ((v >> 1) & 1)),
                                   std::uint64_t(c.k + ((v >> 2) & 1))));
      if (val[v] < 0) solid |= 1 << v;
    }
    if (solid == 0 || solid == 0xff) return false;
    auto is_solid = [&](int v) { return ((solid >> v) & 1) != 0; };

    std::array<int, 12> next;
    next.fill(-1);
    std::array<std::array<int, 2>, 12> ends{};  // corners of each crossed local edge
    for (const auto& face : kFaces) {
      int q[4], nq = 0;
      bool entry[4];
      for (int s = 0; s < 4; ++s) {
        const int a = face[s], b = face[(s + 1) % 4];
        if (is_solid(a) == is_solid(b)) continue;
        const int e = local_edge(a, b);
        ends[std::size_t(e)] = {a, b};
        q[nq] = e;
        entry[nq] = is_solid(b);
        ++nq;
      }
      if (nq == 2) {
        if (entry[0]) next[std::size_t(q[0])] = q[1];
        else next[std::size_t(q[1])] = q[0];
      } else if (nq == 4) {
        // The bilinear interpolant's saddle lies below zero (the solid corners meet
        // through the face) iff the product along the solid diagonal exceeds the one
        // along the other: the denominator of the saddle value is negative here. Written
        // as two commutative products, so both cells sharing the face decide alike.
        const int c0 = face[0], c1 = face[1], c2 = face[2], c3 = face[3];
        const bool solid02 = is_solid(c0);
        const double ps = solid02 ? val[c0] * val[c2] : val[c1] * val[c3];
        const double pn = solid02 ? val[c1] * val[c3] : val[c0] * val[c2];
        const bool connected = ps > pn;
        for (int s = 0; s < 4; ++s) {
          const int t = (s + 1) % 4;
          if (!connected && entry[s]) next[std::size_t(q[s])] = q[t];
          if (connected && !entry[s]) next[std::size_t(q[t])] = q[s];
        }
      }
    }

    std::array<bool, 12> used{};
    std::array<VertexIndex, 12> loop{};
    std::array<int, 12> loop_edge{};
    for (int start = 0; start < 12; ++start) {
      if (next[std::size_t(start)] < 0 || used[std::size_t(start)]) continue;
      int n = 0;
      int e = start;
      while (!used[std::size_t(e)]) {
        used[std::size_t(e)] = true;
        const auto& ab = ends[std::size_t(e)];
        loop_edge[std::size_t(n)] = e;
        loop[std::size_t(n++)] = edge_vertex(c, ab[0], ab[1], val);
        e = next[std::size_t(e)];
        if (e < 0) break;  // cannot happen: every crossed edge starts one segment
      }
      triangulate(loop.data(), loop_edge.data(), n);
    }
    return true;
  }

  /// Minimal-area triangulation of the loop (n ≤ 12), keeping its orientation. A
  /// diagonal between two points on one cube face is not allowed (the neighbouring cell
  /// could use the same edge: it would have four faces); when no triangulation avoids
  /// them, the loop is fanned around a new vertex at its centre, inside the cell.
  void triangulate(const VertexIndex* loop, const int* loop_edge, int n) {
    if (n < 3) return;
    if (n == 3) {
      mesh_.faces.push_back({loop[0], loop[1], loop[2]});
      return;
    }
    const auto& P = mesh_.vertices;
    double cost[12][12];
    int split[12][12];
    for (int len = 1; len < n; ++len)
      for (int i = 0; i + len < n; ++i) {
        const int j = i + len;
        if (len == 1) {
          cost[i][j] = 0;
          split[i][j] = -1;
          continue;
        }
        double best = std::numeric_limits<double>::infinity();
        int arg = i + 1;
        for (int k = i + 1; k < j; ++k) {
          if ((k - i > 1 && on_one_face(loop_edge[i], loop_edge[k])) ||
              (j - k > 1 && on_one_face(loop_edge[k], loop_edge[j])))
            continue;
          const double area = norm(cross(P[loop[k]] - P[loop[i]], P[loop[j]] - P[loop[i]]));
          const double total = cost[i][k] + cost[k][j] + area;
          if (total < best) {
            best = total;
            arg = k;
          }
        }
        cost[i][j] = best;
        split[i][j] = arg;
      }
    if (!std::isfinite(cost[0][n - 1])) {
      Vec3 centre{};
      for (int i = 0; i < n; ++i) centre += P[loop[i]];
      const VertexIndex m = VertexIndex(mesh_.vertices.size());
      mesh_.vertices.push_back(centre / double(n));
      for (int i = 0; i < n; ++i) mesh_.faces.push_back({loop[i], loop[(i + 1) % n], m});
      return;
    }
    emit(loop, split, 0, n - 1);
  }

  static bool on_one_face(int e1, int e2) { return (kEdgeFaces.mask[e1] & kEdgeFaces.mask[e2]) != 0; }

  void emit(const VertexIndex* loop, const int (*split)[12], int i, int j) {
    if (j - i < 2) return;
    const int k = split[i][j];
    mesh_.faces.push_back({loop[i], loop[k], loop[j]});
    emit(loop, split, i, k);
    emit(loop, split, k, j);
  }

  ScalarField& f_;
  const NarrowBandGrid& g_;
  std::uint64_t nodes_[3];
  std::size_t evaluations_ = 0;
  std::vector<CellIndex> candidates_;
  std::vector<std::uint64_t> keys_;
  std::vector<double> values_;
  std::unordered_map<std::uint64_t, VertexIndex> vertex_of_edge_;
  Mesh mesh_;
};

}  // namespace

ContourResult contour_narrow_band(ScalarField& f, const NarrowBandGrid& grid) {
  report_progress(grid.progress, "offset: distance field", 0.0);
  Contourer c(f, grid);
  ContourResult r = c.run();
  report_progress(grid.progress, "offset: surface", 1.0);
  return r;
}

}  // namespace coverit::detail
