#pragma once
// A vector drawing in mm (y up), the common input of the SVG, DXF and PDF writers:
// named layers of polylines and texts.
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/vec2.hpp"

namespace coverit {

struct DrawPath {
  std::vector<Vec2> points;  ///< mm
  bool closed = true;
};

struct DrawText {
  Vec2 pos;                  ///< centre of the text, mm
  double height_mm = 3;      ///< cap height, mm
  double angle_rad = 0;      ///< baseline direction, counter-clockwise from +x
  std::string text;
};

struct DrawLayer {
  std::string name;          ///< "cut", "marking", "label"
  std::uint32_t rgb = 0;     ///< 0xRRGGBB for SVG/PDF
  int dxf_color = 7;         ///< AutoCAD colour index
  double stroke_mm = 0.2;    ///< line width in SVG/PDF, mm
  std::vector<DrawPath> paths;
  std::vector<DrawText> texts;
};

struct Drawing {
  double width_mm = 0, height_mm = 0;  ///< extent, origin at the bottom-left corner
  std::vector<DrawLayer> layers;
  DrawLayer* layer(const std::string& name);  ///< nullptr when absent
};

/// SVG 1.1, true size: width/height in mm, viewBox in mm, one Inkscape layer per layer.
std::string write_svg(const Drawing& d);
/// DXF R12 (AC1009): LAYER table, POLYLINE/VERTEX/SEQEND and TEXT entities, units mm.
std::string write_dxf(const Drawing& d);

struct PdfOptions {
  double page_width_mm = 210, page_height_mm = 297;  ///< A4 portrait (Letter: 215.9 × 279.4)
  double margin_mm = 10;          ///< unprinted border of each page, mm
  double overlap_mm = 10;         ///< what neighbouring tiles share, mm
  bool calibration_page = true;   ///< first page: a 50 mm square to check 1:1 printing
};
/// "a4" or "letter" (UserError otherwise).
PdfOptions pdf_page(const std::string& name);
/// PDF at 1:1 scale tiled onto pages (row by row from the top-left), each tile with
/// overlap marks and its row/column. Returns the file's bytes.
std::string write_pdf(const Drawing& d, const PdfOptions& o = {});
/// Number of tile pages write_pdf makes (columns, rows).
std::pair<int, int> pdf_tiles(const Drawing& d, const PdfOptions& o = {});

}  // namespace coverit
