#pragma once
// What segmentation needs of a mesh, computed once and reused by every re-run: face
// normals, areas, centroids, the face adjacency across edges, edge lengths and the
// per-vertex angle defect. Built from a Mesh in O(F log F); re-segmenting after moving a
// seed or a seam starts from this structure and never rebuilds it.
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/mesh/mesh.hpp"

namespace coverit {

/// No face across this edge (mesh boundary, or an edge with more than two faces).
inline constexpr std::uint32_t kNoFace = std::numeric_limits<std::uint32_t>::max();

struct FaceGraph {
  /// Unit normal per face ((0,0,0) for a degenerate face).
  std::vector<Vec3> normal;
  /// Area per face, mm².
  std::vector<double> area;
  /// Centroid per face, mm.
  std::vector<Vec3> centroid;
  /// neighbour[f][k]: the face across edge k of f (corner k → corner k+1), or kNoFace.
  std::vector<std::array<std::uint32_t, 3>> neighbour;
  /// Length of edge k of face f, mm.
  std::vector<std::array<double, 3>> edge_length;
  /// Distance between the centroids of f and neighbour[f][k], mm (0 when none).
  std::vector<std::array<double, 3>> centroid_distance;
  /// Angle defect 2π − Σ corner angles per vertex (boundary vertices: 0), radians.
  std::vector<double> angle_defect;
  double total_area_mm2 = 0;
  std::size_t boundary_edges = 0;      ///< edges with one face
  std::size_t non_manifold_edges = 0;  ///< edges with more than two faces (treated as cut)
  std::size_t components = 0;          ///< edge-connected components of faces

  std::size_t num_faces() const { return area.size(); }
};

FaceGraph build_face_graph(const Mesh& m);

/// The angle between the normals of f and neighbour[f][k], degrees (0 when none).
double dihedral_deg(const FaceGraph& g, std::uint32_t f, int k);

}  // namespace coverit
