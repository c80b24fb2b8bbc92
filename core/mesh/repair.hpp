#pragma once
// Repairs that cannot change what the user meant: weld coincident vertices, drop
// degenerate and duplicate faces, orient each component consistently (outward when
// closed), remove vertices no face uses. Each step is counted and described.
#include <cstddef>
#include <string>
#include <vector>

#include "core/mesh/mesh.hpp"
#include "core/mesh/weld.hpp"

namespace coverit {

struct RepairOptions {
  bool weld = true;                    ///< merge vertices closer than weld_tolerance_mm
  double weld_tolerance_mm = 1e-6;     ///< mm
  bool drop_degenerate = true;         ///< faces with a repeated vertex or zero area
  double degenerate_relative_area = 1e-12;  ///< see ValidateOptions
  bool drop_duplicates = true;         ///< faces with the same vertex set as an earlier one
  bool orient = true;                  ///< make neighbouring faces agree (per component)
  bool outward = true;                 ///< closed components: positive enclosed volume
  bool remove_isolated = true;         ///< vertices no face uses
};

struct RepairResult {
  Mesh mesh;
  std::size_t welded_vertices = 0;
  std::size_t dropped_degenerate = 0;
  std::size_t dropped_duplicates = 0;
  std::size_t flipped_faces = 0;
  std::size_t removed_isolated = 0;
  /// Components whose orientation could not be made consistent (non-orientable or
  /// non-manifold), left as they were.
  std::size_t unorientable_components = 0;
  std::vector<std::string> actions;    ///< one human-readable line per change made
  bool changed() const { return !actions.empty(); }
};

RepairResult repair(const Mesh& m, const RepairOptions& = {});

}  // namespace coverit
