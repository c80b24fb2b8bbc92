#pragma once
// Cut input from a layout JSON (placed patches on sheets), in mm:
//   {"sheets": [{"width_mm": 300, "length_mm": 500,
//                "parts": [{"id": "p1", "polygon": [[x, y], [x, y], ...]}, ...]}, ...]}
// Each polygon is one outline; it is closed for cutting (the first point repeated at the
// end) unless it already ends where it starts. Parts are cut in file order.
#include <filesystem>
#include <string>
#include <vector>

#include "devices/protocol/toolpath.hpp"

namespace coverit::devices {

struct LayoutSheet {
  double width_mm = 0;
  double length_mm = 0;
  std::vector<std::string> part_ids;
  std::vector<PolylineMm> outlines;  ///< closed, one per part
};

/// Throws UserError("FILE: ...") naming the sheet and part of what it cannot read.
std::vector<LayoutSheet> read_layout(const std::filesystem::path& file);
std::vector<LayoutSheet> parse_layout(const std::string& text, const std::string& file);

}  // namespace coverit::devices
