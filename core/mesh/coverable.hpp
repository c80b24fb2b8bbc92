#pragma once
// The line between "broken but coverable" and "nothing to cover": a mesh whose every
// face is degenerate (or that has none) is refused; everything else is worked on and
// its faults reported.
#include <string>

#include "core/common/error.hpp"
#include "core/mesh/validate.hpp"

namespace coverit {

/// Throws UserError naming `name` when the mesh has nothing that can be covered.
inline void require_coverable(const MeshReport& r, const std::string& name) {
  if (r.faces == 0) throw UserError(name, 0, "the mesh has no faces");
  if (r.degenerate_faces == r.faces)
    throw UserError(name, 0, "all " + std::to_string(r.faces) + " faces are degenerate (zero area): nothing to cover");
}

}  // namespace coverit
