#pragma once
// Cut planning: a sheet of placed patches (outlines, markings, labels) and a cutter
// profile to the tool paths the cutter runs. Pen work first (labels as single-stroke
// Hershey text, seam notches and other markings), then the knife: inner parts before the
// outlines that hold them, travel minimised (order.hpp) or swept forward for roll-fed
// cutters, each closed outline one continuous loop from a corner (passes, overcut,
// lead-in: loop.hpp), small segments merged (polyline_simplify.hpp), and, where the
// firmware does not do it itself (GP-GL sends FC), drag-knife compensation with swivel
// arcs and a blade-orienting pre-cut (drag_knife.hpp). The plan is checked against the
// cut area (UserError saying by how much it does not fit); speeds and forces outside the
// profile's range are clamped with a warning.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "devices/plan/layout_input.hpp"
#include "devices/profile/cutter_profile.hpp"
#include "devices/protocol/toolpath.hpp"

namespace coverit::devices {

enum class Compensation {
  Auto,  ///< on unless the firmware compensates (GP-GL: the driver sends FC with the blade offset)
  On,    ///< always (host side)
  Off,   ///< never
};

struct PlanOptions {
  // Knife ------------------------------------------------------------------------------
  std::string knife = "knife";     ///< tool name of the profile for cuts
  int passes = 1;                  ///< times round each outline without lifting, [1, 20]
  double overcut_mm = 1.0;         ///< cut past the start of each closed outline, mm
  double lead_in_mm = 0;           ///< start this far before the start corner, outside the part, mm
  Compensation compensation = Compensation::Auto;
  std::optional<double> blade_offset_mm;  ///< overrides the profile's knife blade offset, mm
  double swivel_threshold_deg = 10;       ///< corners turning more than this get a swivel arc, degrees
  double arc_tolerance_mm = 0.01;         ///< chord deviation of swivel arcs, mm
  bool precut = true;              ///< with compensation: orient the blade first with a short L-shaped cut in the waste
  double precut_mm = 0;            ///< leg length of the pre-cut, mm; 0: max(2 mm, 5 x blade offset)
  double simplify_tolerance_mm = 0.02;  ///< small-segment merging tolerance, mm
  double corner_deg = 30;          ///< a vertex turning more than this is a corner (start points), degrees
  std::optional<double> speed;     ///< knife speed, profile's unit; absent: the profile's default
  std::optional<double> force;     ///< knife force, profile's unit; absent: the profile's default
  // Pen --------------------------------------------------------------------------------
  std::string pen = "pen";         ///< tool name of the profile for labels and markings
  bool labels = true;              ///< draw the layout's labels
  bool markings = true;            ///< draw the layout's markings (notches)
  bool label_parts = false;        ///< parts without a label get their id written at their centre
  double label_height_mm = 5;      ///< cap height of label_parts text, mm
  std::filesystem::path font;      ///< Hershey .jhf; empty: default_hershey_font()
  std::optional<double> pen_speed; ///< profile's unit; absent: the profile's default
  std::optional<double> pen_force; ///< profile's unit; absent: the profile's default
  // Order ------------------------------------------------------------------------------
  bool optimise_order = true;      ///< false: parts in layout order, each from its first point (baseline)
  bool forward_only = false;       ///< roll-fed: sweep along +y, never travel back more than max_back_mm
  double max_back_mm = 20;         ///< forward-only: largest back move of a travel, mm
  PointMm home{0, 0};              ///< tool position before the job, cut-area mm
  // Fit --------------------------------------------------------------------------------
  PointMm origin_mm{0, 0};         ///< where the sheet's (0, 0) lands in the cut area, mm
  bool mirror = false;             ///< cut from the back (fur, one-sided material): mirror x over the sheet width
  bool rotate = false;             ///< turn the sheet by 90 degrees (its x along the feed)
};

struct PlanStats {
  double cut_mm = 0;     ///< knife-down length (pre-cut included), mm
  double pen_mm = 0;     ///< pen-down length, mm
  double travel_mm = 0;  ///< tool-up length from home through the whole job, mm
  double seconds = 0;    ///< estimate from the profile's speeds (travel at its top speed, 0.1 s per lift)
  std::size_t cut_polylines = 0;
  std::size_t pen_polylines = 0;
  std::size_t swivels = 0;        ///< swivel arcs inserted
  double max_back_mm = 0;         ///< largest back move of a knife travel (forward-only measure), mm
};

struct CutPlan {
  /// Run in this order (one driver run each): the pen step when there is pen work, then the knife.
  std::vector<ToolPath> steps;
  /// Per step, per polyline: the part index it belongs to (SIZE_MAX: pre-cut or loose marking).
  std::vector<std::vector<std::size_t>> owners;
  std::vector<PolylineMm> travel;  ///< tool-up moves in order (preview)
  bool compensated = false;        ///< host-side drag-knife compensation applied
  double blade_offset_mm = 0;
  PlanStats stats;
  std::vector<std::string> diagnostics;  ///< warnings (clamped speeds, skipped pen work, ...)
};

/// Throws UserError on bad options or a layout that does not fit the cut area.
CutPlan plan_cuts(const LayoutSheet& sheet, const CutterProfile& profile, const PlanOptions& options = {});

/// The plan drawn to scale (cuts red, pen green, travel dashed grey, pre-cut orange).
std::string plan_svg(const CutPlan& plan, const CutterProfile& profile);

/// Speed of a profile value in mm/s (cm/s, mm/s, mm/min; "level" read as cm/s).
double speed_mm_per_s(const CutterProfile& profile, double value);

}  // namespace coverit::devices
