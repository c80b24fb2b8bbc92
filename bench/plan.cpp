// bench_plan LAYOUT [PROFILE]: travel of the cut planner's order against the naive one
// (parts in layout order, each started at its first point) on a real layout, e.g. the
// bunny's: `coverit cover data/meshes/bunny.obj --size-mm 100 --material felt --out /tmp/bunny`
// then `bench_plan /tmp/bunny/layout.svg`. Prints a table and the ratio ours / naive.
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

#include "devices/plan/plan.hpp"

using namespace coverit::devices;

int main(int argc, char** argv) {
  const std::string file = argc > 1 ? argv[1] : "/tmp/bunny/layout.svg";
  const std::string id = argc > 2 ? argv[2] : "graphtec-ce6000-hpgl";
  try {
    const CutterProfile profile = find_cutter_profile(std::filesystem::path(COVERIT_BENCH_SOURCE_DIR) / "firmware_profiles" / "cutters", id);
    const LayoutSheet sheet = file.ends_with(".json") ? read_layout(file).at(0) : read_layout_svg(file);
    std::printf("layout %s: %zu parts, %.1f x %.1f mm; profile %s\n\n", file.c_str(), sheet.outlines.size(), sheet.width_mm, sheet.length_mm,
                profile.id.c_str());
    struct Row {
      const char* name;
      PlanOptions o;
    };
    PlanOptions naive, ours, fwd, naive_pen, ours_pen;
    for (PlanOptions* o : {&naive, &ours, &fwd}) o->labels = o->markings = false;
    naive.optimise_order = false;
    naive_pen.optimise_order = false;
    fwd.forward_only = true;
    fwd.max_back_mm = 20;
    const Row rows[] = {{"knife: naive (layout order, first points)", naive},
                        {"knife: ours (NN + 2-opt/Or-opt + start DP)", ours},
                        {"knife: ours, forward-only (max back 20 mm)", fwd},
                        {"whole job with pen: naive", naive_pen},
                        {"whole job with pen: ours", ours_pen}};
    std::printf("| %-44s | %10s | %10s | %10s | %8s | %8s | %8s |\n", "order", "travel mm", "cut mm", "pen mm", "est. s", "back mm", "plan ms");
    std::printf("|%s|%s|%s|%s|%s|%s|%s|\n", std::string(46, '-').c_str(), std::string(12, '-').c_str(), std::string(12, '-').c_str(),
                std::string(12, '-').c_str(), std::string(10, '-').c_str(), std::string(10, '-').c_str(), std::string(10, '-').c_str());
    double travel[5] = {};
    int k = 0;
    for (const Row& r : rows) {
      const auto t0 = std::chrono::steady_clock::now();
      const CutPlan p = plan_cuts(sheet, profile, r.o);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      travel[k++] = p.stats.travel_mm;
      std::printf("| %-44s | %10.1f | %10.1f | %10.1f | %8.1f | %8.2f | %8.1f |\n", r.name, p.stats.travel_mm, p.stats.cut_mm, p.stats.pen_mm,
                  p.stats.seconds, p.stats.max_back_mm, ms);
    }
    std::printf("\nratio knife travel ours / naive: %.3f (target <= 0.60)\n", travel[1] / travel[0]);
    std::printf("ratio whole-job travel ours / naive: %.3f\n", travel[4] / travel[3]);
    return travel[1] / travel[0] <= 0.60 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_plan: %s\n", e.what());
    return 2;
  }
}
