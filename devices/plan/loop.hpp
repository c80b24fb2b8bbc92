#pragma once
// Closed outlines as one continuous cut: started at a corner (so the start and end meet
// where the eye expects an edge anyway), optionally led in along the first edge's
// extension from outside, run `passes` times without lifting, and overcut past the start
// so the loop closes without a nick.
#include <vector>

#include "devices/protocol/toolpath.hpp"

namespace coverit::devices {

struct LoopOptions {
  int passes = 1;           ///< times round the outline, tool down throughout, [1, 20]
  double overcut_mm = 1.0;  ///< length cut again past the start after the last pass, mm
  double lead_in_mm = 0;    ///< the cut starts this far before the start corner on the first edge's extension, mm
};

/// Vertex indices of a closed polyline (first == last) where it turns more than
/// corner_deg; convex_only keeps the corners whose outside is the lead-in side. Empty
/// when there are none (a smooth loop): any vertex will do then.
std::vector<std::size_t> loop_corners(const PolylineMm& closed, double corner_deg, bool convex_only);

/// The cut path of a closed polyline started at vertex `start`.
PolylineMm loop_cut_path(const PolylineMm& closed, std::size_t start, const LoopOptions& options = {});

/// Perimeter of a polyline, mm.
double polyline_length(const PolylineMm& p);

}  // namespace coverit::devices
