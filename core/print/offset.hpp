#pragma once
// The inward offset of the print: the surface at distance t inside a closed model, so
// that the print covered with material t thick has the model's size.
//
// Method: the signed distance to the model (CGAL AABB tree, inside/outside from
// angle-weighted pseudo-normals) is evaluated on a grid only near the level set −t (an
// octree of blocks rules out the rest, the distance being 1-Lipschitz); marching cubes
// extracts the level set, each vertex is then moved onto the exact distance t along its
// closest-point direction, and the result is checked (closed, manifold, no
// self-intersection). The distance of the result to the model is measured by sampling.
//
// Thin parts (thinner than 2t) have no inside at distance t: they vanish from the
// print, and necks thinner than 2t pinch it into pieces. Both are reported: the input
// components that vanished or split, and the regions of the model's surface whose
// distance to the print exceeds thin_gap_factor·t (with where they are).
//
// Open meshes are refused (UserError): "inside" is not defined for them, and a
// thickened shell would not give the covered object its original size either.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "core/common/progress.hpp"
#include "core/mesh/mesh.hpp"
#include "core/mesh/validate.hpp"

namespace coverit {

struct OffsetOptions {
  /// The offset distance t: material thickness plus glue, mm. > 0.
  double thickness_mm = 3.0;
  /// Grid spacing, mm. 0 = automatic: t/2, clamped to [L/400, L/40] for the model's
  /// largest extent L, and to max_cells_per_axis.
  double voxel_mm = 0;
  /// Upper bound on the grid cells along any axis (memory and time guard). ≥ 8.
  int max_cells_per_axis = 1024;
  /// Move each vertex onto the exact distance t (along its closest-point direction).
  /// Reverted automatically around any self-intersection it would create (entirely if
  /// that does not clear them).
  bool project_vertices = true;
  /// Check the result for self-intersections (CGAL, exact predicates).
  bool check_self_intersections = true;
  /// Look for self-intersections of the input first; near them inside/outside is
  /// decided by ray parity instead of the (then unreliable) pseudo-normals.
  bool check_input_self_intersections = true;
  /// A point of the model farther than thin_gap_factor·t from the print is reported as
  /// part of a thin region (the material there has no print beneath it). Unitless, > 1.
  /// 2 leaves convex corners (√3·t) unreported.
  double thin_gap_factor = 2.0;
  /// Random sample points on the result (besides its vertices) to measure the
  /// deviation from distance t. 0 = vertices only.
  std::size_t deviation_samples = 20000;
  ProgressFn progress;
};

/// A region of the model's surface with no print within thin_gap_factor·t.
struct ThinRegion {
  Vec3 centroid{};            ///< area-weighted centre of the region, mm
  BoundingBox bbox;           ///< mm
  double area_mm2 = 0;        ///< model surface area of the region
  double max_gap_mm = 0;      ///< largest distance from the region to the print
  std::size_t vertices = 0;   ///< model vertices in the region
};

/// An input component that vanished (pieces = 0) or was pinched apart (pieces ≥ 2).
struct ComponentChange {
  std::size_t component = 0;  ///< index among the input's edge-connected components
  std::size_t faces = 0;      ///< its faces in the input
  BoundingBox bbox;           ///< its extent in the input, mm
  std::size_t pieces = 0;     ///< print components it became
};

struct OffsetDeviation {
  std::size_t samples = 0;        ///< points measured (vertices + random face points)
  double max_abs_mm = 0;          ///< max |distance to model − t|
  double mean_abs_mm = 0;
  double p99_abs_mm = 0;          ///< 99th percentile of |distance − t|
  double fraction_within_5pct = 0;///< share of samples with |distance − t| ≤ 0.05·t
};

struct OffsetResult {
  Mesh mesh;                      ///< the print surface, mm, outward oriented
  double thickness_mm = 0;
  double voxel_mm = 0;            ///< grid spacing used
  std::array<int, 3> grid_cells{};
  std::size_t field_evaluations = 0;
  MeshReport report;              ///< validation of the result
  OffsetDeviation deviation;
  std::size_t input_components = 0;
  std::size_t output_components = 0;
  std::vector<ComponentChange> vanished_or_split;
  std::vector<ThinRegion> thin_regions;  ///< largest first
  bool projected = false;         ///< vertices moved onto the exact distance
  std::vector<std::string> diagnostics;  ///< human-readable notes, one per line
  double time_ms = 0;
  bool ok() const { return report.closed && report.manifold && report.self_intersections.value_or(0) == 0 && !mesh.faces.empty(); }
};

/// Throws UserError for bad options (naming the field) and for open or non-manifold
/// input. A model that vanishes entirely gives an empty mesh and a diagnostic.
OffsetResult inward_offset(const Mesh& m, const OffsetOptions& = {});

/// Edge-connected components of faces: component id per face, and their number.
std::vector<std::size_t> face_components(const Mesh& m, std::size_t* count = nullptr);

}  // namespace coverit
