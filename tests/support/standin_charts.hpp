#pragma once
// STAND-IN charts for tests and benchmarks until segmentation (core/segment) lands:
// simple rule-cut primitives and a crude region growing by normal deviation. Not product
// code; replace with segment() once it exists.
#include <vector>

#include "core/mesh/mesh.hpp"

namespace coverit::standin {

/// Crude segmentation: grows each chart from the lowest-index unassigned face while the
/// face normal stays within max_angle_deg of the seed's normal. Chart ids 0..K-1.
std::vector<int> charts_by_normal(const Mesh& m, double max_angle_deg = 40);

/// Open cylinder side (no caps), radius r, height h (mm), axis z, outward.
Mesh open_cylinder(double r, double h, int segments, int rings);
/// The cylinder side cut into two halves by x ≥ 0 / x < 0 (face centroid): chart ids 0/1.
std::vector<int> cylinder_halves(const Mesh& cyl);
/// Closed cylinder: side, bottom cap, top cap; charts() gives 0 = side, 1 = bottom, 2 = top.
Mesh closed_cylinder(double r, double h, int segments, int rings);
std::vector<int> closed_cylinder_charts(const Mesh& m);
/// Open cone side (apex at z = h, base circle radius r at z = 0, no base), outward. A disk.
Mesh open_cone(double r, double h, int segments, int rings);
/// Upper hemisphere of radius r (boundary at the equator), outward. A disk.
Mesh hemisphere(double r, int segments, int rings);
/// Closed UV sphere of radius r, outward; sphere_octants() charts it by the signs of x, y, z.
Mesh sphere(double r, int segments, int rings);
std::vector<int> sphere_octants(const Mesh& m);
/// Chart per cube side: the dominant axis and sign of each face normal (ids 0..5).
std::vector<int> charts_by_axis(const Mesh& m);

}  // namespace coverit::standin
