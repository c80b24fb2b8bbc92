#pragma once
// Simple closed meshes built in code, for tests, benchmarks and calibration prints.
#include <cstddef>

#include "core/mesh/mesh.hpp"

namespace coverit {

/// Sphere of `radius_mm` about `centre`: an icosahedron subdivided `subdivisions`
/// times (20·4^s faces), vertices on the sphere, outward oriented.
Mesh icosphere(double radius_mm, int subdivisions, Vec3 centre = {});

/// Axis-aligned box [min, max] with `divisions` segments per edge (≥ 1), outward
/// oriented, 12·divisions² faces.
Mesh box_mesh(Vec3 min, Vec3 max, int divisions = 1);

}  // namespace coverit
