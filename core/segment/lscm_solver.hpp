#pragma once
// A fast plain LSCM for the segmentation's chart-level stretch check: the same energy,
// the same two pinned vertices and therefore the same flattening (up to rounding) as
// CGAL's LSCM_parameterizer_3 with its default Two_vertices_parameterizer_3 (the
// yardstick of chart_lscm.hpp), without building a halfedge mesh and with its buffers
// reused between calls.
//
// Energy: per triangle with local 2D corners z0, z1, z2 (z0 = 0, z1 on the x axis), the
// residual r = (z1 − z0)(U2 − U0) − (z2 − z0)(U1 − U0) of the complex flattened corners
// U; E = Σ |r|² (CGAL's rows, unweighted). Pins: the vertices with the lexicographically
// smallest and largest (u, v) when projected on the two longest axes of the chart's
// bounding box. The complex Hermitian normal system over the free vertices is solved by
// a sparse LDLᴴ (Eigen, AMD ordering): n unknowns instead of CGAL's 2n real ones.
#include <complex>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/mesh/mesh.hpp"
#include "core/segment/chart_lscm.hpp"

namespace coverit {

/// Holds the workspace (a solver's state); one per thread.
class LscmSolver {
public:
  LscmSolver();
  ~LscmSolver();
  LscmSolver(const LscmSolver&) = delete;
  LscmSolver& operator=(const LscmSolver&) = delete;

  /// LSCM of `chart` (vertices renumbered, as extract_chart makes). Fails (false, and
  /// `error` says why) when the faces are not one edge-connected, consistently oriented,
  /// edge-manifold surface with a border, or the system cannot be factorised; CGAL's
  /// LSCM refuses or degenerates on the same inputs.
  bool flatten(const Mesh& chart, std::vector<Uv>& uv, std::string& error);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coverit
