#include "core/flatten/arap.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <limits>

#include "core/common/error.hpp"

namespace coverit {

struct ArapSolver::Impl {
  struct Tri {
    std::array<VertexIndex, 3> v{};
    std::array<Vec2, 3> grad{};  // gradients of the hat functions in the triangle's own frame, 1/mm
    double area = 0;             // mm²
  };
  std::vector<Tri> tris;
  std::vector<std::array<VertexIndex, 2>> bedges;
  std::vector<double> targets;
  std::vector<double> w;  // weight per boundary edge
  double pin_w = 1;
  double reg = 0;
  VertexIndex pin = 0;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  Eigen::VectorXd bx, by, x, y;
  std::vector<std::array<double, 4>> rot;  // rotation per triangle (row-major 2×2)
  double last_energy = 0;
};

ArapSolver::ArapSolver(const std::vector<Vec3>& xyz, const std::vector<Triangle>& faces,
                       const std::vector<std::array<VertexIndex, 2>>& boundary_edges, const ArapOptions& o)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  const auto n = static_cast<Eigen::Index>(xyz.size());
  if (!o.edge_weights.empty() && o.edge_weights.size() != boundary_edges.size())
    throw InternalError("ARAP: edge weight count mismatch");
  s.w = o.edge_weights.empty() ? std::vector<double>(boundary_edges.size(), o.boundary_weight) : o.edge_weights;
  s.bedges = boundary_edges;
  s.targets.resize(boundary_edges.size());
  for (std::size_t i = 0; i < boundary_edges.size(); ++i)
    s.targets[i] = norm(xyz[boundary_edges[i][0]] - xyz[boundary_edges[i][1]]);
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(faces.size() * 9 + boundary_edges.size() * 4 + 1);
  double diag_sum = 0;
  for (const Triangle& t : faces) {
    const Vec3 a = xyz[t[0]], b = xyz[t[1]], c = xyz[t[2]];
    const Vec3 e1 = b - a, e2 = c - a;
    const Vec3 nrm = cross(e1, e2);
    const double twice = norm(nrm), l1 = norm(e1);
    if (!(twice > 1e-14 * (l1 * l1 + squared_norm(e2))) || !(l1 > 0)) continue;  // degenerate: no say
    const Vec3 ex = e1 / l1;
    const Vec3 ey = cross(nrm, e1) / (twice * l1);
    const Vec2 P[3] = {{0, 0}, {l1, 0}, {dot(e2, ex), dot(e2, ey)}};
    Impl::Tri tr;
    tr.v = t;
    tr.area = 0.5 * twice;
    for (int i = 0; i < 3; ++i) {
      // ∇φ_i = perp(P_k − P_j) / (2A), (i, j, k) counter-clockwise.
      const Vec2 d = P[(i + 2) % 3] - P[(i + 1) % 3];
      tr.grad[i] = Vec2{-d.y, d.x} / twice;
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double k = tr.area * dot(tr.grad[i], tr.grad[j]);
        trip.emplace_back(t[i], t[j], k);
        if (i == j) diag_sum += k;
      }
    s.tris.push_back(tr);
  }
  if (s.tris.empty()) throw InternalError("ARAP: chart has no non-degenerate triangle");
  for (std::size_t i = 0; i < boundary_edges.size(); ++i) {
    const auto& e = boundary_edges[i];
    const double w = s.w[i];
    if (!(w >= 0) || !std::isfinite(w)) throw InternalError("ARAP: boundary weight must be finite and >= 0");
    trip.emplace_back(e[0], e[0], w);
    trip.emplace_back(e[1], e[1], w);
    trip.emplace_back(e[0], e[1], -w);
    trip.emplace_back(e[1], e[0], -w);
  }
  s.pin = s.tris.front().v[0];
  s.pin_w = diag_sum / static_cast<double>(n);
  trip.emplace_back(s.pin, s.pin, s.pin_w);
  // A whisper of Tikhonov pull towards the current position keeps vertices that only
  // degenerate triangles touch from making the system singular.
  s.reg = 1e-9 * s.pin_w;
  for (Eigen::Index v = 0; v < n; ++v) trip.emplace_back(v, v, s.reg);
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(trip.begin(), trip.end());
  s.solver.compute(L);
  if (s.solver.info() != Eigen::Success) throw InternalError("ARAP: sparse Cholesky factorization failed");
  s.bx.resize(n);
  s.by.resize(n);
  s.x.resize(n);
  s.y.resize(n);
  s.rot.resize(s.tris.size());
}

