// bench_print: the print model stages on real meshes, each against a baseline measured
// in the same run.
//
//  - offset: inward offset by 3 mm of models scaled to 150 mm (and the 50 mm sphere of
//    the figure): time, faces, checks, deviation from 3 mm, thin parts. The
//    baseline is the naive vertex-normal displacement, timed and checked the same way
//    (it is fast but self-intersects in concave regions, which is why it is not used).
//  - simplify: Cover-it vertex removal against CGAL edge collapse (Lindstrom-Turk) at
//    the same face count: time, faces, Hausdorff distance (sampled, both ways), checks.
//    The figure: bunny00 (75k faces) to 3,000 faces in under 2 s.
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
#include "core/print/offset.hpp"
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

}  // namespace

int main(int argc, char** argv) {
  const bool only_simplify = std::getenv("ONLY_SIMPLIFY") != nullptr;
  const fs::path data = argc > 1 ? fs::path(argv[1]) : fs::path("data");
  const fs::path cgal = data / "meshes" / "cgal";
  auto load = [&](const fs::path& p, double size) {
    LoadOptions lo;
    lo.size_mm = size;
    return load_mesh(p, lo).mesh;
  };

  if (!only_simplify) {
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
  simplify_rows("bunny", load(data / "meshes" / "bunny.obj", 150), 1000);
  simplify_rows("lion", load(cgal / "lion.off", 150), 3000);
  simplify_rows("elephant", load(cgal / "elephant.off", 150), 1500);
  return 0;
}
