// Assembly sheet: software-rendered views into cairo, then a page per step.
#include "core/export/assembly_sheet.hpp"

#include <cairo-pdf.h>
#include <cairo.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

namespace coverit {
namespace {

constexpr double kPt = 72.0 / 25.4;  // points per mm

cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void set_rgb(cairo_t* cr, const Rgb8& c, double shade = 1.0) {
  cairo_set_source_rgb(cr, c[0] / 255.0 * shade, c[1] / 255.0 * shade, c[2] / 255.0 * shade);
}

// Text with its left baseline at (x, y), height in mm.
void text(cairo_t* cr, double x, double y, double h, const std::string& s) {
  cairo_set_font_size(cr, h);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, s.c_str());
}

void text_centred(cairo_t* cr, double x, double y, double h, const std::string& s) {
  cairo_set_font_size(cr, h);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_move_to(cr, x - e.x_bearing - 0.5 * e.width, y - e.y_bearing - 0.5 * e.height);
  cairo_show_text(cr, s.c_str());
}

std::string fmt(double v, int decimals = 1) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  return std::string(buf, r.ptr);
}

// A patch number: a disc in the patch colour with the number in black or white.
void badge(cairo_t* cr, double x, double y, double radius, const Rgb8& c, int number) {
  cairo_new_path(cr);
  cairo_arc(cr, x, y, radius, 0, 2 * std::numbers::pi);
  set_rgb(cr, c);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 0.25);
  cairo_stroke(cr);
  const bool dark = srgb_to_lab(c).L < 55;
  if (dark) cairo_set_source_rgb(cr, 1, 1, 1);
  else cairo_set_source_rgb(cr, 0, 0, 0);
  text_centred(cr, x, y, radius * 1.1, std::to_string(number));
}

struct View {
  Vec3 right, up, toward;  // orthonormal; toward points from the model to the camera
};

