// bench_segment: D-Charts segmentation against CGAL VSA (L21) on the same meshes, same run.
//
// Per mesh: our chart count, time, area-weighted developability error, and the
// area-weighted L2 stretch (Sander) and flipped triangles of a plain CGAL LSCM of every
// chart; VSA asked for the same number of charts, the same figures; ratios ours/VSA.
// Then the curve chart count vs. stretch over a few tolerances (bunny), and the time to
// re-segment the bunny after moving one seed.
//
// Usage: bench_segment [--quick] [--tol T] [--mesh NAME] [DATA_DIR]
// Tuning aids (environment): MMEAN, MMAX (merge factors), LLOYD, WCOMP, WSMOOTH.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "bench/segment/vsa.hpp"
#include "core/project/project.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/segment/chart_lscm.hpp"
#include "core/segment/segment.hpp"

using namespace coverit;
namespace fs = std::filesystem;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::size_t count_charts(const std::vector<std::uint32_t>& l) {
  return l.empty() ? 0 : *std::max_element(l.begin(), l.end()) + 1;
}

std::size_t count_disks(const Mesh& m, const FaceGraph& g, const std::vector<std::uint32_t>& l) {
  std::size_t n = 0;
  for (const ChartTopology& t : chart_topology(m, g, l, count_charts(l))) n += t.disk();
  return n;
}

struct Row {
  std::string mesh;
  std::size_t faces = 0;
  std::size_t charts = 0, disks = 0;
  double seg_ms = 0, dev = 0, l2 = 0;
  std::size_t flips = 0, flip_charts = 0, failed = 0;
  std::size_t vsa_charts = 0, vsa_disks = 0;
  double vsa_ms = 0, vsa_dev = 0, vsa_l2 = 0;
  std::size_t vsa_flips = 0, vsa_flip_charts = 0, vsa_failed = 0;
};

}  // namespace

