#pragma once
// Irregular nesting: place copies of simple polygons on a strip of fixed width and open
// length (a roll), or on sheets of fixed size, without overlap, with spacing (kerf),
// margin, allowed rotations, grain, mirroring, locked parts and forbidden regions.
//
// Coordinates: x runs along the open length of the strip (or the sheet's length), y
// across its fixed width, both in mm. A placed part is its item's polygon, mirrored
// (x -> -x) when `mirrored`, rotated counter-clockwise about the origin by
// `rotation_deg`, then translated by `translation`.
//
// The algorithm (nest.cpp, engine.cpp): an initial layout by bottom-left fill on
// no-fit polygons (Clipper Minkowski sums on integer coordinates), then a strip-shrinking
// search that separates overlapping parts by guided local search (penetration depth on
// the no-fit polygons, penalty weights on persistently overlapping pairs), one
// independent search per thread. Every returned layout has been checked exactly
// (check_layout) on integer coordinates; an invalid layout is never returned.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/common/progress.hpp"

namespace coverit::nest {

/// A point or vector in mm.
struct Point {
  double x = 0, y = 0;
  friend bool operator==(const Point&, const Point&) = default;
};

/// A simple polygon in mm, either orientation, open (a repeated first point at the end is
/// dropped when cleaned).
using Polygon = std::vector<Point>;

enum class RotationKind {
  List,        ///< only the angles in `angles_deg`
  Step,        ///< every multiple of `step_deg`
  Continuous,  ///< any angle (searched on a grid of NestOptions::continuous_step_deg)
};

/// Which rotations an item may take, degrees counter-clockwise.
struct Rotations {
  RotationKind kind = RotationKind::List;
  std::vector<double> angles_deg{0.0};  ///< List: the allowed angles, degrees
  double step_deg = 90;                 ///< Step: the angle step, degrees (> 0)