View make_view(const Vec3& up_in, double azimuth_deg, double elevation_deg) {
  Vec3 up = normalized(up_in);
  if (norm(up) == 0) up = {0, 0, 1};
  Vec3 a = std::abs(up.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 e1 = normalized(cross(up, a)), e2 = cross(up, e1);
  const double az = azimuth_deg * std::numbers::pi / 180, el = elevation_deg * std::numbers::pi / 180;
  const Vec3 toward = normalized((e1 * std::cos(az) + e2 * std::sin(az)) * std::cos(el) + up * std::sin(el));
  const Vec3 right = normalized(cross(up, toward));
  return {right, cross(toward, right), toward};
}

// Draws the model in the box (x0, y0, w, h) of the page (mm, y down) and labels patches.
void draw_view(cairo_t* cr, const Mesh& m, const FlattenResult& r, const Guide& g, const View& v, double x0, double y0,
               double w, double h, int zpx) {
  const std::size_t nf = m.num_faces();
  double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
  std::vector<Vec3> q(m.num_vertices());  // (screen x, screen y, depth toward camera)
  for (std::size_t i = 0; i < m.num_vertices(); ++i) {
    const Vec3& p = m.vertices[i];
    q[i] = {dot(p, v.right), dot(p, v.up), dot(p, v.toward)};
    lo_x = std::min(lo_x, q[i].x); hi_x = std::max(hi_x, q[i].x);
    lo_y = std::min(lo_y, q[i].y); hi_y = std::max(hi_y, q[i].y);
  }
  if (nf == 0 || hi_x <= lo_x || hi_y <= lo_y) return;
  const double s = std::min(w / (hi_x - lo_x), h / (hi_y - lo_y)) * 0.92;
  const double cx = x0 + 0.5 * w, cy = y0 + 0.5 * h, mx = 0.5 * (lo_x + hi_x), my = 0.5 * (lo_y + hi_y);
  auto page = [&](const Vec3& p) { return Vec2{cx + (p.x - mx) * s, cy - (p.y - my) * s}; };

  // Painter's sort, far to near.
  std::vector<std::uint32_t> order(nf);
  std::vector<double> depth(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    order[f] = static_cast<std::uint32_t>(f);
    const Triangle& t = m.faces[f];
    depth[f] = (q[t[0]].z + q[t[1]].z + q[t[2]].z) / 3;
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return depth[a] < depth[b]; });
  const Vec3 light = normalized(v.toward * 0.8 + v.up * 0.5 + v.right * 0.3);
  cairo_set_line_width(cr, 0.08);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (std::uint32_t f : order) {
    const Triangle& t = m.faces[f];
    const Vec3 n = normalized(face_area_vector(m, f));
    const bool front = dot(n, v.toward) > 0;
    const double shade = front ? 0.45 + 0.55 * std::max(0.0, dot(n, light)) : 0.3;
    const int p = f < r.face_patch.size() ? r.face_patch[f] : -1;
    const Rgb8 c = p >= 0 && static_cast<std::size_t>(p) < g.colour.size() ? g.colour[static_cast<std::size_t>(p)] : Rgb8{180, 180, 180};
    const Vec2 a = page(q[t[0]]), b = page(q[t[1]]), d = page(q[t[2]]);
    cairo_move_to(cr, a.x, a.y);
    cairo_line_to(cr, b.x, b.y);
    cairo_line_to(cr, d.x, d.y);
    cairo_close_path(cr);
    set_rgb(cr, c, shade);
    cairo_fill_preserve(cr);  // the thin stroke of the same colour hides hairline gaps
    cairo_stroke(cr);
  }

  // Z-buffer of face ids on a zpx × zpx grid over the box, for the labels.
  const int W = std::max(16, zpx), H = W;
  std::vector<double> zb(static_cast<std::size_t>(W * H), -std::numeric_limits<double>::infinity());
  std::vector<int> id(static_cast<std::size_t>(W * H), -1);
  auto pix = [&](const Vec3& p) {
    const Vec2 pg = page(p);
    return Vec3{(pg.x - x0) / w * W, (pg.y - y0) / h * H, p.z};
  };
  for (std::size_t f = 0; f < nf; ++f) {
    const Triangle& t = m.faces[f];
    const Vec3 a = pix(q[t[0]]), b = pix(q[t[1]]), c = pix(q[t[2]]);
    const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (std::abs(area) < 1e-12) continue;
    const int x_lo = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))));
    const int x_hi = std::min(W - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
    const int y_lo = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))));
    const int y_hi = std::min(H - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
    for (int y = y_lo; y <= y_hi; ++y)
      for (int x = x_lo; x <= x_hi; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) / area;
        const double w1 = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * a.z + w1 * b.z + w2 * c.z;
        const std::size_t k = static_cast<std::size_t>(y * W + x);
        if (z > zb[k]) { zb[k] = z; id[k] = static_cast<int>(f); }
      }
  }
  // Per patch: visible pixels; the label goes on the visible pixel nearest their mean.
  const std::size_t np = r.patches.size();
  std::vector<double> sx(np, 0), sy(np, 0), cnt(np, 0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int f = id[static_cast<std::size_t>(y * W + x)];
      if (f < 0) continue;
      const int p = r.face_patch[static_cast<std::size_t>(f)];
      if (p < 0 || static_cast<std::size_t>(p) >= np) continue;
      sx[static_cast<std::size_t>(p)] += x; sy[static_cast<std::size_t>(p)] += y; cnt[static_cast<std::size_t>(p)] += 1;
    }
  std::vector<double> best(np, 1e300);
  std::vector<Vec2> at(np);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int f = id[static_cast<std::size_t>(y * W + x)];
      if (f < 0) continue;
      const int pi = r.face_patch[static_cast<std::size_t>(f)];
      if (pi < 0 || static_cast<std::size_t>(pi) >= np) continue;
      const auto p = static_cast<std::size_t>(pi);
      const double dx = x - sx[p] / cnt[p], dy = y - sy[p] / cnt[p];
      if (dx * dx + dy * dy < best[p]) { best[p] = dx * dx + dy * dy; at[p] = {x + 0.5, y + 0.5}; }
    }
  const double min_px = 0.0015 * W * H;  // too small a visible part: no label in this view
  for (std::size_t p = 0; p < np; ++p) {
    if (cnt[p] < min_px) continue;
    badge(cr, x0 + at[p].x / W * w, y0 + at[p].y / H * h, 2.2, g.colour[p], static_cast<int>(p));
  }
}

}  // namespace

