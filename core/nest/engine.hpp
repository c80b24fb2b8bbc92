#pragma once
// Internals of the nester (not a public header): integer geometry, no-fit polygons,
// bottom-left fill and the overlap-minimising strip search.
//
// Integer units: the engine works on coordinates rounded to a grid of
// units_per_mm = kUnitsPerWidth / width, so the check tolerance (1e-6 of the width) is a
// few units and every inside/outside test of a point against a no-fit polygon is exact
// (64-bit cross products).
#include <polyclipping/clipper.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "core/nest/nest.hpp"

namespace coverit::nest::detail {

using ClipperLib::cInt;
using ClipperLib::IntPoint;
using ClipperLib::Path;
using ClipperLib::Paths;

/// Grid units across the container width (4 units = the 1e-6 check tolerance).
inline constexpr double kUnitsPerWidth = 4e6;
/// Largest coordinate the engine allows, units (keeps cross products in 64 bits).
inline constexpr double kMaxCoordinate = 1e9;
inline constexpr std::uint32_t kNoItem = std::numeric_limits<std::uint32_t>::max();

struct Orientation {
  double rotation_deg = 0;
  bool mirrored = false;
};

/// The orientations an item may take (grain and the continuous grid applied), deduplicated.
std::vector<Orientation> allowed_orientations(const Item& item, Grain grain, double continuous_step_deg);
/// Whether a placement's orientation is allowed (continuous: any angle; grain: 0/180).
bool orientation_allowed(const Item& item, Grain grain, double rotation_deg, bool mirrored);

/// Mirror (x -> -x) if asked, rotate about the origin, translate; mm.
Polygon transform(const Polygon& p, double rotation_deg, bool mirrored, Point t);
/// Rounds to integer units (scale units/mm), CCW.
Path to_path(const Polygon& p, double scale);
/// Offsets outward by delta units (round joins whose chords deviate at most arc_tol
/// units from the arc; grown by arc_tol so never inside the true offset); delta < 0
/// shrinks. Returns the largest resulting outline.
Path offset_path(const Path& p, double delta, double arc_tol = 0.25);
double path_area(const Paths& p);

/// One item in one orientation (or a fixed obstacle), integer units.
struct Shape {
  std::uint32_t item = kNoItem;  ///< kNoItem: a forbidden region
  Orientation orientation;
  Path outline;   ///< the part itself, CCW
  Path inflated;  ///< outline grown by half the spacing (what no-fit polygons use)
  /// The outline cut into convex pieces (CCW), so a no-fit polygon is the union of small
  /// convex sums; empty when the cut failed (then the boundary sweep is used).
  Paths convex;
  cInt minx = 0, miny = 0, maxx = 0, maxy = 0;  ///< bbox of outline
  cInt iminx = 0, iminy = 0, imaxx = 0, imaxy = 0;  ///< bbox of inflated
  double size = 1;  ///< max extent of inflated, units
  double area_mm2 = 0;
};

/// A simple polygon (either orientation) cut into convex CCW pieces: ear-clipping
/// triangulation, then Hertel–Mehlhorn (a diagonal goes when both pieces stay convex).
/// Empty when the polygon has fewer than 3 vertices or no ear can be found (not simple).
Paths convex_pieces(const Path& polygon);
/// The union of many polygons (non-zero fill), merged pairwise in a balanced tree.
Paths union_balanced(const Paths& polygons);
/// The Minkowski sum of two convex CCW polygons (exact, integer), CCW.
Path convex_sum(const Path& a, const Path& b);

/// A no-fit polygon: the positions of the moving shape's origin, relative to the fixed
/// shape's origin, where the two (inflated) shapes overlap (strict interior).
struct Nfp {
  Paths paths;                        ///< outer rings CCW, holes CW
  std::vector<IntPoint> pts;          ///< all rings, flattened
  std::vector<std::uint32_t> ring_end;
  cInt minx = 0, miny = 0, maxx = 0, maxy = 0;
  /// Acceleration grid over the bbox: per cell 0 = wholly outside, 1 = wholly inside,
  /// 2 = crossed by an edge (then the exact test runs).
  int grid = 0;
  cInt cell_w = 1, cell_h = 1;
  std::vector<std::uint8_t> cells;
  /// The edges (segment a→b) of all rings, for the grid queries below.
  std::vector<std::pair<IntPoint, IntPoint>> segs;
  /// Per cell (CSR: cell_first[c]..cell_first[c+1] into cell_segs) the edges that meet
  /// it, so the distance to the boundary is a search over the nearest cells.
  std::vector<std::uint32_t> cell_first, cell_segs;
  /// Per grid row the edges whose y-range meets the row, so the exact inside test (a
  /// horizontal ray) looks only at the edges that can cross it.
  std::vector<std::uint32_t> row_first, row_segs;
};

/// A shape at a position (its origin), units.
struct Placed {
  std::uint32_t shape = 0;
  cInt x = 0, y = 0;
  friend bool operator==(const Placed&, const Placed&) = default;
};

class Engine {
public:
  /// Builds every shape (cleaned, rotated, rounded, inflated). Throws UserError.
  Engine(const Problem& problem, const NestOptions& options);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  const Problem& problem() const { return problem_; }
  double scale = 1;    ///< units per mm
  cInt width = 0;      ///< container width, units
  cInt margin = 0;     ///< units
  cInt max_length = 0; ///< container length limit, units (strip: a generous bound)
  std::vector<Shape> shapes;
  std::vector<std::vector<std::uint32_t>> item_shapes;  ///< allowed shapes per item
  std::vector<Polygon> cleaned;                         ///< cleaned item outlines, mm
  std::vector<std::string> notes;                       ///< what cleaning did

