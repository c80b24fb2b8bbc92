// bench_flatten: our flattening (LSCM start, own ARAP, splits, seam matching) against
// plain CGAL LSCM and CGAL ARAP (ARAP_parameterizer_3) on the same charts, in the same run.
//
// Charts are STAND-INS until segmentation lands (tests/support/standin_charts.hpp: region
// growing by normal deviation). The baselines run on our final patches' face sets (the
// same disks), scaled to true area, measured with the same stretch code.
// Usage: bench_flatten [DATA_DIR] [MAX_ANGLE_DEG] (defaults: data/, 40).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/flatten/cgal_param.hpp"
#include "core/flatten/charts.hpp"
#include "core/flatten/flatten.hpp"
#include "core/flatten/simple_polygon.hpp"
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
};

void add_chart(Stats& s, const ChartDistortion& d, bool overlap) {
  ++s.charts;
  s.flips += d.flipped;
  s.overlaps += overlap ? 1 : 0;
  s.worst_l2 = std::max(s.worst_l2, d.l2_stretch);
  s.worst_linf = std::max(s.worst_linf, d.linf_stretch);
  s.mean_l2 += d.l2_stretch;
  s.mean_linf += d.linf_stretch;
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
  std::printf("%-13s %-12s %6zu %6zu %8.4f %8.4f %8.4f %8.4f %7.3f %6zu %6zu %6zu %9.1f\n", mesh, method, s.charts,
              splits, s.worst_l2, s.mean_l2, s.worst_linf, s.mean_linf, 100 * s.worst_seam, s.flips, s.overlaps,
              s.charts_over_l2, s.ms);
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path data = argc > 1 ? fs::path(argv[1]) : fs::path("data");
  const double angle = argc > 2 ? std::stod(argv[2]) : 40.0;
  const std::vector<std::string> meshes = {"meshes/bunny.obj", "meshes/cgal/cow.off", "meshes/cgal/elephant.off",
                                           "meshes/cgal/bunny00.off"};
  std::printf("stand-in charts: region growing, normal deviation <= %.0f deg\n", angle);
  std::printf("%-13s %-12s %6s %6s %8s %8s %8s %8s %7s %6s %6s %6s %9s\n", "mesh", "method", "charts", "splits",
              "L2 max", "L2 mean", "Linf max", "Linf avg", "seam %", "flips", "ovl", ">1.02", "ms");
  for (const std::string& rel : meshes) {
    const fs::path p = data / rel;
    if (!fs::exists(p)) {
      std::printf("%s: missing\n", p.c_str());
      return 1;
    }
    const Mesh m = load_mesh(p).mesh;
    const std::string name = p.filename().string();
    const std::vector<int> ids = standin::charts_by_normal(m, angle);
    int k = 0;
    for (int id : ids) k = std::max(k, id + 1);
    for (const char* mat : {"felt", "paper"}) {
      FlattenOptions o;
      o.material = material_limits(mat);
      const auto t0 = std::chrono::steady_clock::now();
      const FlattenResult r = flatten({m, ids}, o);
      Stats ours;
      ours.ms = ms_since(t0);
      for (const Patch& pt : r.patches) add_chart(ours, pt.distortion, pt.self_overlap);
      ours.worst_seam = r.max_length_mismatch;
      finish(ours);
      row(name.c_str(), (std::string("ours/") + mat).c_str(), ours, r.splits.size());
      if (std::string(mat) == "paper") continue;
      std::printf("%-13s %-12s (input stand-in charts: %d)\n", name.c_str(), "", k);
      const Stats lscm = baseline(m, r, false);
      row(name.c_str(), "cgal-lscm", lscm, 0);
      const Stats arap = baseline(m, r, true);
      row(name.c_str(), "cgal-arap", arap, 0);
      std::printf("%-13s ratios: mean L2 ours/lscm %.4f, ours/arap %.4f; time ours/cgal-arap %.3f\n", name.c_str(),
                  ours.mean_l2 / lscm.mean_l2, ours.mean_l2 / arap.mean_l2, ours.ms / arap.ms);
    }
  }
  return 0;
}