std::string write_assembly_pdf(const Mesh& m, const FlattenResult& r, const Guide& g, const AssemblySheetOptions& o) {
  std::string out;
  cairo_surface_t* surf = cairo_pdf_surface_create_for_stream(append, &out, o.page_width_mm * kPt, o.page_height_mm * kPt);
  cairo_t* cr = cairo_create(surf);
  cairo_scale(cr, kPt, kPt);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  const double W = o.page_width_mm, H = o.page_height_mm, M = o.margin_mm;
  const std::size_t n = r.patches.size();

  // Page 1: views.
  cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, M, M + 6, 7, o.title);
  text(cr, M, M + 13, 3.5, std::to_string(n) + " patches, " + std::to_string(r.seams.size()) + " seams; numbers are patch numbers");
  const double top = M + 18, cell_w = (W - 2 * M) / 2, cell_h = (H - top - M) / 2;
  const double views[4][2] = {{30, 20}, {120, 20}, {210, 20}, {300, 20}};
  for (int k = 0; k < 4; ++k) {
    const double x0 = M + (k % 2) * cell_w, y0 = top + (k / 2) * cell_h;
    draw_view(cr, m, r, g, make_view(o.up, views[k][0], views[k][1]), x0 + 2, y0 + 2, cell_w - 4, cell_h - 4, o.zbuffer_px);
  }
  cairo_show_page(cr);

  // One page per step.
  const Adjacency adjacency = patch_adjacency(r);
  std::vector<int> step_of(n, -1);
  for (std::size_t k = 0; k < g.steps.size(); ++k) step_of[static_cast<std::size_t>(g.steps[k].patch)] = static_cast<int>(k);
  for (std::size_t k = 0; k < g.steps.size(); ++k) {
    const AssemblyStep& st = g.steps[k];
    const Patch& p = r.patches[static_cast<std::size_t>(st.patch)];
    const Rgb8 col = g.colour[static_cast<std::size_t>(st.patch)];
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, M, M + 6, 6, "Step " + std::to_string(k + 1) + " of " + std::to_string(g.steps.size()) + ": patch " +
                             std::to_string(st.patch));
    badge(cr, W - M - 8, M + 4, 7, col, st.patch);
    Vec2 lo{1e300, 1e300}, hi{-1e300, -1e300};
    for (const Vec2& u : p.uv) {
      lo = {std::min(lo.x, u.x), std::min(lo.y, u.y)};
      hi = {std::max(hi.x, u.x), std::max(hi.y, u.y)};
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    double y = M + 14;
    text(cr, M, y, 3.5, "Area " + fmt(p.distortion.area_3d, 0) + " mm2, flat size " + fmt(hi.x - lo.x) + " x " +
                            fmt(hi.y - lo.y) + " mm, " + std::to_string(p.faces.size()) + " triangles");
    y += 5.5;
    std::string nb = "Neighbours:";
    for (int q : adjacency[static_cast<std::size_t>(st.patch)]) nb += " " + std::to_string(q);
    if (nb.back() == ':') nb += " none";
    text(cr, M, y, 3.5, nb);
    y += 5.5;
    if (st.meets_placed.empty()) {
      text(cr, M, y, 3.5, k == 0 ? "Place first." : "Starts a new piece of the model.");
      y += 5;
    }
    for (const SeamMeeting& sm : st.meets_placed) {
      text(cr, M, y, 3.5, "Seam S" + std::to_string(sm.seam) + " (" + fmt(sm.length_mm) + " mm) meets patch " +
                              std::to_string(sm.other_patch) + ", placed in step " +
                              std::to_string(step_of[static_cast<std::size_t>(sm.other_patch)] + 1));
      y += 5;
    }
    for (const SeamMeeting& sm : st.meets_later) {
      cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
      text(cr, M, y, 3.2, "Seam S" + std::to_string(sm.seam) + " (" + fmt(sm.length_mm) + " mm) will meet patch " +
                              std::to_string(sm.other_patch) + " in step " +
                              std::to_string(step_of[static_cast<std::size_t>(sm.other_patch)] + 1));
      y += 4.6;
      if (y > H * 0.45) break;
    }
    // The patch drawing, fitted into the rest of the page (y up in the patch frame).
    const double bx = M, by = std::max(y + 4, H * 0.3), bw = W - 2 * M, bh = H - M - by;
    const double ext_x = std::max(hi.x - lo.x, 1e-9), ext_y = std::max(hi.y - lo.y, 1e-9);
    const double s = std::min(bw / ext_x, bh / ext_y) * 0.9;
    const double ox = bx + 0.5 * (bw - ext_x * s), oy = by + 0.5 * (bh + ext_y * s);
    auto P = [&](const Vec2& u) { return Vec2{ox + (u.x - lo.x) * s, oy - (u.y - lo.y) * s}; };
    set_rgb(cr, col);
    cairo_set_line_width(cr, 0.05);
    for (const Triangle& t : p.triangles) {
      const Vec2 a = P(p.uv[t[0]]), b = P(p.uv[t[1]]), c = P(p.uv[t[2]]);
      cairo_move_to(cr, a.x, a.y);
      cairo_line_to(cr, b.x, b.y);
      cairo_line_to(cr, c.x, c.y);
      cairo_close_path(cr);
      cairo_fill_preserve(cr);
      cairo_stroke(cr);
    }
    // Boundary edges: each seam in its neighbour's colour (thick), borders black.
    std::map<int, std::pair<Vec2, double>> seam_mid;  // seam → (sum of midpoints, count)
    std::map<int, int> seam_other;
    const std::size_t nb_edges = p.boundary.size();
    for (std::size_t e = 0; e < nb_edges; ++e) {
      const Vec2 a = P(p.uv[p.boundary[e]]), b = P(p.uv[p.boundary[(e + 1) % nb_edges]]);
      const int other = e < p.boundary_neighbor.size() ? p.boundary_neighbor[e] : -1;
      cairo_move_to(cr, a.x, a.y);
      cairo_line_to(cr, b.x, b.y);
      if (other >= 0 && static_cast<std::size_t>(other) < g.colour.size()) {
        set_rgb(cr, g.colour[static_cast<std::size_t>(other)], 0.85);
        cairo_set_line_width(cr, 1.6);
        const int sid = e < p.boundary_seam.size() ? p.boundary_seam[e] : -1;
        auto& mid = seam_mid[sid];
        mid.first += (a + b) * 0.5;
        mid.second += 1;
        seam_other[sid] = other;
      } else {
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_line_width(cr, 0.5);
      }
      cairo_stroke(cr);
    }
    for (const auto& [sid, mid] : seam_mid) {
      const Vec2 c = mid.first / mid.second;
      const int other = seam_other[sid];
      badge(cr, c.x, c.y, 2.6, g.colour[static_cast<std::size_t>(other)], other);
      cairo_set_source_rgb(cr, 0, 0, 0);
      text(cr, c.x + 3.2, c.y + 1.2, 2.8, "S" + std::to_string(sid));
    }
    cairo_show_page(cr);
  }
  cairo_destroy(cr);
  cairo_surface_finish(surf);
  cairo_surface_destroy(surf);
  return out;
}

}  // namespace coverit
