// bench_flatten: our flattening (LSCM start, own ARAP, splits, seam matching) against
// plain CGAL LSCM and CGAL ARAP (ARAP_parameterizer_3) on the same charts, in the same run.
//
// Two kinds of input charts per mesh (meshes scaled to 100 mm like bench_segment):
//   seg      real segmentation (core/segment, D-Charts) with the material's tolerance
//   cover    what `coverit cover` makes: seg, then flattening's splits fed back to
//            segmentation as hard seams (core/project/pipeline.hpp, resegment_rounds)
//   standin  region growing by normal deviation (tests/support/standin_charts.hpp)
// The baselines run on our final patches' face sets (the same disks), scaled to true
// area, measured with the same stretch code; "worse" counts patches whose L2 is above
// plain LSCM's on the same patch.
// Usage: bench_flatten [--only seg|cover|standin] [--mesh NAME] [DATA_DIR] [MAX_ANGLE_DEG]
// (defaults: both, all meshes, data/, 40).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "core/flatten/cgal_param.hpp"
#include "core/flatten/charts.hpp"
#include "core/flatten/flatten.hpp"
#include "core/flatten/simple_polygon.hpp"
#include "core/material/material.hpp"
#include "core/project/pipeline.hpp"
#include "core/project/project.hpp"
#include "core/segment/segment.hpp"
#include "core/mesh/mesh_io.hpp"
#include "tests/support/standin_charts.hpp"

using namespace coverit;
namespace fs = std::filesystem;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Stats {
  std::size_t charts = 0, flips = 0, overlaps = 0, failed = 0;
  double worst_l2 = 0, mean_l2 = 0, worst_linf = 0, mean_linf = 0, worst_seam = 0, ms = 0;
  std::size_t charts_over_l2 = 0;  // charts with L2 > 1.02
  std::size_t worse_than_lscm = 0;  // ours only: patches with L2 above plain LSCM's on the same patch
  double worst_excess = 0;          // ours only: largest (our L2 − LSCM's L2) on such a patch
  std::vector<double> l2;           // per chart
};

void add_chart(Stats& s, const ChartDistortion& d, bool overlap) {
  ++s.charts;
  s.flips += d.flipped;
  s.overlaps += overlap ? 1 : 0;
  s.worst_l2 = std::max(s.worst_l2, d.l2_stretch);
  s.worst_linf = std::max(s.worst_linf, d.linf_stretch);
  s.mean_l2 += d.l2_stretch;
  s.mean_linf += d.linf_stretch;
  s.l2.push_back(d.l2_stretch);
  if (d.l2_stretch > 1.02) ++s.charts_over_l2;
}
void finish(Stats& s) {
  if (s.charts) {
    s.mean_l2 /= static_cast<double>(s.charts);
    s.mean_linf /= static_cast<double>(s.charts);
  }
}

// A CGAL parameterization, scaled to true area, measured as ours are.
Stats baseline(const Mesh& m, const FlattenResult& r, bool arap) {
  Stats s;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::pair<ChartMesh, CgalParamResult>> results;
  for (const Patch& p : r.patches) {
    ChartMesh c = extract_chart(m, p.faces);
    CgalParamResult u = arap ? cgal_arap(c.vertices, c.faces) : cgal_lscm(c.vertices, c.faces);
    results.emplace_back(std::move(c), std::move(u));
  }
  s.ms = ms_since(t0);
  for (auto& [c, u] : results) {
    if (!u.ok) {
      ++s.failed;
      s.l2.push_back(1e9);
      continue;
    }
    ChartDistortion d0 = chart_distortion(c.vertices, c.faces, u.uv);
    const double k = d0.area_2d != 0 ? std::sqrt(std::abs(d0.area_3d / d0.area_2d)) : 1;
    for (Vec2& q : u.uv) q = Vec2{d0.area_2d < 0 ? -q.x : q.x, q.y} * k;
    const ChartDistortion d = chart_distortion(c.vertices, c.faces, u.uv);
    std::vector<Vec2> poly;
    for (VertexIndex v : c.boundary_loops.front()) poly.push_back(u.uv[v]);
    add_chart(s, d, !check_simple_polygon(poly).simple);
  }
  finish(s);
  return s;
}