int main(int argc, char** argv) {
  fs::path data = COVERIT_DATA_DIR;
  bool quick = false;
  double tol_override = -1;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) quick = true;
    else if (!std::strcmp(argv[i], "--tol") && i + 1 < argc) tol_override = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--mesh") && i + 1 < argc) only = argv[++i];
    else data = argv[i];
  }
  const Material felt = find_material("felt");
  SegmentOptions base = segment_options_for(felt);
  if (tol_override > 0) base.dev_tolerance = tol_override;
  if (const char* e = std::getenv("MMEAN")) base.merge_mean_factor = std::atof(e);
  if (const char* e = std::getenv("MMAX")) base.merge_max_factor = std::atof(e);
  if (const char* e = std::getenv("LLOYD")) base.max_lloyd_iterations = std::atoi(e);
  if (const char* e = std::getenv("WCOMP")) base.weight_compactness = std::atof(e);
  if (const char* e = std::getenv("WSMOOTH")) base.weight_smoothness = std::atof(e);
  std::printf("material felt (%s): tolerance %.4g\n", felt.file.c_str(), base.dev_tolerance);

  struct Input { const char* name; const char* rel; };
  const std::vector<Input> inputs = {{"bunny", "meshes/bunny.obj"},       {"cow", "meshes/cgal/cow.off"},
                                     {"elephant", "meshes/cgal/elephant.off"}, {"camel", "meshes/cgal/camel.off"},
                                     {"bunny00", "meshes/cgal/bunny00.off"}};
  std::vector<Row> rows;
  Mesh bunny;
  for (const Input& in : inputs) {
    if (!only.empty() && only != in.name) continue;
    if (quick && std::string(in.name) == "bunny00") continue;
    LoadOptions lo;
    lo.size_mm = 100.0;
    Mesh mesh = load_mesh(data / in.rel, lo).mesh;
    if (std::string(in.name) == "bunny") bunny = mesh;
    Row r;
    r.mesh = in.name;
    r.faces = mesh.num_faces();
    const SegmentContext ctx = prepare_segmentation(mesh);
    auto t0 = std::chrono::steady_clock::now();
    const SegmentResult s = segment(ctx, {}, base);
    r.seg_ms = ms_since(t0);
    r.charts = s.charts.size();
    r.disks = count_disks(mesh, ctx.graph, s.chart_of_face);
    r.dev = s.area_weighted_dev_error;
    const LscmEvaluation e = evaluate_lscm(mesh, s.chart_of_face, r.charts);
    r.l2 = e.l2;
    r.flips = e.flipped;
    r.flip_charts = e.charts_with_flips;
    r.failed = e.failed;
    t0 = std::chrono::steady_clock::now();
    const std::vector<std::uint32_t> v = bench::vsa_charts(mesh, r.charts);
    r.vsa_ms = ms_since(t0);
    r.vsa_charts = count_charts(v);
    r.vsa_disks = count_disks(mesh, ctx.graph, v);
    r.vsa_dev = area_weighted_dev_error(ctx.graph, v, r.vsa_charts);
    const LscmEvaluation ve = evaluate_lscm(mesh, v, r.vsa_charts);
    r.vsa_l2 = ve.l2;
    r.vsa_flips = ve.flipped;
    r.vsa_flip_charts = ve.charts_with_flips;
    r.vsa_failed = ve.failed;
    rows.push_back(r);
    for (const std::string& d : s.diagnostics) std::fprintf(stderr, "  %s\n", d.c_str());
    std::fprintf(stderr, "%s done (%zu charts, %zu Lloyd, %zu merges, %zu splits, %zu small, %zu moved)\n", in.name,
                 r.charts, static_cast<std::size_t>(s.stats.lloyd_iterations), s.stats.merges, s.stats.disk_splits,
                 s.stats.small_absorbed, s.stats.boundary_moves);
  }

  std::printf("\n%-9s %6s | %6s %5s %9s %9s %7s %6s | %6s %5s %9s %9s %7s %6s | %7s %7s %7s\n", "mesh", "faces",
              "charts", "disks", "seg_ms", "dev_err", "L2", "flips", "vsa_ch", "disks", "vsa_ms", "dev_err", "L2",
              "flips", "t_ratio", "dev_rat", "L2_rat");
  for (const Row& r : rows) {
    std::printf("%-9s %6zu | %6zu %5zu %9.1f %9.2e %7.4f %6zu | %6zu %5zu %9.1f %9.2e %7.4f %6zu | %7.3f %7.3f %7.4f\n",
                r.mesh.c_str(), r.faces, r.charts, r.disks, r.seg_ms, r.dev, r.l2, r.flips, r.vsa_charts, r.vsa_disks,
                r.vsa_ms, r.vsa_dev, r.vsa_l2, r.vsa_flips, r.seg_ms / r.vsa_ms, r.dev / r.vsa_dev, r.l2 / r.vsa_l2);
    if (r.failed || r.vsa_failed)
      std::printf("          LSCM failed on %zu of our charts, %zu of VSA's (excluded from L2)\n", r.failed,
                  r.vsa_failed);
  }
  std::printf("(L2: area-weighted Sander L2 stretch of plain CGAL LSCM per chart, each chart scaled to its 3D area;\n"
              " flips: LSCM triangles against the chart's orientation; dev_err: area-weighted (N.n - cos t)^2 against\n"
              " each chart's best cone; ratios ours/VSA)\n");

  if (!bunny.faces.empty()) {
    std::printf("\nbunny (100 mm): chart count vs. stretch over tolerances\n%10s %7s %7s %6s %9s\n", "tolerance",
                "charts", "L2", "flips", "seg_ms");
    const SegmentContext ctx = prepare_segmentation(bunny);
    for (double tol : {0.001, 0.002, 0.005, 0.01, 0.02, 0.04}) {
      SegmentOptions o = base;
      o.dev_tolerance = tol;
      const auto t0 = std::chrono::steady_clock::now();
      const SegmentResult s = segment(ctx, {}, o);
      const double ms = ms_since(t0);
      const LscmEvaluation e = evaluate_lscm(bunny, s.chart_of_face, s.charts.size());
      std::printf("%10.4g %7zu %7.4f %6zu %9.1f\n", tol, s.charts.size(), e.l2, e.flipped, ms);
    }
    // Re-segmentation after moving one seed: the context (adjacency, normals) is reused.
    SegmentConstraints c;
    c.seeds.push_back({ctx.graph.centroid[100]});
    segment(ctx, c, base);
    c.seeds[0].point_mm = ctx.graph.centroid[ctx.graph.neighbour[100][0]];
    const auto t0 = std::chrono::steady_clock::now();
    const SegmentResult s = segment(ctx, c, base);
    std::printf("\nbunny re-segmentation after moving one seed: %.1f ms (%zu charts)\n", ms_since(t0),
                s.charts.size());
  }
  return 0;
}
