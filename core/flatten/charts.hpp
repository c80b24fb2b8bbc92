#pragma once
// The input of flattening: a mesh cut into charts, one chart id per face (ids 0..K-1).
// Segmentation (core/segment) produces it; until then tests and benchmarks make their own.
//
// A chart to flatten must be a topological disk: one edge-connected, manifold piece with
// exactly one boundary loop and Euler characteristic 1. extract_chart() builds the chart's
// own small indexed mesh and says whether it is one.
#include <cstdint>
#include <string>
#include <vector>

#include "core/mesh/mesh.hpp"

namespace coverit {

/// A mesh and a chart id per face. The mesh is referenced, not owned: it must outlive
/// the Charts.
struct Charts {
  const Mesh& mesh;
  std::vector<int> face_chart;  ///< one id per face, 0..K-1
};

/// Throws UserError (naming `source`) when face_chart does not have one entry per face or
/// holds a negative id. Returns K = max id + 1. Ids that no face uses are allowed (empty
/// charts are skipped).
int check_charts(const Charts& c, const std::string& source = "charts");

/// One chart as a mesh of its own, with the way back to the global mesh.
struct ChartMesh {
  std::vector<Vec3> vertices;          ///< mm
  std::vector<Triangle> faces;         ///< local vertex indices
  std::vector<VertexIndex> to_global_vertex;  ///< local vertex -> mesh vertex
  std::vector<std::uint32_t> to_global_face;  ///< local face -> mesh face
  /// Boundary loops as local vertex indices, each in the faces' orientation
  /// (counter-clockwise around the chart seen from outside). A disk has one.
  std::vector<std::vector<VertexIndex>> boundary_loops;

  // Topology, as measured.
  std::size_t components = 0;          ///< edge-connected pieces
  std::size_t non_manifold_edges = 0;  ///< edges with > 2 faces or both faces in the same direction
  std::size_t non_manifold_vertices = 0;  ///< boundary vertices visited twice by the loops
  int euler = 0;                       ///< V − E + F
  bool is_disk() const {
    return components == 1 && non_manifold_edges == 0 && non_manifold_vertices == 0 &&
           boundary_loops.size() == 1 && euler == 1;
  }
  /// Why it is not a disk ("" when it is), e.g. "2 boundary loops (annulus)".
  std::string why_not_disk() const;
};

/// The chart made of `faces` (global face indices) of m.
ChartMesh extract_chart(const Mesh& m, const std::vector<std::uint32_t>& faces);

}  // namespace coverit
