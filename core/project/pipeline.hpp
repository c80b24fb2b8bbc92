#pragma once
// The whole job for one material: mesh + project → charts → patches → layout → print.
// Each stage is the free function of its folder; this runs them in order with the
// material's parameters, and keeps every intermediate result so callers (the CLI's
// `cover`, later the daemon) can write what they need.
#include <optional>
#include <string>
#include <vector>

#include "core/common/progress.hpp"
#include "core/export/patch_layout.hpp"
#include "core/flatten/flatten.hpp"
#include "core/flatten/outline.hpp"
#include "core/guide/guide.hpp"
#include "core/material/material.hpp"
#include "core/mesh/mesh.hpp"
#include "core/nest/nest.hpp"
#include "core/print/groove.hpp"
#include "core/print/offset.hpp"
#include "core/project/project.hpp"
#include "core/segment/segment.hpp"

namespace coverit {

struct CoverOptions {
  bool make_print = true;         ///< compute the inward offset (the print); off: patches only
  bool make_guide = true;         ///< colours, fold poses and assembly order
  double glue_mm = 0.0;           ///< added to the material thickness for the offset, mm, ≥ 0
  double offset_voxel_mm = 0;     ///< offset grid spacing, mm; 0 = automatic
  double groove_width_mm = 0.8;   ///< width of the grooves etched along the patch seams, mm, > 0
  double groove_depth_mm = 0.6;   ///< their depth, mm, ≥ 0; 0 = no grooves
  double allowance_mm = 0;        ///< seam allowance around each patch, mm, ≥ 0
  double sheet_width_mm = 500;    ///< roll width the patches are nested on, mm, > 0
  /// Nesting time budget, s (on 2 threads); 0 = shelf layout (patches in rows, no search).
  double nest_seconds = 5;
  double spacing_mm = 2;          ///< gap between nested patches (kerf and handling), mm, ≥ 0
  double margin_mm = 5;           ///< gap to the roll edges, mm, ≥ 0
  bool mirror = false;            ///< allow mirrored patches (two-sided materials only)
  /// Outlines are simplified (Douglas–Peucker) by this much, then grown by it, before
  /// nesting, so the nested shape always contains the real one, mm, > 0.
  double nest_simplify_mm = 0.5;
  /// Before that, notches of the outline up to this deep are filled (only ever adds area),
  /// mm, ≥ 0: the zigzag of an outline along mesh edges holds no other part, and every
  /// reflex corner costs the nester time. 0 = keep every notch.
  double nest_notch_mm = 1.0;
  /// Rounds of feeding flattening's splits back to segmentation: the cut of every split
  /// becomes a hard seam, the mesh is segmented and flattened again, and the new patches
  /// are kept when they are fewer (or as many, from fewer splits). 0 = never re-segment.
  int resegment_rounds = 3;
  ProgressFn progress;            ///< stages "segment", "flatten", "layout", "print", "grooves: …", "guide"
};

struct CoverTimings {
  double segment_ms = 0, flatten_ms = 0, layout_ms = 0, print_ms = 0, groove_ms = 0, guide_ms = 0;
};

/// What feeding flattening's splits back to segmentation did (CoverOptions::resegment_rounds).
struct Resegmentation {
  int rounds = 0;                 ///< segment + flatten re-runs done
  std::size_t seam_edges = 0;     ///< mesh edges of the split cuts given to segmentation as hard seams
  std::size_t patches_before = 0; ///< patches of the first flattening
  std::size_t splits_before = 0;  ///< its splits
  std::size_t patches_after = 0;  ///< patches of the result kept
  std::size_t splits_after = 0;   ///< its splits
  bool accepted = false;          ///< a re-segmented result replaced the first one
};

struct CoverResult {
  Material material;              ///< the preset with the project's overrides applied
  SegmentResult segmentation;
  FlattenResult flattening;
  Resegmentation resegmentation;
  std::vector<PatchOutline> outlines;
  GridLayout layout;              ///< patches on the roll (nested; shelf layout if nesting is off)
  double layout_utilization = 0;  ///< patch area ÷ (roll width × used length)
  std::optional<nest::NestResult> nesting;  ///< the nester's result (nullopt: shelf layout)
  std::optional<OffsetResult> print;  ///< nullopt when make_print is off or the mesh is open
  /// The print with grooves along the patch seams (nullopt: no print, depth 0, or the
  /// offset failed its check). The mesh to write is print_mesh().
  std::optional<EtchResult> grooves;
  const Mesh* print_mesh() const { return grooves ? &grooves->mesh : (print ? &print->mesh : nullptr); }
  std::optional<Guide> guide;     ///< nullopt when make_guide is off
  CoverTimings timings;
  std::vector<std::string> diagnostics;  ///< one line each, for the user
};

/// Runs every stage. Throws UserError for bad options or input (naming what), Cancelled
/// through `progress`. An open mesh gets patches but no print (a diagnostic says why).
CoverResult run_cover(const Mesh& mesh, const Project& project, const CoverOptions& options = {});

/// The nesting problem of the outlines on the roll (options: sheet_width_mm, spacing_mm,
/// margin_mm, mirror, nest_simplify_mm): one item per outline (simplified, then grown by
/// nest_simplify_mm), rotations from the material's grain, and last the 50 mm
/// calibration square.
nest::Problem nest_problem(const std::vector<PatchOutline>& outlines, const Material& material, const CoverOptions& options = {});

/// The drawing of a nesting of nest_problem()'s items (the roll is sheet_width_mm wide).
GridLayout nested_layout(const std::vector<PatchOutline>& outlines, const nest::NestResult& nesting, double sheet_width_mm);

/// Area of a closed polygon (positive when counter-clockwise), mm².
double polygon_area(const std::vector<Vec2>& poly);

}  // namespace coverit
