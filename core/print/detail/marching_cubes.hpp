#pragma once
// Narrow-band marching cubes on the zero level set of a Lipschitz field.
//
// The grid is refined as an octree from blocks of 16³ cells: a block whose centre value
// exceeds (in magnitude) Lipschitz × half its diagonal cannot hold the level set and is
// skipped, so the field is evaluated only near the surface. Inside each crossed cell
// the surface is built from its faces: every cube face contributes the segments that
// separate its solid corners (field < 0) from the others, an ambiguous face being
// decided by the bilinear saddle value (the decision depends only on the face, so the
// two cells sharing it agree); the segments chain into closed loops that are
// triangulated with minimal area. The result is closed, manifold and oriented with
// normals pointing away from the solid; vertices sit on grid edges, kept off the
// corners so that no triangle is degenerate.
#include <array>
#include <cstddef>

#include "core/common/progress.hpp"
#include "core/mesh/mesh.hpp"

namespace coverit::detail {

/// A scalar field; value() may keep state (e.g. query hints), hence non-const.
class ScalarField {
public:
  virtual ~ScalarField() = default;
  virtual double value(const Vec3& p) = 0;
};

struct NarrowBandGrid {
  Vec3 origin{};                  ///< position of node (0,0,0), mm
  double spacing = 1;             ///< cell edge, mm
  std::array<int, 3> cells{};     ///< cells per axis (the field is evaluated on cells+1 nodes)
  double lipschitz = 1;           ///< |f(x) − f(y)| ≤ lipschitz·|x − y|
  ProgressFn progress;
};

struct ContourResult {
  Mesh mesh;
  std::size_t evaluations = 0;    ///< field evaluations made
  std::size_t candidate_cells = 0;///< cells the octree could not rule out
  std::size_t crossed_cells = 0;  ///< cells with corners on both sides
};

ContourResult contour_narrow_band(ScalarField& f, const NarrowBandGrid& grid);

}  // namespace coverit::detail
