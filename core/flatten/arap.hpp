#pragma once
// Our own local/global as-rigid-as-possible refinement of a disk chart's flattening
// (Liu et al. 2008), with optional target lengths on boundary edges so that the two
// sides of a seam can be made to agree.
//
// Energy: Σ_t A_t ‖J_t − R_t‖²_F + w Σ_e ‖(u_a − u_b) − ℓ_e d_e‖², where J_t is the
// Jacobian of the 3D→2D map on triangle t, R_t the closest rotation (local step, closed
// form in 2D), d_e the current direction of boundary edge e and ℓ_e its target length.
// The global step is one sparse linear system whose matrix never changes: it is factored
// once (Eigen sparse Cholesky, LDLᵀ) at construction and reused for every iteration and
// every later call of run(). The inner loop does not allocate.
#include <memory>
#include <vector>

#include "core/common/vec2.hpp"
#include "core/mesh/mesh.hpp"

namespace coverit {

struct ArapOptions {
  /// Weight of the boundary edge-length terms, unitless (a cotangent weight is ~1);
  /// 0 leaves the boundary free.
  double boundary_weight = 1.0;
  /// Per boundary edge (same order as given to the solver): its own weight, unitless,
  /// replacing boundary_weight; empty = boundary_weight for every edge. A seam phase uses
  /// a strong weight (~100) on seam edges so both sides reach the same target length.
  std::vector<double> edge_weights;
};

class ArapSolver {
public:
  /// xyz/faces: the chart (mm); boundary_edges: directed boundary edges (local
  /// vertices), whose target lengths start at their 3D lengths. Throws InternalError when
  /// the system cannot be factored (e.g. all triangles degenerate).
  ArapSolver(const std::vector<Vec3>& xyz, const std::vector<Triangle>& faces,
             const std::vector<std::array<VertexIndex, 2>>& boundary_edges, const ArapOptions& = {});
  ~ArapSolver();
  ArapSolver(ArapSolver&&) noexcept;
  ArapSolver& operator=(ArapSolver&&) noexcept;

  /// Target 2D length of each boundary edge (same order as given), mm.
  void set_boundary_targets(const std::vector<double>& lengths_mm);
  /// Runs up to `iterations` local/global steps from uv (updated in place), stopping
  /// early when the energy drops by less than `tolerance` (relative). Returns the
  /// iterations done.
  int run(std::vector<Vec2>& uv, int iterations, double tolerance = 1e-7);
  /// Energy at the last local step, mm².
  double energy() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coverit
