#pragma once
// The assembly sheet (PDF, cairo): page 1 shows the model from a few views, flat-shaded
// in the patch colours (a small software renderer: painter's sort for the drawing, a
// z-buffer to find where each patch is visible), with each patch's number on it. Then
// one page per assembly step: the patch in its colour, its number, its neighbours, and
// which of its seams meets which patch (seams drawn in the neighbour's colour).
// Each step page starts with the line "Step K of N: patch P", once per patch.
#include <string>

#include "core/flatten/flatten.hpp"
#include "core/guide/guide.hpp"

namespace coverit {

struct AssemblySheetOptions {
  double page_width_mm = 210, page_height_mm = 297;  ///< A4 portrait
  double margin_mm = 12;                             ///< unprinted border, mm
  std::string title = "Cover-it assembly";
  /// Up direction of the model for the views (unit not needed).
  Vec3 up{0, 1, 0};
  int zbuffer_px = 360;  ///< z-buffer resolution of each view (square), pixels
};

/// The PDF file's bytes.
std::string write_assembly_pdf(const Mesh& m, const FlattenResult& r, const Guide& g, const AssemblySheetOptions& o = {});

}  // namespace coverit
