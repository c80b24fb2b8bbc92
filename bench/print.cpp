// bench_print: the print model stages on real meshes, each against a baseline measured
// in the same run.
//
//  - offset: inward offset by 3 mm of models scaled to 150 mm (and the 50 mm sphere of
//    the figure): time, faces, checks, deviation from 3 mm, thin parts. The
//    baseline is the naive vertex-normal displacement, timed and checked the same way
//    (it is fast but self-intersects in concave regions, which is why it is not used).
//  - simplify: Cover-it vertex removal against CGAL edge collapse (Lindstrom-Turk) at
//    the same face count: time, faces, Hausdorff distance (sampled, both ways), checks.
//    The figure: bunny00 (75k faces) to 3,000 faces in under 2 s; and the
//    charts the felt segmentation finds on the original and on each simplification.
//  - grooves: offset by the felt's thickness, then grooves 0.8 x 0.6 mm etched along the
//    felt charts' boundaries (bunny 100 mm; cow, elephant 150 mm; lion: open, refused):
//    faces, checks, the widths and depths measured by cross-sections, shallower
//    vertices, times. The baseline is the naive push of the print's own vertices within
//    width/2 (no refinement, no cuts, no repair), measured the same way; "own-n" is the
//    etch pushing along each vertex's own smoothed normal (push_along_seam_normal off).
//
// Usage: bench_print [DATA_DIR] (default: data/).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/mesh/mesh_io.hpp"
#include "core/mesh/validate.hpp"
#include "core/material/material.hpp"
#include "core/print/groove.hpp"
#include "core/print/offset.hpp"
#include "core/print/seams.hpp"
#include "core/project/project.hpp"
#include "core/segment/segment.hpp"
#include "core/print/primitives.hpp"
#include "core/print/simplify.hpp"

