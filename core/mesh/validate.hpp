#pragma once
// What is wrong with a mesh, measured: topology (components, boundaries, manifoldness,
// orientation, genus), geometry (degenerate faces, self-intersections) and size.
#include <cstddef>
#include <optional>
#include <vector>

#include "core/common/progress.hpp"
#include "core/mesh/mesh.hpp"

namespace coverit {

struct ValidateOptions {
  /// Test every pair of faces for intersection (CGAL box intersection + exact
  /// predicates). The slowest check; off gives self_intersections = nullopt.
  bool self_intersections = true;
  /// A face is degenerate when it repeats a vertex or when its area is below
  /// degenerate_relative_area × (its longest edge)² (collinear corners). Unitless.
  double degenerate_relative_area = 1e-12;
  ProgressFn progress;
};

struct MeshReport {
  std::size_t vertices = 0;
  std::size_t faces = 0;
  std::size_t edges = 0;                 ///< distinct undirected edges
  std::size_t components = 0;            ///< edge-connected components of faces
  std::size_t boundary_edges = 0;        ///< edges with one face
  std::size_t boundary_loops = 0;        ///< closed chains of boundary edges
  std::size_t non_manifold_edges = 0;    ///< edges with more than two faces
  std::size_t non_manifold_vertices = 0; ///< vertices whose faces form several fans
  std::size_t isolated_vertices = 0;     ///< vertices used by no face
  std::size_t degenerate_faces = 0;      ///< repeated index or zero area
  std::size_t duplicate_faces = 0;       ///< same vertex set as an earlier face
  /// Edges whose two faces traverse it in the same direction.
  std::size_t orientation_conflicts = 0;
  bool consistently_oriented = true;     ///< no conflicts
  bool orientable = true;                ///< a consistent orientation exists
  /// Pairs of faces that intersect other than in their shared vertex or edge.
  std::optional<std::size_t> self_intersections;
  bool closed = false;                   ///< no boundary edge (and at least one face)
  bool manifold = true;                  ///< no non-manifold edge or vertex
  /// Sum over components of the genus from Euler's formula χ = 2 − 2g − b;
  /// nullopt where it is not defined (non-manifold or non-orientable).
  std::optional<int> genus;
  BoundingBox bbox;                      ///< mm
  double area_mm2 = 0;
  /// Enclosed volume when closed, oriented and manifold, mm³.
  std::optional<double> volume_mm3;
};

MeshReport validate(const Mesh& m, const ValidateOptions& = {});

/// Pairs (i < j) of faces that intersect other than along a shared vertex or edge.
/// Uses exact predicates. `max_pairs` stops early (0 = no limit).
std::vector<std::pair<std::size_t, std::size_t>> self_intersecting_pairs(
    const Mesh& m, std::size_t max_pairs = 0, const ProgressFn& progress = {});

/// True when face f repeats a vertex or has (relatively) zero area.
bool is_degenerate_face(const Mesh& m, std::size_t f, double relative_area = 1e-12);

}  // namespace coverit
