#include <cairo-pdf.h>
#include <cairo.h>

#include <cmath>
#include <string>

#include "core/common/error.hpp"
#include "core/export/drawing.hpp"

namespace coverit {

PdfOptions pdf_page(const std::string& name) {
  PdfOptions o;
  if (name == "a4") return o;
  if (name == "letter") {
    o.page_width_mm = 215.9;
    o.page_height_mm = 279.4;
    return o;
  }
  throw UserError("unknown page size '" + name + "' (a4, letter)");
}

namespace {
cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}
void set_rgb(cairo_t* cr, std::uint32_t rgb) {
  cairo_set_source_rgb(cr, ((rgb >> 16) & 0xFF) / 255.0, ((rgb >> 8) & 0xFF) / 255.0, (rgb & 0xFF) / 255.0);
}
void text_centered(cairo_t* cr, double x, double y, double h, double angle, const std::string& s) {
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, -angle);
  cairo_set_font_size(cr, h * 1.4);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_move_to(cr, -e.x_bearing - 0.5 * e.width, -e.y_bearing - 0.5 * e.height);
  cairo_show_text(cr, s.c_str());
  cairo_restore(cr);
}
// Draws the drawing in page mm (y down), its top-left at (0,0).
void draw(cairo_t* cr, const Drawing& d) {
  for (const DrawLayer& l : d.layers) {
    set_rgb(cr, l.rgb);
    cairo_set_line_width(cr, l.stroke_mm);
    for (const DrawPath& p : l.paths) {
      for (std::size_t i = 0; i < p.points.size(); ++i) {
        const double x = p.points[i].x, y = d.height_mm - p.points[i].y;
        if (i == 0) cairo_move_to(cr, x, y);
        else cairo_line_to(cr, x, y);
      }
      if (p.closed) cairo_close_path(cr);
      cairo_stroke(cr);
    }
    for (const DrawText& t : l.texts) text_centered(cr, t.pos.x, d.height_mm - t.pos.y, t.height_mm, t.angle_rad, t.text);
  }
}
}  // namespace

std::pair<int, int> pdf_tiles(const Drawing& d, const PdfOptions& o) {
  const double pw = o.page_width_mm - 2 * o.margin_mm, ph = o.page_height_mm - 2 * o.margin_mm;
  const double sx = pw - o.overlap_mm, sy = ph - o.overlap_mm;
  if (!(sx > 0 && sy > 0)) throw UserError("PDF page too small for its margins and overlap");
  const int cols = std::max(1, static_cast<int>(std::ceil((d.width_mm - o.overlap_mm) / sx - 1e-9)));
  const int rows = std::max(1, static_cast<int>(std::ceil((d.height_mm - o.overlap_mm) / sy - 1e-9)));
  return {cols, rows};
}

std::string write_pdf(const Drawing& d, const PdfOptions& o) {
  constexpr double pt_per_mm = 72.0 / 25.4;
  std::string out;
  cairo_surface_t* surf =
      cairo_pdf_surface_create_for_stream(append, &out, o.page_width_mm * pt_per_mm, o.page_height_mm * pt_per_mm);
  cairo_t* cr = cairo_create(surf);
  cairo_scale(cr, pt_per_mm, pt_per_mm);  // user units: mm
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  const auto [cols, rows] = pdf_tiles(d, o);
  const double pw = o.page_width_mm - 2 * o.margin_mm, ph = o.page_height_mm - 2 * o.margin_mm;
  const double sx = pw - o.overlap_mm, sy = ph - o.overlap_mm;
  if (o.calibration_page) {
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 0.3);
    cairo_rectangle(cr, o.margin_mm + 20, o.margin_mm + 40, 50, 50);
    cairo_stroke(cr);
    cairo_set_font_size(cr, 5);
    cairo_move_to(cr, o.margin_mm, o.margin_mm + 10);
    cairo_show_text(cr, "Cover-it patterns: print at 100 % (actual size), no fit-to-page.");
    cairo_move_to(cr, o.margin_mm, o.margin_mm + 20);
    cairo_show_text(cr, "The square below must measure 50 mm x 50 mm.");
    cairo_move_to(cr, o.margin_mm, o.margin_mm + 30);
    const std::string tiles = std::to_string(cols) + " x " + std::to_string(rows) +
                              " tiles; glue them so the crosses of neighbouring tiles coincide.";
    cairo_show_text(cr, tiles.c_str());
    cairo_show_page(cr);
  }
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double x0 = c * sx, y0 = r * sy;  // tile origin in drawing (y-down) mm
      cairo_save(cr);
      cairo_rectangle(cr, o.margin_mm, o.margin_mm, pw, ph);
      cairo_clip(cr);
      cairo_translate(cr, o.margin_mm - x0, o.margin_mm - y0);
      draw(cr, d);
      cairo_restore(cr);
      // Overlap marks: the overlap band edges (dashed) and registration crosses at the
      // corners of the shared bands, identical on both tiles.
      cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
      cairo_set_line_width(cr, 0.15);
      const double dash[] = {2.0, 2.0};
      cairo_set_dash(cr, dash, 2, 0);
      cairo_rectangle(cr, o.margin_mm, o.margin_mm, pw, ph);
      if (c > 0) {
        cairo_move_to(cr, o.margin_mm + o.overlap_mm, o.margin_mm);
        cairo_line_to(cr, o.margin_mm + o.overlap_mm, o.margin_mm + ph);
      }
      if (c + 1 < cols) {
        cairo_move_to(cr, o.margin_mm + pw - o.overlap_mm, o.margin_mm);
        cairo_line_to(cr, o.margin_mm + pw - o.overlap_mm, o.margin_mm + ph);
      }
      if (r > 0) {
        cairo_move_to(cr, o.margin_mm, o.margin_mm + o.overlap_mm);
        cairo_line_to(cr, o.margin_mm + pw, o.margin_mm + o.overlap_mm);
      }
      if (r + 1 < rows) {
        cairo_move_to(cr, o.margin_mm, o.margin_mm + ph - o.overlap_mm);
        cairo_line_to(cr, o.margin_mm + pw, o.margin_mm + ph - o.overlap_mm);
      }
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
      // crosses every `sx` along the overlap bands, at positions fixed in drawing space
      for (double gx : {o.overlap_mm * 0.5, pw - o.overlap_mm * 0.5})
        for (double gy : {o.overlap_mm * 0.5, ph - o.overlap_mm * 0.5}) {
          const double px = o.margin_mm + gx, py = o.margin_mm + gy;
          cairo_move_to(cr, px - 3, py);
          cairo_line_to(cr, px + 3, py);
          cairo_move_to(cr, px, py - 3);
          cairo_line_to(cr, px, py + 3);
        }
      cairo_stroke(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      cairo_set_font_size(cr, 3.5);
      const std::string lab = "row " + std::to_string(r + 1) + "/" + std::to_string(rows) + "  column " +
                              std::to_string(c + 1) + "/" + std::to_string(cols) + "  (1:1, mm)";
      cairo_move_to(cr, o.margin_mm, o.page_height_mm - o.margin_mm * 0.4);
      cairo_show_text(cr, lab.c_str());
      cairo_show_page(cr);
    }
  }
  cairo_destroy(cr);
  cairo_surface_finish(surf);
  const cairo_status_t st = cairo_surface_status(surf);
  cairo_surface_destroy(surf);
  if (st != CAIRO_STATUS_SUCCESS) throw InternalError(std::string("cairo: ") + cairo_status_to_string(st));
  return out;
}

}  // namespace coverit
