// bench_segment: D-Charts segmentation against CGAL VSA (L21) on the same meshes, same run.
//
// Per mesh: our chart count, time, area-weighted developability error, and the
// area-weighted L2 stretch (Sander) and flipped triangles of a plain CGAL LSCM of every
// chart; VSA asked for the same number of charts, the same figures; ratios ours/VSA.
// Then the curve chart count vs. stretch over a few tolerances (bunny), and the time to
// re-segment the bunny after moving one seed.
//
// Usage: bench_segment [options] [DATA_DIR]
//   --quick              skip bunny00
//   --mesh NAME          only this mesh (bunny, cow, elephant, camel, bunny00)
//   --tol T              developability tolerance instead of felt's
//   --stretch S          per-chart LSCM stretch limit instead of felt's (0: off)
//   --stretch-merge F    SegmentOptions::stretch_merge_mean_factor
//   --merge-mean F       SegmentOptions::merge_mean_factor
//   --merge-max F        SegmentOptions::merge_max_factor
//   --lloyd N            SegmentOptions::max_lloyd_iterations
//   --w-comp W           SegmentOptions::weight_compactness
//   --w-smooth W         SegmentOptions::weight_smoothness
//   --charts             per-chart LSCM figures (faces, L2, flips) of charts over the
//                        stretch limit or with flips, ours and VSA's
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "bench/segment/vsa.hpp"
#include "core/project/project.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/segment/chart_lscm.hpp"
#include "core/segment/segment.hpp"
#include "core/segment/segment_session.hpp"

using namespace coverit;
namespace fs = std::filesystem;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// CPU time of this thread, ms: on a loaded machine the wall times above include waiting.
double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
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
  std::size_t greedy_charts = 0;  ///< without dissolving and the second merge order
  double greedy_ms = 0;
};

}  // namespace

