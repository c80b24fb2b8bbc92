#pragma once
// Before nesting: patches laid out in rows (shelf packing) on a sheet of given width,
// as a Drawing with the layers "cut", "marking" and "label".
#include <vector>

#include "core/export/drawing.hpp"
#include "core/flatten/outline.hpp"

namespace coverit {

struct GridLayoutOptions {
  double sheet_width_mm = 500;   ///< rows wrap at this width, mm
  double gap_mm = 5;             ///< space between patches, mm
  double margin_mm = 5;          ///< border around everything, mm
  bool calibration_square = true;  ///< a 50 mm square on the marking layer (checks the scale)
};

struct PlacedPatch {
  int patch = -1;
  Vec2 offset;  ///< added to the patch's own coordinates, mm
};

struct GridLayout {
  Drawing drawing;
  std::vector<PlacedPatch> placements;
};

GridLayout grid_layout(const std::vector<PatchOutline>& outlines, const GridLayoutOptions& = {});

}  // namespace coverit
