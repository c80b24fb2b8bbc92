#pragma once
// Exact simplicity test of a closed 2D polygon: the coordinates are snapped to an integer
// grid (0.1 µm by default) and every predicate is evaluated exactly in 64-bit integers.
#include <cstddef>
#include <vector>

#include "core/common/vec2.hpp"

namespace coverit {

struct SimplicityOptions {
  /// Grid the coordinates are snapped to before the exact tests, mm. Coordinates must
  /// stay within ±1e9 grid steps (±100 m at the default).
  double grid_mm = 1e-4;
};

struct SimplicityReport {
  bool simple = true;
  /// Pairs of edges that cross or touch (other than neighbours at their shared corner),
  /// counting a repeated vertex or a fold-back of neighbours as one.
  std::size_t intersecting_pairs = 0;
  std::size_t first_edge = 0, second_edge = 0;  ///< the first such pair found (edge i = p[i]→p[i+1])
};

/// Whether the closed polygon p (p.back() connects to p.front()) is simple.
/// Fewer than 3 points is not simple.
SimplicityReport check_simple_polygon(const std::vector<Vec2>& p, const SimplicityOptions& = {});

}  // namespace coverit
