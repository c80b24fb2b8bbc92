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

/// Where the nester put one outline: mirrored (x → −x) if asked, rotated about the
/// origin, then translated.
struct PatchTransform {
  int outline = -1;          ///< index into the outlines; −1: the 50 mm calibration square
  double rotation_deg = 0;   ///< counter-clockwise, degrees
  bool mirrored = false;
  Vec2 translation;          ///< mm
};

/// The drawing of nested outlines on a sheet width_mm × height_mm (everything of each
/// patch — cut, fold, notches, grain arrow, labels — moves with it).
GridLayout placed_layout(const std::vector<PatchOutline>& outlines, const std::vector<PatchTransform>& placed,
                         double width_mm, double height_mm);

}  // namespace coverit