  static Rotations list(std::vector<double> a) { return {RotationKind::List, std::move(a), 90}; }
  static Rotations step(double s) { return {RotationKind::Step, {}, s}; }
  static Rotations continuous() { return {RotationKind::Continuous, {}, 90}; }
};

struct Item {
  std::string id;         ///< name for messages and reports
  Polygon shape;          ///< outline, mm
  std::size_t demand = 1; ///< copies to place
  Rotations rotations;    ///< allowed rotations
  bool mirror = false;    ///< may also be placed mirrored (two-sided material only)
};

/// Grain of the material: with Along, parts may only lie at 0 or 180 degrees to the
/// material's x axis (angles of other allowed rotations are dropped).
enum class Grain { Free, Along };

struct Container {
  double width_mm = 0;  ///< the fixed dimension (y): roll width, or sheet width, mm
  /// nullopt: a strip of open length (roll); otherwise sheets of this length (x), mm.
  std::optional<double> sheet_length_mm;
  std::size_t max_sheets = 100;  ///< sheets mode: at most this many sheets
};

/// A part fixed in place: counts as one copy of `item`, never moved by the nester.
struct LockedPart {
  std::size_t item = 0;     ///< index into Problem::items
  double rotation_deg = 0;  ///< degrees, counter-clockwise
  bool mirrored = false;
  Point translation;        ///< mm
  std::size_t sheet = 0;    ///< sheets mode: which sheet
};

/// A region no part may cover (a defect in a hide), mm, on one sheet.
struct ForbiddenRegion {
  Polygon shape;
  std::size_t sheet = 0;
};

struct Problem {
  std::string name;
  std::vector<Item> items;
  Container container;
  double spacing_mm = 0;  ///< minimum distance between two parts (kerf), mm
  double margin_mm = 0;   ///< minimum distance from a part to the sheet edges, mm
  Grain grain = Grain::Free;
  std::vector<LockedPart> locked;
  std::vector<ForbiddenRegion> forbidden;
};

struct Placement {
  std::size_t item = 0;     ///< index into Problem::items
  double rotation_deg = 0;  ///< degrees, counter-clockwise about the origin
  bool mirrored = false;    ///< mirrored (x -> -x) before the rotation
  Point translation;        ///< mm, applied after the rotation
  std::size_t sheet = 0;    ///< sheets mode: which sheet (0 for a strip)
  bool locked = false;      ///< from Problem::locked: the nester never moves it
};

struct SheetUse {
  double length_mm = 0;     ///< used length (strip) or the sheet length (sheets), mm
  double utilization = 0;   ///< item area / (width x length_mm), 0..1
};

struct Layout {
  std::vector<Placement> placements;
};

/// What the exact check found.
struct LayoutCheck {
  bool valid = true;
  std::size_t overlaps = 0;        ///< pairs of parts (or part and forbidden region) that overlap
  std::size_t outside = 0;         ///< parts not inside the sheet minus the margin
  std::size_t bad_orientation = 0; ///< parts at a rotation or mirroring their item does not allow
  std::size_t demand_exceeded = 0; ///< items placed more often than their demand
  std::vector<std::string> problems;  ///< one line per fault (at most 50)
};

struct NestResult {
  Layout layout;
  std::vector<SheetUse> sheets;    ///< one for a strip
  double strip_length_mm = 0;      ///< used length: strip, or the last sheet in sheets mode
  /// Strip: total demanded item area / (width x used length) (the ESICUP density).
  /// Sheets: placed item area / (width x total used length over all sheets).
  double density = 0;
  bool valid = false;              ///< the exact check passed (always true when returned)
  std::size_t overlaps = 0;        ///< from the exact check (0)
  std::size_t placed = 0;          ///< copies placed, locked ones included
  std::size_t demanded = 0;        ///< total demand
  std::vector<std::string> diagnostics;  ///< what the nester did and noticed
  std::size_t attempts = 0;        ///< strip-shrink attempts, all threads
  std::size_t improvements = 0;    ///< successful attempts, all threads
  double seconds = 0;              ///< wall-clock time spent
};

struct NestOptions {
  /// Time budget, seconds (wall clock). <= 0: no time limit (then max_attempts must be > 0).
  double seconds = 10;
  /// Search threads (independent searches with seeds seed, seed+1, ...; the best wins).
  unsigned threads = 2;
  /// Seed of the pseudo-random search; a given seed, thread count and attempt budget
  /// give the same layout.
  std::uint64_t seed = 1;
  /// Strip-shrink attempts per thread; 0 = until the time runs out. With seconds <= 0
  /// the result depends only on the seed (deterministic).
  std::size_t max_attempts = 0;
  /// Angle grid for RotationKind::Continuous, degrees.
  double continuous_step_deg = 15;
  /// Run only the bottom-left fill (no search): the baseline.
  bool bottom_left_only = false;
  /// Called from the calling thread about 10 times a second; return false to cancel.
  ProgressFn progress;
};

/// Nests the problem. Throws UserError for bad input (degenerate polygons that cannot be
/// cleaned, parts larger than the sheet, bad locked parts), Cancelled when the progress
/// callback asks. The result is always valid (checked exactly).
NestResult nest(const Problem& problem, const NestOptions& options = {});

/// The baseline: bottom-left fill, largest first, no-fit-polygon placement, best of the
/// allowed rotations. Same as nest() with bottom_left_only.
NestResult bottom_left_fill(const Problem& problem, const NestOptions& options = {});

struct CheckOptions {
  /// Overlap tolerance as a fraction of the container width: two parts overlap when
  /// they penetrate deeper than this; parts within it of the edge count as inside.
  double tolerance = 1e-6;
};

/// Checks a layout exactly (integer coordinates, Clipper): overlaps (with spacing),
/// containment (margin), forbidden regions, rotations, demand.
LayoutCheck check_layout(const Problem& problem, const Layout& layout, const CheckOptions& = {});

/// Density figures of a layout: fills strip_length_mm, sheets, density, placed, demanded.
void measure_layout(const Problem& problem, NestResult& r);

/// Area of a polygon, mm^2 (absolute).
double polygon_area(const Polygon& p);

/// The placed outline of a placement, mm.
Polygon placed_shape(const Problem& problem, const Placement& p);

/// Cleans an outline: drops repeated closing points, duplicate points and collinear runs,
/// makes it counter-clockwise, resolves self-touching outlines and zero-area slivers.
/// Throws UserError naming `what` when nothing usable remains (fewer than 3 points, zero
/// area, self-intersecting into several pieces, NaN).
Polygon clean_polygon(const Polygon& p, const std::string& what);

// ---- Layout edits ---------------------------------------------------------------

struct EditOptions {
  /// After the edit, re-nest the other (unlocked) parts around the edited one, which is
  /// then held in place like a locked part.
  bool recompact = false;
  /// Time budget of the re-compaction, seconds.
  double seconds = 2;
  std::uint64_t seed = 1;  ///< seed of the re-compaction
  unsigned threads = 1;    ///< threads of the re-compaction
};

struct EditResult {
  NestResult result;             ///< the edited layout (with recompact: re-nested)
  bool accepted = false;         ///< false: the edit would overlap or leave the sheet, and was undone
  std::vector<std::string> problems;  ///< why it was not accepted
};

/// Moves placement `index` to `translation` with `rotation_deg` (must be allowed for the
/// item). A locked part cannot be moved (UserError). Without recompact the edit is
/// accepted only when the layout stays valid; with recompact the edited part stays where
/// it was put and the others are re-nested around it.
EditResult move_part(const Problem& problem, const NestResult& current, std::size_t index,
                     Point translation, double rotation_deg, const EditOptions& options = {});

}  // namespace coverit::nest
