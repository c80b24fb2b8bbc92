#pragma once
// The order of the tool's work: which item next and where to begin it. Travel (tool up)
// is minimised by nearest neighbour, then 2-opt and Or-opt moves on the sequence,
// alternating with a dynamic programme over each item's start points; precedence
// ("this item before that one": inner parts before the outline that holds them) is kept
// throughout. Forward-only order (roll-fed cutters) sweeps along the feed (+y) instead.
#include <cstddef>
#include <vector>

#include "devices/protocol/toolpath.hpp"

namespace coverit::devices {

enum class ItemKind {
  Closed,  ///< a loop: starts anywhere in `starts` and ends where it started
  Open,    ///< a polyline: starts[0]/ends[0] one way, starts[1]/ends[1] the other
  Fixed,   ///< one way only (a label's strokes): starts[0] -> ends[0]
};

struct OrderItem {
  ItemKind kind = ItemKind::Closed;
  std::vector<PointMm> starts;  ///< candidate start points (Closed: ends equal starts)
  std::vector<PointMm> ends;    ///< Open/Fixed: the end for each start
  double max_y = 0;             ///< furthest point along the feed (forward-only order), mm
  std::vector<std::size_t> after;  ///< items that must be done before this one
};

struct OrderOptions {
  PointMm home{0, 0};          ///< where the tool is before the first item, mm
  bool optimise = true;        ///< false: nearest neighbour only
  int rounds = 4;              ///< improvement rounds (2-opt + Or-opt, then start points)
  bool forward_only = false;   ///< roll-fed: never travel back against the feed more than max_back_mm
  double max_back_mm = 20;     ///< forward-only: largest back move of a travel, mm
};

struct OrderResult {
  std::vector<std::size_t> order;  ///< item indices in cutting order
  std::vector<std::size_t> start;  ///< per position in `order`: the chosen start index of that item
  double travel_mm = 0;            ///< tool-up length from home through every item
  /// Largest distance a travel ended behind the furthest y reached before it (forward-only
  /// measure; a part's own cut may span more, which no order can avoid).
  double max_back_mm = 0;
};

OrderResult order_items(const std::vector<OrderItem>& items, const OrderOptions& options = {});

/// Travel of a given order and start choice (home first, no return), mm.
double travel_length(const std::vector<OrderItem>& items, const std::vector<std::size_t>& order, const std::vector<std::size_t>& start,
                     PointMm home);

}  // namespace coverit::devices
