#pragma once
// Simplification of the print model, as in Cover-it: vertices are removed in order of a
// cost that is small where the surface is flat (low Gaussian curvature, measured as the
// angle defect) and the vertex's triangles are small; each hole is refilled by a
// constrained Delaunay triangulation of the removed vertex's link polygon in its
// projection plane (own ear clipping + Lawson flips; the polygon is the only
// constraint). A removal is accepted only when the polygon projects to a simple polygon,
// no new triangle turns away from the plane or folds onto its neighbours, and no new
// edge already exists (which would make it non-manifold). Boundary vertices, vertices on
// non-manifold edges and the vertices of hard edges are never removed, so the boundary
// and the hard edges stay exactly as they are.
//
// simplify_edge_collapse() is CGAL's edge-collapse simplification (Lindstrom-Turk), the
// baseline to compare with.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "core/common/progress.hpp"
#include "core/mesh/mesh.hpp"
#include "core/mesh/validate.hpp"
#include "core/print/hausdorff.hpp"

namespace coverit {

struct SimplifyOptions {
  /// Stop when the mesh has at most this many faces. 0 = no face target (then
  /// max_hausdorff_mm must be set).
  std::size_t target_faces = 0;
  /// Never remove a vertex when a removed input vertex would end up farther than this
  /// from the simplified surface, mm (each face carries the removed vertices nearest to
  /// it; a removal re-measures those of its fan). 0 = no bound.
  double max_hausdorff_mm = 0;
  /// Cost = incident area × (|angle defect| + flat_weight): the weight (radians) orders
  /// flat regions by area and keeps curved ones longer. ≥ 0.
  double flat_weight = 0.02;
  /// Adds height_weight × (height of the vertex over its ring's plane + the error its
  /// faces already carry) × √(incident area) to the cost, so that saddles (zero angle
  /// defect, yet curved) and already simplified regions are removed later. Unitless,
  /// ≥ 0; 0 = the paper's cost alone.
  double height_weight = 1.0;
  /// Largest angle between a new triangle's normal and the hole's projection normal,
  /// degrees, in (0, 90).
  double max_normal_deviation_deg = 45;
  /// Edges kept as they are (seams, creases): both end vertices are never removed.
  std::vector<std::array<VertexIndex, 2>> hard_edges;
  /// Measure the Hausdorff distance to the input (sampled, both directions).
  bool measure_hausdorff = true;
  HausdorffOptions hausdorff;
  /// Check the result for self-intersections (CGAL, exact predicates).
  bool check_self_intersections = true;
  ProgressFn progress;
};

struct SimplifyResult {
  Mesh mesh;                        ///< mm
  std::size_t input_faces = 0;
  std::size_t removed_vertices = 0;
  std::size_t rejected_removals = 0;  ///< removals refused by a check
  bool reached_target = false;      ///< target_faces reached (or no target)
  double estimated_error_mm = 0;    ///< largest distance of a removed input vertex to the result, mm
  HausdorffResult hausdorff;        ///< measured (if measure_hausdorff)
  MeshReport report;                ///< validation of the result
  double time_ms = 0;               ///< simplification alone
  double measure_ms = 0;            ///< Hausdorff and validation
  std::vector<std::string> diagnostics;
};

/// Throws UserError for bad options (naming the field).
SimplifyResult simplify(const Mesh& m, const SimplifyOptions& = {});

struct EdgeCollapseOptions {
  std::size_t target_faces = 1000;  ///< stop at this many faces (≥ 1)
  bool measure_hausdorff = true;
  HausdorffOptions hausdorff;
  bool check_self_intersections = true;
};

/// CGAL Surface_mesh_simplification (edge collapse, Lindstrom-Turk cost and placement,
/// boundary edges constrained). Requires a manifold, oriented mesh (UserError if not).
SimplifyResult simplify_edge_collapse(const Mesh& m, const EdgeCollapseOptions& = {});

}  // namespace coverit
