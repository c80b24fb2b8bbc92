#pragma once
// Welding: vertices closer than a tolerance become one vertex.
#include <cstddef>
#include <vector>

#include "core/mesh/mesh.hpp"

namespace coverit {

/// Merges vertices closer than `tolerance` (same unit as the mesh; 0 = bit-identical
/// positions only) into the first of them, remaps faces, drops unused positions.
/// Spatial hashing, O(n) expected. Returns the number of vertices merged away.
std::size_t weld_vertices(Mesh& m, double tolerance);

/// The map old vertex → new vertex that weld_vertices would apply, and the number of
/// distinct vertices; positions are not changed.
std::vector<VertexIndex> weld_map(const std::vector<Vec3>& positions, double tolerance,
                                  std::size_t* distinct = nullptr);

}  // namespace coverit