int main(int argc, char** argv) {
  fs::path data = COVERIT_DATA_DIR;
  bool quick = false;
  double tol_override = -1;
  std::string only;
  double stretch_override = -1, stretch_merge = -1, merge_mean = -1, merge_max = -1, w_comp = -1, w_smooth = -1;
  int lloyd = -1;
  bool per_chart = false;
  for (int i = 1; i < argc; ++i) {
    const auto value = [&](const char* flag) {
      if (std::strcmp(argv[i], flag) || i + 1 >= argc) return false;
      ++i;
      return true;
    };
    if (!std::strcmp(argv[i], "--quick")) quick = true;
    else if (!std::strcmp(argv[i], "--charts")) per_chart = true;
    else if (value("--tol")) tol_override = std::atof(argv[i]);
    else if (value("--mesh")) only = argv[i];
    else if (value("--stretch")) stretch_override = std::atof(argv[i]);
    else if (value("--stretch-merge")) stretch_merge = std::atof(argv[i]);
    else if (value("--merge-mean")) merge_mean = std::atof(argv[i]);
    else if (value("--merge-max")) merge_max = std::atof(argv[i]);
    else if (value("--lloyd")) lloyd = std::atoi(argv[i]);
    else if (value("--w-comp")) w_comp = std::atof(argv[i]);
    else if (value("--w-smooth")) w_smooth = std::atof(argv[i]);
    else if (argv[i][0] == '-') {
      std::fprintf(stderr, "bench_segment: unknown option %s (see the usage at the top of segment_bench.cpp)\n",
                   argv[i]);
      return 2;
    } else data = argv[i];
  }
  const Material felt = find_material("felt");
  SegmentOptions base = segment_options_for(felt);
  if (tol_override > 0) base.dev_tolerance = tol_override;
  if (stretch_override >= 0) base.max_chart_stretch = stretch_override;
  if (stretch_merge >= 0) base.stretch_merge_mean_factor = stretch_merge;
  if (merge_mean >= 0) base.merge_mean_factor = merge_mean;
  if (merge_max >= 0) base.merge_max_factor = merge_max;
  if (lloyd >= 0) base.max_lloyd_iterations = lloyd;
  if (w_comp >= 0) base.weight_compactness = w_comp;
  if (w_smooth >= 0) base.weight_smoothness = w_smooth;
  std::printf("material felt (%s): tolerance %.4g, chart stretch limit %.4g\n", felt.file.c_str(), base.dev_tolerance,
              base.max_chart_stretch);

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
    {
      SegmentOptions g = base;
      g.dissolve_charts = false;
      g.stretch_merge_both_orders = false;
      t0 = std::chrono::steady_clock::now();
      r.greedy_charts = segment(ctx, {}, g).charts.size();
      r.greedy_ms = ms_since(t0);
    }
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
    if (per_chart) {
      const double limit = base.max_chart_stretch > 0 ? base.max_chart_stretch : 1.05;
      const auto dump = [&](const char* who, const LscmEvaluation& ev, const std::vector<std::uint32_t>& lab) {
        for (const ChartFlattening& cf : ev.charts) {
          if (cf.ok && cf.stats.flipped == 0 && cf.stats.l2 <= limit) continue;
          const std::size_t nfc = static_cast<std::size_t>(std::count(lab.begin(), lab.end(), cf.chart));
          std::printf("  %s %s chart %u: %zu faces, %.0f mm2, L2 %.4f, Linf %.3f, %zu flips%s%s\n", in.name, who,
                      cf.chart, nfc, cf.stats.area_3d_mm2, cf.stats.l2, cf.stats.linf, cf.stats.flipped,
                      cf.ok ? "" : ", LSCM failed: ", cf.error.c_str());
        }
      };
      dump("ours", e, s.chart_of_face);
      dump("vsa", ve, v);
    }
    for (const std::string& d : s.diagnostics) std::fprintf(stderr, "  %s\n", d.c_str());
    std::fprintf(stderr,
                 "%s done (%zu charts, %zu Lloyd, %zu merges, %zu splits, %zu small, %zu moved, %zu stretch splits, "
                 "%zu stretch merges, %zu LSCM checks)\n",
                 in.name, r.charts, static_cast<std::size_t>(s.stats.lloyd_iterations), s.stats.merges,
                 s.stats.disk_splits, s.stats.small_absorbed, s.stats.boundary_moves, s.stats.stretch_splits,
                 s.stats.stretch_merges, s.stats.lscm_checks);
  }

  std::printf("\n%-9s %6s | %6s %5s %9s %9s %7s %6s | %6s %5s %9s %9s %7s %6s | %7s %7s %7s | %6s %9s\n", "mesh",
              "faces", "charts", "disks", "seg_ms", "dev_err", "L2", "flips", "vsa_ch", "disks", "vsa_ms", "dev_err", "L2",
              "flips", "t_ratio", "dev_rat", "L2_rat", "greedy", "greedy_ms");
  for (const Row& r : rows) {
    std::printf("%-9s %6zu | %6zu %5zu %9.1f %9.2e %7.4f %6zu | %6zu %5zu %9.1f %9.2e %7.4f %6zu | %7.3f %7.3f %7.4f | "
                "%6zu %9.1f\n",
                r.mesh.c_str(), r.faces, r.charts, r.disks, r.seg_ms, r.dev, r.l2, r.flips, r.vsa_charts, r.vsa_disks,
                r.vsa_ms, r.vsa_dev, r.vsa_l2, r.vsa_flips, r.seg_ms / r.vsa_ms, r.dev / r.vsa_dev, r.l2 / r.vsa_l2,
                r.greedy_charts, r.greedy_ms);
    if (r.failed || r.vsa_failed)
      std::printf("          LSCM failed on %zu of our charts, %zu of VSA's (excluded from L2)\n", r.failed,
                  r.vsa_failed);
  }
  std::printf("(L2: area-weighted Sander L2 stretch of plain CGAL LSCM per chart, each chart scaled to its 3D area;\n"
              " flips: LSCM triangles against the chart's orientation; dev_err: area-weighted (N.n - cos t)^2 against\n"
              " each chart's best cone; ratios ours/VSA; greedy: our charts and time without dissolving charts and\n"
              " without the second merge order, SegmentOptions::dissolve_charts / stretch_merge_both_orders)\n");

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
    // Re-segmentation after moving one seed. Cold: segment() on the reused context
    // (adjacency, normals). Warm: a SegmentSession that ran with the seed before re-runs
    // from its previous seeds and proxies and answers known face sets' LSCM checks from its
    // cache. Seeds at a few places, each moved to a neighbouring face.
    std::printf("\nbunny re-segmentation after moving one seed (felt; ms wall / ms CPU of this thread)\n");
    std::printf("%6s %-5s %9s %9s %7s %7s %6s %7s %6s %6s\n", "seed", "run", "wall_ms", "cpu_ms", "charts", "L2",
                "flips", "disks", "solves", "hits");
    double cold_sum = 0, warm_sum = 0, cold_cpu = 0, warm_cpu = 0, warm_max = 0;
    for (std::uint32_t seed_face : {100u, 1000u, 2500u}) {
      SegmentConstraints c;
      c.seeds.push_back({ctx.graph.centroid[seed_face]});
      SegmentSession session(bunny);
      session.segment(c, base);
      c.seeds[0].point_mm = ctx.graph.centroid[ctx.graph.neighbour[seed_face][0]];
      const auto row = [&](const char* run, const SegmentResult& s, double wall, double cpu) {
        const LscmEvaluation e = evaluate_lscm(bunny, s.chart_of_face, s.charts.size());
        std::printf("%6u %-5s %9.1f %9.1f %7zu %7.4f %6zu %7zu %6zu %6zu\n", seed_face, run, wall, cpu, s.charts.size(),
                    e.l2, e.flipped, count_disks(bunny, ctx.graph, s.chart_of_face), s.stats.lscm_solves,
                    s.stats.lscm_cache_hits);
      };
      auto t0 = std::chrono::steady_clock::now();
      double c0 = cpu_ms();
      const SegmentResult cold = segment(ctx, c, base);
      const double cold_ms = ms_since(t0), cold_c = cpu_ms() - c0;
      t0 = std::chrono::steady_clock::now();
      c0 = cpu_ms();
      const SegmentResult warm = session.segment(c, base);
      const double warm_ms = ms_since(t0), warm_c = cpu_ms() - c0;
      if (!warm.stats.warm_start) std::printf("  (the session did not warm-start)\n");
      row("cold", cold, cold_ms, cold_c);
      row("warm", warm, warm_ms, warm_c);
      cold_sum += cold_ms, warm_sum += warm_ms, cold_cpu += cold_c, warm_cpu += warm_c;
      warm_max = std::max(warm_max, warm_ms);
    }
    std::printf("warm/cold: %.3f wall, %.3f CPU; slowest warm re-run %.1f ms wall (target < 50 ms)\n",
                warm_sum / cold_sum, warm_cpu / cold_cpu, warm_max);
    // Interactive preview: the same without the chart-level LSCM check.
    SegmentConstraints c;
    c.seeds.push_back({ctx.graph.centroid[ctx.graph.neighbour[100][0]]});
    SegmentOptions preview = base;
    preview.max_chart_stretch = 0;
    segment(ctx, c, preview);
    const auto t0 = std::chrono::steady_clock::now();
    const SegmentResult p = segment(ctx, c, preview);
    std::printf("bunny cold re-segmentation, stretch check off (preview): %.1f ms (%zu charts)\n", ms_since(t0),
                p.charts.size());
  }
  return 0;
}
