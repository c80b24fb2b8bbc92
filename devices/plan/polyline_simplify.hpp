#pragma once
// Small-segment merging: drops the points of a polyline that change its shape by less
// than a tolerance (Douglas-Peucker), so a cutter is not fed thousands of tiny moves that
// stall its planner. Corners (a turn sharper than keep_corner_deg) always stay.
#include "devices/protocol/toolpath.hpp"

namespace coverit::devices {

struct SimplifyOptions {
  double tolerance_mm = 0.02;     ///< largest distance of a dropped point from the result, mm
  double keep_corner_deg = 30;    ///< points turning the path more than this stay, degrees
};

/// Keeps the first and last point; a closed polyline (first == last) stays closed.
PolylineMm simplify_polyline(const PolylineMm& p, const SimplifyOptions& options = {});

/// Turn angle at p[i] between p[i-1]->p[i] and p[i]->p[i+1], radians in (-pi, pi]
/// (positive: left turn in a y-up frame).
double turn_angle(PointMm a, PointMm b, PointMm c);

}  // namespace coverit::devices
