// coverit plan LAYOUT --device PROFILE [--svg FILE]: plans the tool paths of a layout for
// a cutter (devices/plan) without sending anything: prints the cut, pen and travel
// lengths and the estimated time from the profile's speeds, and draws the paths.
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands/commands.hpp"
#include "cli/plan_input.hpp"
#include "core/common/error.hpp"
#include "devices/plan/plan.hpp"

namespace coverit::cli {
namespace {

struct PlanArgs {
  std::string file;
  std::string device;
  std::string svg;
  std::string profiles;
  std::size_t sheet = 0;
  std::optional<double> speed, force;
  bool json = false;
  PlanCliOptions plan;
};

int run_plan(const PlanArgs& a) {
  const auto dir = a.profiles.empty() ? devices::default_cutter_profile_dir() : std::filesystem::path(a.profiles);
  std::string id = a.device;
  if (id.rfind("sim:", 0) == 0) id = id.substr(4);
  if (const auto at = id.find('@'); at != std::string::npos) id = id.substr(0, at);
  const devices::CutterProfile profile = devices::find_cutter_profile(dir, id);
  const devices::LayoutSheet sheet = load_cut_sheet(a.file, a.sheet);
  if (sheet.outlines.empty()) throw UserError(a.file, 0, "no closed outlines to plan");
  const devices::CutPlan plan = devices::plan_cuts(sheet, profile, a.plan.to_options(a.speed, a.force, profile));
  if (!a.svg.empty()) {
    std::ofstream out(a.svg, std::ios::binary);
    if (!out) throw UserError(a.svg, 0, "cannot write");
    out << devices::plan_svg(plan, profile);
  }
  const devices::PlanStats& s = plan.stats;
  if (a.json) {
    nlohmann::json j{{"device", profile.id},
                     {"parts", sheet.outlines.size()},
                     {"cut_mm", s.cut_mm},
                     {"pen_mm", s.pen_mm},
                     {"travel_mm", s.travel_mm},
                     {"seconds", s.seconds},
                     {"cut_polylines", s.cut_polylines},
                     {"pen_polylines", s.pen_polylines},
                     {"swivels", s.swivels},
                     {"compensated", plan.compensated},
                     {"blade_offset_mm", plan.blade_offset_mm},
                     {"max_back_mm", s.max_back_mm},
                     {"diagnostics", plan.diagnostics}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "plan for " << profile.id << ": " << sheet.outlines.size() << " parts\n"
              << "  cut     " << s.cut_mm << " mm in " << s.cut_polylines << " paths" << (plan.compensated ? " (drag-knife compensated, " : " (")
              << s.swivels << " swivels)\n"
              << "  pen     " << s.pen_mm << " mm in " << s.pen_polylines << " strokes\n"
              << "  travel  " << s.travel_mm << " mm\n"
              << "  time    " << s.seconds << " s (estimate)\n";
    for (const std::string& d : plan.diagnostics) std::cout << "  warning: " << d << "\n";
  }
  return kOk;
}

}  // namespace

void register_plan(CLI::App& app, GlobalOptions& g) {
  (void)g;
  auto args = std::make_shared<PlanArgs>();
  CLI::App* sub = app.add_subcommand("plan", "Plan the tool paths of a layout for a cutter: lengths, time, and an SVG of cuts, pen and travel");
  sub->add_option("LAYOUT", args->file, "Layout .json, a Cover-it layout.svg, or an SVG of closed outlines (mm)")->required();
  sub->add_option("--device", args->device, "Cutter profile id (firmware_profiles/cutters)")->required();
  sub->add_option("--svg", args->svg, "Write the tool paths here");
  sub->add_option("--sheet", args->sheet, "With a layout JSON: the sheet (0-based)");
  sub->add_option("--speed", args->speed, "Knife speed in the profile's unit (clamped to its range)");
  sub->add_option("--force", args->force, "Knife force in the profile's unit (clamped to its range)");
  sub->add_option("--profiles", args->profiles, "Folder of cutter profiles");
  sub->add_flag("--json", args->json, "Print one JSON object");
  args->plan.add_to(*sub);
  sub->callback([args] {
    const int rc = run_plan(*args);
    if (rc != kOk) throw CLI::RuntimeError(rc);
  });
}

}  // namespace coverit::cli
