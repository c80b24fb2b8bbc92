#pragma once
// What `coverit plan` and `coverit cut` share: reading the cut input (layout JSON, a
// Cover-it layout.svg, or a plain SVG of closed outlines) and the planner's options.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "devices/plan/plan.hpp"

namespace coverit::cli {

struct PlanCliOptions {
  std::optional<int> passes;          // absent: the material's, else 1
  std::optional<double> overcut_mm;   // absent: the material's, else 1 mm
  std::string material;               // preset whose <cut> settings apply
  double lead_in_mm = 0;
  std::string compensation = "auto";
  std::optional<double> blade_offset_mm;
  bool no_precut = false;
  bool forward_only = false;
  double max_back_mm = 20;
  bool no_labels = false;
  bool no_markings = false;
  bool label_parts = false;
  bool mirror = false;
  bool rotate = false;
  bool no_optimise = false;
  std::vector<double> origin_mm;
  std::optional<double> pen_speed, pen_force;
  std::string font;

  void add_to(CLI::App& app);
  /// Checked options (UserError naming the option).
  /// Checked options (UserError naming the option); the material's cut settings for the
  /// profile's family fill in what the command line leaves open.
  devices::PlanOptions to_options(std::optional<double> speed, std::optional<double> force, const devices::CutterProfile& profile) const;
};

/// One sheet to plan: layout .json (sheet N), a Cover-it layout .svg, or a plain SVG
/// whose closed paths become the parts. `open_paths` receives the plain SVG's open paths.
devices::LayoutSheet load_cut_sheet(const std::string& file, std::size_t sheet, std::vector<devices::PolylineMm>* open_paths = nullptr);

}  // namespace coverit::cli