void row(const char* mesh, const char* method, const Stats& s, std::size_t splits) {
  std::printf("%-13s %-14s %6zu %6zu %8.4f %8.4f %8.4f %8.4f %7.3f %6zu %6zu %6zu %6zu %9.1f\n", mesh, method, s.charts,
              splits, s.worst_l2, s.mean_l2, s.worst_linf, s.mean_linf, 100 * s.worst_seam, s.flips, s.overlaps,
              s.charts_over_l2, s.worse_than_lscm, s.ms);
}

Stats ours_stats(const FlattenResult& r, double ms) {
  Stats s;
  s.ms = ms;
  for (const Patch& pt : r.patches) add_chart(s, pt.distortion, pt.self_overlap);
  s.worst_seam = r.max_length_mismatch;
  finish(s);
  return s;
}

// One flattening's row, with the CGAL baselines on the same patches when asked.
void report_set(const Mesh& m, const std::string& name, const std::string& kind, const FlattenResult& r, double ms,
                int input_charts, const Material& mat, bool baselines) {
  Stats ours = ours_stats(r, ms);
  const std::string label = kind + "/" + mat.name;
  if (!baselines) {
    row(name.c_str(), label.c_str(), ours, r.splits.size());
    std::printf("%-13s %-14s (input charts %d, splits after seams %d, seam rounds %d)\n", name.c_str(), "",
                input_charts, r.revalidation_splits, r.seam_rounds);
    return;
  }
  const Stats lscm = baseline(m, r, false);
  for (std::size_t i = 0; i < ours.l2.size() && i < lscm.l2.size(); ++i)
    if (ours.l2[i] > lscm.l2[i]) {
      ++ours.worse_than_lscm;
      ours.worst_excess = std::max(ours.worst_excess, ours.l2[i] - lscm.l2[i]);
    }
  row(name.c_str(), label.c_str(), ours, r.splits.size());
  std::printf("%-13s %-14s (input charts %d, splits after seams %d, seam rounds %d)\n", name.c_str(), "",
              input_charts, r.revalidation_splits, r.seam_rounds);
  row(name.c_str(), (kind + "/cgal-lscm").c_str(), lscm, 0);
  const Stats arap = baseline(m, r, true);
  row(name.c_str(), (kind + "/cgal-arap").c_str(), arap, 0);
  std::printf("%-13s ratios: mean L2 ours/lscm %.4f, ours/arap %.4f; time ours/cgal-arap %.3f; worst L2 excess over "
              "lscm on one patch %.3g\n",
              name.c_str(), ours.mean_l2 / lscm.mean_l2, ours.mean_l2 / arap.mean_l2, ours.ms / arap.ms,
              ours.worst_excess);
}

// Our flattening of `ids` with one material; baselines when asked (felt).
void run_set(const Mesh& m, const std::string& name, const std::string& kind, const std::vector<int>& ids,
             const Material& mat, bool baselines) {
  int k = 0;
  for (int id : ids) k = std::max(k, id + 1);
  FlattenOptions o;
  o.material = mat;
  const auto t0 = std::chrono::steady_clock::now();
  const FlattenResult r = flatten({m, ids}, o);
  report_set(m, name, kind, r, ms_since(t0), k, mat, baselines);
}