ArapSolver::~ArapSolver() = default;
ArapSolver::ArapSolver(ArapSolver&&) noexcept = default;
ArapSolver& ArapSolver::operator=(ArapSolver&&) noexcept = default;

void ArapSolver::set_boundary_targets(const std::vector<double>& lengths_mm) {
  if (lengths_mm.size() != impl_->targets.size()) throw InternalError("ARAP: boundary target count mismatch");
  impl_->targets = lengths_mm;
}

double ArapSolver::energy() const { return impl_->last_energy; }

int ArapSolver::run(std::vector<Vec2>& uv, int iterations, double tolerance) {
  Impl& s = *impl_;
  double prev = std::numeric_limits<double>::infinity();
  int it = 0;
  for (; it < iterations; ++it) {
    // Local step: closest rotation to each triangle's Jacobian, and the energy.
    double energy = 0;
    s.bx.setZero();
    s.by.setZero();
    for (std::size_t t = 0; t < s.tris.size(); ++t) {
      const Impl::Tri& tr = s.tris[t];
      double j00 = 0, j01 = 0, j10 = 0, j11 = 0;
      for (int i = 0; i < 3; ++i) {
        const Vec2 u = uv[tr.v[i]];
        j00 += u.x * tr.grad[i].x;
        j01 += u.x * tr.grad[i].y;
        j10 += u.y * tr.grad[i].x;
        j11 += u.y * tr.grad[i].y;
      }
      const double ang = std::atan2(j10 - j01, j00 + j11);
      const double c = std::cos(ang), sn = std::sin(ang);
      s.rot[t] = {c, -sn, sn, c};
      energy += tr.area * ((j00 - c) * (j00 - c) + (j01 + sn) * (j01 + sn) + (j10 - sn) * (j10 - sn) +
                           (j11 - c) * (j11 - c));
      // Right-hand side: A_t R_t ∇φ_i for each corner.
      for (int i = 0; i < 3; ++i) {
        const Vec2 g = tr.grad[i];
        s.bx[tr.v[i]] += tr.area * (c * g.x - sn * g.y);
        s.by[tr.v[i]] += tr.area * (sn * g.x + c * g.y);
      }
    }
    for (std::size_t e = 0; e < s.bedges.size(); ++e) {
      const VertexIndex a = s.bedges[e][0], b = s.bedges[e][1];
      const Vec2 d = uv[a] - uv[b];
      const double len = norm(d);
      const Vec2 dir = len > 0 ? d / len : Vec2{1, 0};
      const Vec2 target = dir * s.targets[e];
      const double w = s.w[e];
      energy += w * ((d.x - target.x) * (d.x - target.x) + (d.y - target.y) * (d.y - target.y));
      s.bx[a] += w * target.x;
      s.by[a] += w * target.y;
      s.bx[b] -= w * target.x;
      s.by[b] -= w * target.y;
    }
    s.bx[s.pin] += s.pin_w * uv[s.pin].x;
    s.by[s.pin] += s.pin_w * uv[s.pin].y;
    for (std::size_t v = 0; v < uv.size(); ++v) {
      s.bx[static_cast<Eigen::Index>(v)] += s.reg * uv[v].x;
      s.by[static_cast<Eigen::Index>(v)] += s.reg * uv[v].y;
    }
    s.last_energy = energy;
    if (prev - energy < tolerance * prev && it > 0) break;
    prev = energy;
    // Global step: one back-substitution per coordinate with the fixed factorization.
    s.x = s.solver.solve(s.bx);
    s.y = s.solver.solve(s.by);
    for (std::size_t v = 0; v < uv.size(); ++v) uv[v] = {s.x[static_cast<Eigen::Index>(v)], s.y[static_cast<Eigen::Index>(v)]};
  }
  return it;
}

}  // namespace coverit
