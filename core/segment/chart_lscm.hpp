#pragma once
// A plain flattener for judging segmentations: CGAL LSCM (two fixed border vertices) per
// chart, and Sander et al.'s stretch measures of the result. The real flattener of the
// pipeline lives in core/flatten; this one is the yardstick the benchmark uses.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/progress.hpp"
#include "core/mesh/mesh.hpp"

namespace coverit {

using Uv = std::array<double, 2>;

/// The faces of one chart as a mesh of their own (vertices renumbered), with the map back.
struct ChartMesh {
  Mesh mesh;
  std::vector<std::uint32_t> faces;  ///< original face per chart face
};
ChartMesh extract_chart(const Mesh& m, const std::vector<std::uint32_t>& chart_of_face, std::uint32_t chart);

/// LSCM of a chart that is a topological disk. Returns false (and says why) when CGAL
/// cannot: not a disk, non-manifold, solver failure.
bool lscm_flatten(const Mesh& chart, std::vector<Uv>& uv, std::string& error);

struct StretchStats {
  double area_3d_mm2 = 0;
  double area_2d = 0;         ///< in the flattening's own units
  double l2 = 1;              ///< Sander L2 stretch, normalised so that 1 is isometric
  double linf = 1;            ///< largest singular value over the triangles, normalised
  std::size_t flipped = 0;    ///< triangles whose 2D orientation opposes the majority (or degenerate)
};
/// Stretch of a flattening of `chart` (uv per vertex). The flattening is scaled so that
/// its area equals the 3D area first (Sander et al. 2001).
StretchStats stretch(const Mesh& chart, const std::vector<Uv>& uv);

struct ChartFlattening {
  std::uint32_t chart = 0;
  StretchStats stats;
  bool ok = false;
  std::string error;
};
struct LscmEvaluation {
  std::vector<ChartFlattening> charts;
  double l2 = 1;                ///< sqrt(Σ A_c·L2_c² / Σ A_c) over flattened charts
  double linf = 1;              ///< largest over charts
  std::size_t flipped = 0;      ///< total flipped triangles
  std::size_t charts_with_flips = 0;
  std::size_t failed = 0;       ///< charts LSCM could not flatten
  double time_ms = 0;
};
/// LSCM of every chart and the stretch figures.
LscmEvaluation evaluate_lscm(const Mesh& m, const std::vector<std::uint32_t>& chart_of_face, std::size_t num_charts,
                             const ProgressFn& progress = {});

}  // namespace coverit
