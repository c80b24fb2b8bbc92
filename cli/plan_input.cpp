#include "cli/plan_input.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/common/error.hpp"
#include "core/material/material.hpp"
#include "devices/plan/svg_input.hpp"

namespace coverit::cli {

void PlanCliOptions::add_to(CLI::App& app) {
  app.add_option("--material", material, "Material preset whose cut settings (passes, overcut, speed, force, from-back) apply");
  app.add_option("--passes", passes, "Times round each outline without lifting (felt, leather: 2-3)");
  app.add_option("--overcut-mm", overcut_mm, "Cut this far past the start of each closed outline (mm)");
  app.add_option("--lead-in-mm", lead_in_mm, "Start this far before the start corner, outside the part (mm)");
  app.add_option("--compensation", compensation, "Drag-knife compensation: auto (unless the firmware does it: GP-GL), on, off");
  app.add_option("--blade-offset-mm", blade_offset_mm, "Blade offset (mm), instead of the profile's");
  app.add_flag("--no-precut", no_precut, "No blade-orienting pre-cut in the waste");
  app.add_flag("--forward-only", forward_only, "Roll-fed: sweep along the feed, never travel back more than --max-back-mm");
  app.add_option("--max-back-mm", max_back_mm, "With --forward-only: the largest back move (mm)");
  app.add_flag("--no-labels", no_labels, "Do not write labels with the pen");
  app.add_flag("--no-markings", no_markings, "Do not draw markings (notches) with the pen");
  app.add_flag("--label-parts", label_parts, "Write each part's id at its centre when it has no label");
  app.add_flag("--mirror", mirror, "Cut from the back (fur, one-sided material): mirror over the sheet width");
  app.add_flag("--rotate", rotate, "Turn the sheet 90 degrees (its x along the feed)");
  app.add_flag("--no-optimise", no_optimise, "Layout order, each part from its first point (no travel optimisation)");
  app.add_option("--origin-mm", origin_mm, "X,Y: where the sheet's corner goes in the cut area (mm)")->delimiter(',')->expected(2);
  app.add_option("--pen-speed", pen_speed, "Pen speed in the profile's unit");
  app.add_option("--pen-force", pen_force, "Pen force in the profile's unit");
  app.add_option("--font", font, "Hershey .jhf font for labels (default: Roman simplex of hershey-fonts-data)");
}

devices::PlanOptions PlanCliOptions::to_options(std::optional<double> speed, std::optional<double> force,
                                                const devices::CutterProfile& profile) const {
  devices::PlanOptions o;
  auto bad = [](const std::string& opt, const std::string& what) { return UserError(opt, 0, what); };
  if (passes && (*passes < 1 || *passes > 20)) throw bad("--passes", std::to_string(*passes) + " is out of range [1, 20]");
  if (overcut_mm && !(*overcut_mm >= 0 && *overcut_mm <= 100)) throw bad("--overcut-mm", "must be in [0, 100]");
  if (!material.empty()) {
    const CutSettings c = find_material(material).cut_settings(profile.protocol);
    o.passes = c.passes;
    o.overcut_mm = c.overcut_mm;
    o.speed = c.speed;
    o.force = c.force;
    o.mirror = c.from_back;
    if (c.marking_tool == "none") o.labels = o.markings = false;
    else o.pen = c.marking_tool;
  }
  if (!(lead_in_mm >= 0 && lead_in_mm <= 50)) throw bad("--lead-in-mm", "must be in [0, 50]");
  if (!(max_back_mm >= 0)) throw bad("--max-back-mm", "must not be negative");
  if (blade_offset_mm && !(*blade_offset_mm >= 0 && *blade_offset_mm <= 10)) throw bad("--blade-offset-mm", "must be in [0, 10]");
  if (passes) o.passes = *passes;
  if (overcut_mm) o.overcut_mm = *overcut_mm;
  o.lead_in_mm = lead_in_mm;
  if (compensation == "auto") o.compensation = devices::Compensation::Auto;
  else if (compensation == "on") o.compensation = devices::Compensation::On;
  else if (compensation == "off") o.compensation = devices::Compensation::Off;
  else throw bad("--compensation", "'" + compensation + "' is not auto, on or off");
  o.blade_offset_mm = blade_offset_mm;
  o.precut = !no_precut;
  o.forward_only = forward_only;
  o.max_back_mm = max_back_mm;
  if (no_labels) o.labels = false;
  if (no_markings) o.markings = false;
  o.label_parts = label_parts;
  if (mirror) o.mirror = true;
  o.rotate = rotate;
  o.optimise_order = !no_optimise;
  if (origin_mm.size() == 2) {
    if (!std::isfinite(origin_mm[0]) || !std::isfinite(origin_mm[1]) || origin_mm[0] < 0 || origin_mm[1] < 0)
      throw bad("--origin-mm", "must be two numbers >= 0");
    o.origin_mm = {origin_mm[0], origin_mm[1]};
  }
  if (speed) o.speed = speed;
  if (force) o.force = force;
  o.pen_speed = pen_speed;
  o.pen_force = pen_force;
  o.font = font;
  return o;
}

devices::LayoutSheet load_cut_sheet(const std::string& file, std::size_t sheet, std::vector<devices::PolylineMm>* open_paths) {
  if (file.size() >= 5 && file.compare(file.size() - 5, 5, ".json") == 0) {
    auto sheets = devices::read_layout(file);
    if (sheet >= sheets.size())
      throw UserError(file, 0, "--sheet " + std::to_string(sheet) + ": the layout has " + std::to_string(sheets.size()) + " sheet(s)");
    return std::move(sheets[sheet]);
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UserError(file, 0, "cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (devices::is_layout_svg(text)) return devices::parse_layout_svg(text, file);
  devices::LayoutSheet s;
  for (devices::PolylineMm& p : devices::parse_svg_polylines(text, file)) {
    const bool closed = p.size() >= 4 && p.front() == p.back();
    for (const devices::PointMm& q : p) s.width_mm = std::max(s.width_mm, q.x), s.length_mm = std::max(s.length_mm, q.y);
    if (closed) {
      s.part_ids.push_back(std::to_string(s.outlines.size()));
      s.outlines.push_back(std::move(p));
    } else if (open_paths) {
      open_paths->push_back(std::move(p));
    }
  }
  s.markings.resize(s.outlines.size());
  s.labels.resize(s.outlines.size());
  return s;
}

}  // namespace coverit::cli