  /// Shape index of an item in an orientation (adds it when not yet there: locked parts).
  std::uint32_t shape_of(std::uint32_t item, Orientation o);
  /// Adds a fixed obstacle (forbidden region, absolute coordinates) and returns its shape.
  std::uint32_t add_region(const Polygon& region);
  /// Call once all shapes are added (sizes the no-fit polygon cache).
  void freeze();

  /// The no-fit polygon of `moving` around `fixed` (computed once, thread-safe).
  const Nfp& nfp(std::uint32_t fixed, std::uint32_t moving) const;
  /// Computes the no-fit polygons of every (fixed, moving) pair not yet cached, on
  /// nfp_threads threads (the bottom-left fill asks for many at once).
  void prefetch(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs) const;
  unsigned nfp_threads = 1;  ///< threads prefetch() uses (the nester's thread count)

  /// Inner-fit rectangle of a shape's origin for container length `length` (units);
  /// false when empty.
  bool ifr(std::uint32_t shape, cInt length, cInt& x0, cInt& x1, cInt& y0, cInt& y1) const;

private:
  Problem problem_;
  double continuous_step_deg_ = 15;
  std::size_t frozen_ = 0;
  mutable std::vector<std::atomic<const Nfp*>> cache_;
  std::uint32_t add_shape(std::uint32_t item, Orientation o);
};

/// Penetration depth (units) of `moving` at (mx,my) into `fixed` at (fx,fy); 0 when they
/// do not overlap (touching is not an overlap).
double penetration(const Nfp& f, cInt dx, cInt dy);

/// The same without the grid (every edge looked at): the reference the grid is tested
/// against.
double penetration_reference(const Nfp& f, cInt dx, cInt dy);

/// Fills an Nfp's flattened rings, bounding box and acceleration grid from `paths`.
void finish_nfp(Nfp& f);

/// Whether shape k at (x,y) overlaps none of `placed`.
bool feasible_at(const Engine& e, const std::vector<Placed>& placed, std::uint32_t k, cInt x, cInt y);

/// Used length of a set of placements (max x of outlines + margin), units.
cInt used_length(const Engine& e, const std::vector<Placed>& placed);

/// Bottom-left fill of `items` (item index per copy, in the given order) around `fixed`,
/// in a container of length `length` units. A copy that fits nowhere gets kNoItem as shape.
std::vector<Placed> bottom_left(const Engine& e, const std::vector<std::uint32_t>& items,
                                const std::vector<Placed>& fixed, cInt length, const std::atomic<bool>* stop);

using Clock = std::chrono::steady_clock;

struct SearchLimits {
  Clock::time_point deadline = Clock::time_point::max();
  std::size_t max_attempts = 0;        ///< 0: unlimited
  const std::atomic<bool>* stop = nullptr;
  std::atomic<std::size_t>* attempts_counter = nullptr;  ///< shared progress count
};

struct SearchOutcome {
  std::vector<Placed> best;  ///< feasible
  cInt length = 0;
  std::size_t attempts = 0, improvements = 0;
};

/// Shrinks the strip from the feasible `initial` layout (one entry per movable copy of
/// `items`), separating overlaps by guided local search after each shrink.
SearchOutcome strip_search(const Engine& e, const std::vector<std::uint32_t>& items,
                           const std::vector<Placed>& fixed, const std::vector<Placed>& initial,
                           cInt max_length, std::uint64_t seed, const SearchLimits& limits);

}  // namespace coverit::nest::detail