// What `coverit cover` makes: segmentation, flattening, and flattening's splits fed back
// to segmentation as hard seams (CoverOptions::resegment_rounds); the time is all of it.
void run_cover_set(const Mesh& m, const std::string& name, const std::string& material, bool baselines) {
  Project project;
  project.material = material;
  CoverOptions o;
  o.make_print = false;
  o.make_guide = false;
  o.nest_seconds = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const CoverResult c = run_cover(m, project, o);
  const double ms = ms_since(t0);
  const Resegmentation& rs = c.resegmentation;
  std::printf("%-13s %-14s cover (%s): re-segmented %d rounds with %zu seam edges, patches %zu -> %zu, splits %zu -> "
              "%zu, %s\n",
              name.c_str(), "", material.c_str(), rs.rounds, rs.seam_edges, rs.patches_before, rs.patches_after,
              rs.splits_before, rs.splits_after, rs.accepted ? "kept" : "first kept");
  report_set(m, name, "cover", c.flattening, ms, static_cast<int>(c.segmentation.charts.size()), c.material, baselines);
}

}  // namespace

int main(int argc, char** argv) {
  std::string only, only_mesh;
  std::vector<std::string> pos;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--only") && i + 1 < argc) only = argv[++i];
    else if (!std::strcmp(argv[i], "--mesh") && i + 1 < argc) only_mesh = argv[++i];
    else pos.emplace_back(argv[i]);
  }
  const fs::path data = !pos.empty() ? fs::path(pos[0]) : fs::path("data");
  const double angle = pos.size() > 1 ? std::stod(pos[1]) : 40.0;
  const std::vector<std::pair<std::string, std::string>> meshes = {{"bunny", "meshes/bunny.obj"},
                                                                   {"cow", "meshes/cgal/cow.off"},
                                                                   {"elephant", "meshes/cgal/elephant.off"},
                                                                   {"bunny00", "meshes/cgal/bunny00.off"}};
  const Material felt = find_material("felt"), paper = find_material("paper");
  std::printf("felt: L2 <= %.3f, Linf <= %.3f; paper: L2 <= %.3f, Linf <= %.3f; stand-in: normal deviation <= %.0f deg\n",
              felt.max_l2_stretch(), felt.max_linf_stretch, paper.max_l2_stretch(), paper.max_linf_stretch, angle);
  std::printf("%-13s %-14s %6s %6s %8s %8s %8s %8s %7s %6s %6s %6s %6s %9s\n", "mesh", "charts/method", "charts",
              "splits", "L2 max", "L2 mean", "Linf max", "Linf avg", "seam %", "flips", "ovl", ">1.02", "worse", "ms");
  for (const auto& [name, rel] : meshes) {
    if (!only_mesh.empty() && only_mesh != name) continue;
    const fs::path p = data / rel;
    if (!fs::exists(p)) {
      std::printf("%s: missing\n", p.c_str());
      return 1;
    }
    LoadOptions lo;
    lo.size_mm = 100.0;
    const Mesh m = load_mesh(p, lo).mesh;
    if (only.empty() || only == "seg") {
      const SegmentContext ctx = prepare_segmentation(m);
      for (const Material* mat : {&felt, &paper}) {
        const auto t0 = std::chrono::steady_clock::now();
        const SegmentResult s = segment(ctx, {}, segment_options_for(*mat));
        std::printf("%-13s %-14s segmentation (%s, tolerance %.3f): %zu charts in %.0f ms\n", name.c_str(), "",
                    mat->name.c_str(), mat->dev_tolerance, s.charts.size(), ms_since(t0));
        const std::vector<int> ids(s.chart_of_face.begin(), s.chart_of_face.end());
        run_set(m, name, "seg", ids, *mat, mat == &felt);
      }
    }
    if (only.empty() || only == "cover") {
      run_cover_set(m, name, "felt", true);
      run_cover_set(m, name, "paper", false);
    }
    if (only.empty() || only == "standin") {
      const std::vector<int> ids = standin::charts_by_normal(m, angle);
      run_set(m, name, "standin", ids, felt, true);
      run_set(m, name, "standin", ids, paper, false);
    }
  }
  return 0;
}
