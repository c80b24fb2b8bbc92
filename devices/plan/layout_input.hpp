#pragma once
// Cut input from a layout JSON (placed patches on sheets), in mm:
//   {"sheets": [{"width_mm": 300, "length_mm": 500,
//                "parts": [{"id": "p1", "polygon": [[x, y], [x, y], ...],
//                           "markings": [[[x, y], ...], ...],              (optional)
//                           "labels": [{"text": "3", "at": [x, y],          (optional)
//                                       "height_mm": 5, "rotation_deg": 0}]}, ...]}, ...]}
// Each polygon is one outline; it is closed for cutting (the first point repeated at the
// end) unless it already ends where it starts. Markings are open pen lines (seam notches,
// fold marks); labels are drawn as single-stroke text centred on `at`, the baseline turned
// by rotation_deg (clockwise, as SVG's rotate(): the sheet's y grows downwards like an SVG).
// read_layout_svg reads the same from a `coverit cover` layout.svg (layers cut, marking,
// label): each marking and label belongs to the outline that contains it.
#include <filesystem>
#include <string>
#include <vector>

#include "devices/protocol/toolpath.hpp"

namespace coverit::devices {

struct LayoutLabel {
  std::string text;
  PointMm at;                ///< centre of the text, mm
  double height_mm = 5;      ///< cap height, mm
  double rotation_deg = 0;   ///< baseline direction, degrees clockwise from +x (SVG rotate)
};

struct LayoutSheet {
  double width_mm = 0;
  double length_mm = 0;
  std::vector<std::string> part_ids;
  std::vector<PolylineMm> outlines;  ///< closed, one per part
  std::vector<std::vector<PolylineMm>> markings;  ///< per part (parallel to outlines): open pen lines
  std::vector<std::vector<LayoutLabel>> labels;   ///< per part: text to write
  /// Markings and labels that lie in no part (scale bars...): drawn with the pen too.
  std::vector<PolylineMm> loose_markings;
  std::vector<LayoutLabel> loose_labels;
};

/// Throws UserError("FILE: ...") naming the sheet and part of what it cannot read.
std::vector<LayoutSheet> read_layout(const std::filesystem::path& file);
std::vector<LayoutSheet> parse_layout(const std::string& text, const std::string& file);
/// A layout.svg as `coverit cover` writes it (one sheet; M/L/H/V/Z paths; <text>).
LayoutSheet read_layout_svg(const std::filesystem::path& file);
LayoutSheet parse_layout_svg(const std::string& text, const std::string& file);
/// True when the SVG text has Cover-it's layers (a <g id="cut">).
bool is_layout_svg(const std::string& text);

}  // namespace coverit::devices