using namespace coverit;
namespace fs = std::filesystem;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// The baseline offset: every vertex moved by t along its area-weighted normal.
Mesh normal_displacement(const Mesh& m, double t) {
  std::vector<Vec3> n(m.vertices.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    for (VertexIndex v : m.faces[f]) n[v] += face_area_vector(m, f);
  Mesh out = m;
  for (std::size_t v = 0; v < m.vertices.size(); ++v) out.vertices[v] = m.vertices[v] - normalized(n[v]) * t;
  return out;
}

void offset_row(const std::string& name, const Mesh& m, double t) {
  OffsetOptions o;
  o.thickness_mm = t;
  const OffsetResult r = inward_offset(m, o);
  const auto t0 = std::chrono::steady_clock::now();
  const Mesh naive = normal_displacement(m, t);
  const double naive_ms = ms_since(t0);
  const MeshReport nr = validate(naive);
  std::printf("%-10s %7zu %7.2f %8.0f %8zu %6s %6zu %8.3f %8.3f %6.1f%% %5zu %5zu | %8.1f %6zu\n", name.c_str(),
              m.faces.size(), r.voxel_mm, r.time_ms, r.mesh.faces.size(), r.ok() ? "yes" : "NO",
              r.report.self_intersections.value_or(0), r.deviation.max_abs_mm, r.deviation.p99_abs_mm,
              100 * r.deviation.fraction_within_5pct, r.thin_regions.size(), r.vanished_or_split.size(), naive_ms,
              nr.self_intersections.value_or(0));
  for (const std::string& d : r.diagnostics) std::printf("           note: %s\n", d.c_str());
}

void simplify_rows(const std::string& name, const Mesh& m, std::size_t target) {
  SimplifyOptions so;
  so.target_faces = target;
  if (const char* w = std::getenv("HW")) so.height_weight = std::atof(w);
  if (const char* w = std::getenv("FW")) so.flat_weight = std::atof(w);
  if (const char* w = std::getenv("ND")) so.max_normal_deviation_deg = std::atof(w);
  const SimplifyResult a = simplify(m, so);
  EdgeCollapseOptions eo;
  eo.target_faces = target;
  const SimplifyResult b = simplify_edge_collapse(m, eo);
  auto row = [&](const char* method, const SimplifyResult& r) {
    std::printf("%-10s %-14s %7zu %7zu %9.1f %9.4f %9.4f %9.5f %6s %6s %5zu\n", name.c_str(), method, r.input_faces,
                r.mesh.faces.size(), r.time_ms, r.hausdorff.max_mm(), r.hausdorff.a_to_b_mm, r.hausdorff.mean_a_to_b_mm,
                r.report.closed == (m.faces.empty() ? false : validate(m, {false, 1e-12, {}}).closed) ? "same" : "DIFF",
                r.report.manifold ? "yes" : "NO", r.report.self_intersections.value_or(0));
  };
  row("cover-it", a);
  row("cgal-collapse", b);
  std::printf("%-10s ratio time %.2f, Hausdorff %.2f (cover-it / CGAL)\n", name.c_str(), a.time_ms / b.time_ms,
              a.hausdorff.max_mm() / b.hausdorff.max_mm());
}

std::size_t felt_charts(const Mesh& m) {
  const SegmentResult r = segment(prepare_segmentation(m), {}, segment_options_for(find_material("felt")));
  return r.charts.size();
}

void groove_row(const std::string& name, const Mesh& m) {
  const Material felt = find_material("felt");
  auto t0 = std::chrono::steady_clock::now();
  const SegmentResult seg = segment(prepare_segmentation(m), {}, segment_options_for(felt));
  const double seg_ms = ms_since(t0);
  OffsetOptions oo;
  oo.thickness_mm = felt.thickness_mm;
  oo.deviation_samples = 2000;
  OffsetResult off;
  try {
    off = inward_offset(m, oo);
  } catch (const std::exception& e) {
    std::printf("%-9s %7zu %6zu  refused: %s\n", name.c_str(), m.faces.size(), seg.charts.size(), e.what());
    return;
  }
  t0 = std::chrono::steady_clock::now();
  SeamTransferOptions so;
  so.offset_mm = oo.thickness_mm;
  const SeamTransferResult seams = transfer_seams(m, chart_seams(m, seg.chart_of_face), off.mesh, so);
  const double transfer_ms = ms_since(t0);
  EtchOptions eo;
  const EtchResult r = etch_grooves(off.mesh, seams.seams, eo);
  eo.push_along_seam_normal = false;
  const EtchResult own = etch_grooves(off.mesh, seams.seams, eo);
  eo.push_along_seam_normal = true;
  eo.naive = true;
  const EtchResult n = etch_grooves(off.mesh, seams.seams, eo);
  auto row = [&](const char* method, const EtchResult& e, double extra_ms) {
    const GrooveMeasure& g = e.measured;
    std::printf("%-9s %-7s %7zu %6zu %7.0f %7zu %7zu %5s %5s %6zu %6.1f | %5.3f %5.3f %5.3f | %5.3f %5.3f %5.3f | %5.1f%% %5.1f%% %8.0f\n",
                name.c_str(), method, m.faces.size(), seg.charts.size(), seams.length_mm, off.mesh.faces.size(),
                e.mesh.faces.size(), e.report.closed ? "yes" : "NO", e.report.manifold ? "yes" : "NO",
                e.report.self_intersections.value_or(0), double(g.measured), g.width_median_mm, g.width_p05_mm,
                g.width_p95_mm, g.depth_median_mm, g.depth_p05_mm, g.depth_p95_mm, 100 * g.within_10pct,
                e.groove_vertices ? 100.0 * double(e.reduced_vertices) / double(e.groove_vertices) : 0.0,
                e.time_ms + extra_ms);
  };
  row("etch", r, transfer_ms);
  row("own-n", own, transfer_ms);
  row("naive", n, transfer_ms);
  std::printf("%-9s outside 10 %%: width low %zu, high %zu; depth low %zu, high %zu (of %zu measured)\n", name.c_str(),
              r.measured.width_low, r.measured.width_high, r.measured.depth_low, r.measured.depth_high, r.measured.measured);
  std::printf("%-9s times: segment %.0f ms, offset %.0f ms, seam transfer %.0f ms, etch %.0f ms (", name.c_str(), seg_ms,
              off.time_ms, transfer_ms, r.time_ms);
  for (std::size_t i = 0; i < r.stage_ms.size(); ++i)
    std::printf("%s%s %.0f", i ? ", " : "", r.stage_ms[i].first.c_str(), r.stage_ms[i].second);
  std::printf("); ratio etch / naive time %.1f\n", r.time_ms / n.time_ms);
  for (const std::string& d : r.diagnostics) std::printf("          note: %s\n", d.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const bool only_simplify = std::getenv("ONLY_SIMPLIFY") != nullptr;
  const bool only_grooves = std::getenv("ONLY_GROOVES") != nullptr;
  const fs::path data = argc > 1 ? fs::path(argv[1]) : fs::path("data");
  const fs::path cgal = data / "meshes" / "cgal";
  auto load = [&](const fs::path& p, double size) {
    LoadOptions lo;
    lo.size_mm = size;
    return load_mesh(p, lo).mesh;
  };

  if (!only_simplify) {
  std::printf("== etched grooves, felt (offset 1.5 mm), 0.8 mm wide, 0.6 mm deep; widths and depths measured (median p05 p95) ==\n");
  std::printf("%-9s %-7s %7s %6s %7s %7s %7s %5s %5s %6s %6s | %17s | %17s | %6s %6s %8s\n", "model", "method", "faces",
              "charts", "seam.mm", "print", "etched", "closd", "manif", "selfX", "sects", "width mm", "depth mm", "<=10%",
              "shallw", "ms");
  groove_row("bunny", load(data / "meshes" / "bunny.obj", 100));
  groove_row("cow", load(cgal / "cow.off", 150));
  groove_row("elephant", load(cgal / "elephant.off", 150));
  groove_row("lion", load(cgal / "lion.off", 150));
  if (only_grooves) return 0;
  std::printf("\n");
  std::printf("== inward offset by 3 mm (models scaled to 150 mm) ==\n");
  std::printf("%-10s %7s %7s %8s %8s %6s %6s %8s %8s %7s %5s %5s | %8s %6s\n", "model", "faces", "voxel", "ms",
              "out", "valid", "selfX", "dev.max", "dev.p99", "<=5%", "thin", "lost", "naive.ms", "selfX");
  offset_row("sphere50", icosphere(50, 5), 3.0);
  offset_row("bunny", load(data / "meshes" / "bunny.obj", 150), 3.0);
  offset_row("bunny00", load(cgal / "bunny00.off", 150), 3.0);
  offset_row("cow", load(cgal / "cow.off", 150), 3.0);
  offset_row("elephant", load(cgal / "elephant.off", 150), 3.0);
  }

  std::printf("\n== simplification to a face count (models scaled to 150 mm; Hausdorff in mm) ==\n");
  std::printf("%-10s %-14s %7s %7s %9s %9s %9s %9s %6s %6s %5s\n", "model", "method", "faces", "out", "ms",
              "hausdorff", "in->out", "mean", "closed", "manif", "selfX");
  simplify_rows("bunny00", load(cgal / "bunny00.off", 150), 3000);
  {
    const Mesh b = load(cgal / "bunny00.off", 150);
    SimplifyOptions so;
    so.target_faces = 3000;
    EdgeCollapseOptions eo;
    eo.target_faces = 3000;
    std::printf("bunny00    felt charts: original %zu, cover-it 3000 faces %zu, cgal-collapse 3000 faces %zu\n",
                felt_charts(b), felt_charts(simplify(b, so).mesh), felt_charts(simplify_edge_collapse(b, eo).mesh));
  }
  simplify_rows("bunny", load(data / "meshes" / "bunny.obj", 150), 1000);
  simplify_rows("lion", load(cgal / "lion.off", 150), 3000);
  simplify_rows("elephant", load(cgal / "elephant.off", 150), 1500);
  return 0;
}
