// Fast LSCM (see lscm_solver.hpp). Eigen only; no CGAL in this file.
#include "core/segment/lscm_solver.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>

namespace coverit {

namespace {
using Complex = std::complex<double>;
using SpMat = Eigen::SparseMatrix<Complex, Eigen::ColMajor, int>;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
}  // namespace

struct LscmSolver::Impl {
  // Edges bucketed at their smaller vertex: (other vertex, half-edge 3f+k).
  std::vector<std::uint32_t> bucket_start, bucket_fill;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> bucket;
  std::vector<std::uint32_t> edge_of_he;   // undirected edge per half-edge
  std::vector<std::uint32_t> edge_slot;    // value slot per edge (kNone: a pinned end)
  std::vector<std::uint32_t> diag_slot;    // value slot per vertex (kNone: pinned)
  std::vector<std::uint32_t> free_index;   // unknown per vertex (kNone: pinned)
  std::vector<std::uint32_t> parent;       // union-find over faces
  std::vector<std::uint32_t> column_rows;  // scratch: rows of one column
  SpMat matrix;
  Eigen::VectorXcd rhs, solution;
  Eigen::SimplicialLDLT<SpMat, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt;

  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
};

LscmSolver::LscmSolver() : impl_(std::make_unique<Impl>()) {}
LscmSolver::~LscmSolver() = default;

bool LscmSolver::flatten(const Mesh& chart, std::vector<Uv>& uv, std::string& error) {
  Impl& w = *impl_;
  const std::size_t nv = chart.vertices.size(), nf = chart.faces.size();
  if (nf == 0 || nv < 3) {
    error = "chart is empty";
    return false;
  }
  for (const Triangle& t : chart.faces)
    for (VertexIndex v : t)
      if (v >= nv) {
        error = "chart face refers to a missing vertex";
        return false;
      }

  // --- Edges: bucket each half-edge at its smaller vertex, group equal edges. ----------
  w.bucket_start.assign(nv + 1, 0);
  for (const Triangle& t : chart.faces)
    for (int k = 0; k < 3; ++k) ++w.bucket_start[std::min(t[k], t[(k + 1) % 3]) + 1];
  for (std::size_t v = 0; v < nv; ++v) w.bucket_start[v + 1] += w.bucket_start[v];
  w.bucket.resize(3 * nf);
  w.bucket_fill.assign(w.bucket_start.begin(), w.bucket_start.end() - 1);
  for (std::uint32_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const VertexIndex a = chart.faces[f][k], b = chart.faces[f][(k + 1) % 3];
      if (a == b) {
        error = "chart has a face with a repeated vertex";
        return false;
      }
      w.bucket[w.bucket_fill[std::min(a, b)]++] = {std::max(a, b), 3 * f + static_cast<std::uint32_t>(k)};
    }
  w.edge_of_he.assign(3 * nf, kNone);
  w.parent.resize(nf);
  for (std::uint32_t f = 0; f < nf; ++f) w.parent[f] = f;
  std::size_t border_edges = 0;
  std::uint32_t edges = 0;
  for (std::size_t a = 0; a < nv; ++a) {
    const auto first = w.bucket.begin() + w.bucket_start[a], last = w.bucket.begin() + w.bucket_start[a + 1];
    std::sort(first, last);  // a few entries: by other vertex, then half-edge
    for (auto it = first; it != last;) {
      auto end = it;
      while (end != last && end->first == it->first) ++end;
      const std::size_t count = static_cast<std::size_t>(end - it);
      if (count > 2) {
        error = "chart is not a manifold surface (an edge with more than two faces)";
        return false;
      }
      if (count == 1) ++border_edges;
      else {
        // The two faces must run along the edge in opposite directions.
        const Triangle& t0 = chart.faces[it->second / 3];
        const Triangle& t1 = chart.faces[(it + 1)->second / 3];
        if (t0[it->second % 3] == t1[(it + 1)->second % 3]) {
          error = "chart is not consistently oriented";
          return false;
        }
        const std::uint32_t r0 = w.find(it->second / 3), r1 = w.find((it + 1)->second / 3);
        if (r0 != r1) w.parent[r0] = r1;
      }
      for (auto j = it; j != end; ++j) w.edge_of_he[j->second] = edges;
      ++edges;
      it = end;
    }
  }
  if (border_edges == 0) {
    error = "chart has no border";
    return false;
  }
  const std::uint32_t root = w.find(0);
  for (std::uint32_t f = 1; f < nf; ++f)
    if (w.find(f) != root) {
      error = "chart is not connected";
      return false;
    }

  // --- Pins: extremes along the two longest bounding-box axes. --------------------------
  double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  double hi[3] = {-lo[0], -lo[1], -lo[2]};
  for (const Vec3& p : chart.vertices) {
    const double c[3] = {p.x, p.y, p.z};
    for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], c[i]), hi[i] = std::max(hi[i], c[i]);
  }
  const double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
  int a1, a2;  // longest, second longest (ties resolved as CGAL's Two_vertices_parameterizer_3)
  if (dx < dy && dx < dz) a1 = dy > dz ? 1 : 2, a2 = dy > dz ? 2 : 1;
  else if (dy < dx && dy < dz) a1 = dx > dz ? 0 : 2, a2 = dx > dz ? 2 : 0;
  else a1 = dx > dy ? 0 : 1, a2 = dx > dy ? 1 : 0;
  if (!(hi[a1] > lo[a1]) || !(hi[a2] > lo[a2])) {
    error = "chart is degenerate (flat bounding box)";
    return false;
  }
  std::uint32_t pmin = 0, pmax = 0;
  double umin = std::numeric_limits<double>::infinity(), vmin = umin, umax = -umin, vmax = -umin;
  for (std::uint32_t v = 0; v < nv; ++v) {
    const double c[3] = {chart.vertices[v].x, chart.vertices[v].y, chart.vertices[v].z};
    const double u = (c[a1] - lo[a1]) / (hi[a1] - lo[a1]), vv = (c[a2] - lo[a2]) / (hi[a2] - lo[a2]);
    if (u < umin || (u == umin && vv < vmin)) pmin = v, umin = u, vmin = vv;
    if (u > umax || (u == umax && vv > vmax)) pmax = v, umax = u, vmax = vv;
  }
  if (pmin == pmax) {
    error = "chart is degenerate (one pinned vertex)";
    return false;
  }
  const Complex pin_min(umin, vmin), pin_max(umax, vmax);

  // --- Sparse structure of the lower triangle over the free vertices. -------------------
  w.free_index.assign(nv, kNone);
  std::uint32_t n = 0;
  for (std::uint32_t v = 0; v < nv; ++v)
    if (v != pmin && v != pmax) w.free_index[v] = n++;
  w.edge_slot.assign(edges, kNone);
  w.diag_slot.assign(nv, kNone);
  w.matrix.resize(n, n);
  std::size_t nnz = 0;
  for (std::uint32_t a = 0; a < nv; ++a) {
    if (w.free_index[a] == kNone) continue;
    ++nnz;
    for (std::uint32_t j = w.bucket_start[a]; j < w.bucket_start[a + 1]; ++j)
      if (w.free_index[w.bucket[j].first] != kNone && (j == w.bucket_start[a] || w.bucket[j].first != w.bucket[j - 1].first))
        ++nnz;
  }
  w.matrix.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  int* outer = w.matrix.outerIndexPtr();
  int* inner = w.matrix.innerIndexPtr();
  Complex* value = w.matrix.valuePtr();
  std::size_t slot = 0;
  for (std::uint32_t a = 0; a < nv; ++a) {
    const std::uint32_t c = w.free_index[a];
    if (c == kNone) continue;
    outer[c] = static_cast<int>(slot);
    w.diag_slot[a] = static_cast<std::uint32_t>(slot);
    inner[slot++] = static_cast<int>(c);
    for (std::uint32_t j = w.bucket_start[a]; j < w.bucket_start[a + 1]; ++j) {
      const std::uint32_t b = w.bucket[j].first;
      if (w.free_index[b] == kNone || (j != w.bucket_start[a] && b == w.bucket[j - 1].first)) continue;
      w.edge_slot[w.edge_of_he[w.bucket[j].second]] = static_cast<std::uint32_t>(slot);
      inner[slot++] = static_cast<int>(w.free_index[b]);  // ascending: free numbering keeps order
    }
  }
  outer[n] = static_cast<int>(slot);
  std::fill(value, value + nnz, Complex(0, 0));
  w.rhs.setZero(n);

  // --- Assembly: A = Σ_T w̄ wᵀ with r_T = Σ_j w_j U_j. ------------------------------------
  const auto pinned_value = [&](std::uint32_t v) { return v == pmin ? pin_min : pin_max; };
  for (std::uint32_t f = 0; f < nf; ++f) {
    const Triangle& t = chart.faces[f];
    const Vec3 &p0 = chart.vertices[t[0]], &p1 = chart.vertices[t[1]], &p2 = chart.vertices[t[2]];
    // Local orthonormal frame: x along p0→p1, y in the triangle's plane.
    Vec3 X = p1 - p0;
    const double xn = norm(X);
    if (xn != 0) X = X / xn;
    Vec3 Z = cross(X, p2 - p0);
    const double zn = norm(Z);
    if (zn != 0) Z = Z / zn;
    const Vec3 Y = cross(Z, X);
    const double a = xn, c = dot(p2 - p0, X), d = dot(p2 - p0, Y);
    const Complex wc[3] = {Complex(c - a, d), Complex(-c, -d), Complex(a, 0)};
    for (int j = 0; j < 3; ++j)
      if (w.diag_slot[t[j]] != kNone) value[w.diag_slot[t[j]]] += std::norm(wc[j]);
    for (int k = 0; k < 3; ++k) {
      const int j0 = k, j1 = (k + 1) % 3;
      const VertexIndex v0 = t[j0], v1 = t[j1];
      const bool f0 = w.free_index[v0] != kNone, f1 = w.free_index[v1] != kNone;
      if (f0 && f1) {
        const int row = v0 > v1 ? j0 : j1, col = v0 > v1 ? j1 : j0;
        value[w.edge_slot[w.edge_of_he[3 * f + k]]] += std::conj(wc[row]) * wc[col];
      } else if (f0) {
        w.rhs[w.free_index[v0]] -= std::conj(wc[j0]) * wc[j1] * pinned_value(v1);
      } else if (f1) {
        w.rhs[w.free_index[v1]] -= std::conj(wc[j1]) * wc[j0] * pinned_value(v0);
      }
    }
  }

  if (n > 0) {
    w.ldlt.compute(w.matrix);
    if (w.ldlt.info() != Eigen::Success) {
      error = "LSCM system cannot be factorised";
      return false;
    }
    w.solution = w.ldlt.solve(w.rhs);
    if (w.ldlt.info() != Eigen::Success || !w.solution.allFinite()) {
      error = "LSCM system cannot be solved";
      return false;
    }
  }
  uv.resize(nv);
  for (std::uint32_t v = 0; v < nv; ++v) {
    const Complex z = w.free_index[v] == kNone ? pinned_value(v) : w.solution[w.free_index[v]];
    uv[v] = {z.real(), z.imag()};
  }
  return true;
}

}  // namespace coverit
