#pragma once
// CGAL's parameterizations of one disk chart, behind plain types (CGAL stays in the .cpp
// files): LSCM starts our own ARAP (arap.hpp); CGAL's ARAP is the baseline that the
// benchmark compares against. Results are in the parameterizers' own scale (not mm).
#include <string>
#include <vector>

#include "core/common/vec2.hpp"
#include "core/mesh/mesh.hpp"

namespace coverit {

struct CgalParamResult {
  bool ok = false;
  std::string error;     ///< why not, when !ok
  std::vector<Vec2> uv;  ///< one per vertex (empty when !ok)
};

/// Least squares conformal map (Lévy et al. 2002), two pinned vertices (CGAL
/// Surface_mesh_parameterization::LSCM_parameterizer_3). The chart must be a disk.
CgalParamResult cgal_lscm(const std::vector<Vec3>& xyz, const std::vector<Triangle>& faces);

/// CGAL's as-rigid-as-possible parameterization (ARAP_parameterizer_3, λ = 1000:
/// nearly pure ARAP), LSCM-initialised. The chart must be a disk.
CgalParamResult cgal_arap(const std::vector<Vec3>& xyz, const std::vector<Triangle>& faces, int iterations = 50);

}  // namespace coverit
