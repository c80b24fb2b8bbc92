#pragma once
// Etched grooves along the seams on the print, so that the patches' outlines can be
// seen (and felt) when the material is glued on.
//
// Method (the paper's "contract the boundary triangles, push inward, retriangulate the
// gap", made exact in mm): the print is refined near the seams (longest-edge bisection
// on the flat triangles, so its shape does not change) until no edge there is longer
// than max_edge_mm; the surface is then cut along the two level sets of the distance to
// the seams at width/2 ± wall_run/2 (new vertices on the crossed edges, each triangle
// split into convex pieces), so that both groove walls are lines of vertices; every
// vertex inside is pushed inward along its normal by the depth (a linear ramp between
// the two level sets makes the walls). The result is checked with exact predicates
// (closed, manifold, oriented, self-intersections); where the push makes faces
// intersect (thin walls, sharp corners, seams close together), the depth is halved
// around them, repeatedly, and the vertices left shallower are counted and reported.
//
// The grooves are measured on the result by cross-sections perpendicular to the seams:
// the depth below the print's surface on the seam, the width at half that depth.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "core/common/progress.hpp"
#include "core/mesh/mesh.hpp"
#include "core/mesh/validate.hpp"
#include "core/print/seams.hpp"

namespace coverit {

struct GrooveMeasureOptions {
  /// Distance between cross-sections along each seam, mm, > 0.
  double spacing_mm = 2.0;
  /// No cross-section closer than this to a chain end, to another seam (junctions,
  /// where grooves merge) or to a stretch of its own seam more than 1.5 × this away
  /// along it (the seam doubles back or zigzags sharply), in groove widths, ≥ 0.
  double clearance_widths = 2.5;
  /// No cross-section where the seam turns by more than this over ±1.5 widths, degrees.
  double max_turn_deg = 25;
};

/// What the cross-sections found. Width is measured at half the measured depth.
struct GrooveMeasure {
  std::size_t sections = 0;       ///< cross-sections taken
  std::size_t measured = 0;       ///< of which both walls and the bottom were found
  double width_median_mm = 0, width_p05_mm = 0, width_p95_mm = 0;
  double depth_median_mm = 0, depth_p05_mm = 0, depth_p95_mm = 0;
  /// Share of the measured sections with width and depth both within 10 % of the request.
  double within_10pct = 0;
  /// Measured sections outside 10 %, by cause (a section can count in a width and a
  /// depth cause): too narrow, too wide, too shallow, too deep.
  std::size_t width_low = 0, width_high = 0, depth_low = 0, depth_high = 0;
};

struct EtchOptions {
  /// Groove width at half depth, mm, > 0. 0.8 mm is two 0.4 mm nozzle lines.
  double width_mm = 0.8;
  /// Groove depth below the print's surface, mm, > 0 (callers skip etching for 0).
  double depth_mm = 0.6;
  /// Horizontal run of each wall (its slope), mm; 0 = automatic: width/10. The opening
  /// is width + wall_run, the floor width − wall_run. 0 ≤ wall_run < width. Walls
  /// steeper than the facets' normals vary (a few degrees on a re-meshed print) would
  /// overhang and fold: width/4 gives atan(0.2/0.6) = 18° of slack at the defaults.
  double wall_run_mm = 0;
  /// Longest edge near the seams after refinement, mm; 0 = automatic: width/2.
  double max_edge_mm = 0;
  /// Passes that halve the depth around self-intersections before giving up there
  /// (the last one removes the groove locally). ≥ 1.
  int max_repair_passes = 4;
  /// The push direction at a vertex is the print's normal averaged over a ball of this
  /// radius, mm (a smooth field, so the floor does not fold); 0 = automatic: 1.5 × the
  /// print's median edge length, at least 2·max_edge.
  double normal_radius_mm = 0;
  /// Push every groove vertex along the mean of that smoothed normal at the vertex and at
  /// its nearest seam point (true), so the walls of a cross-section converge half as much
  /// on curved surfaces; false: along the normal at the vertex itself (on convex surfaces
  /// the walls then converge: about 3 % narrower at 10 mm radius).
  bool push_along_seam_normal = true;
  /// Check the result for self-intersections (CGAL, exact predicates).
  bool check_self_intersections = true;
  /// The naive method, for comparison only (bench/print.cpp): push the print's own
  /// vertices within width/2 of a seam by the depth; no refinement, cuts or repair.
  bool naive = false;
  GrooveMeasureOptions measure;
  ProgressFn progress;
};

struct EtchResult {
  Mesh mesh;                         ///< the etched print, mm, outward oriented
  double width_mm = 0;               ///< requested
  double depth_mm = 0;               ///< requested
  double seam_length_mm = 0;         ///< total length of the seams etched
  std::size_t refined_faces = 0;     ///< faces after refinement, before the cuts
  std::size_t groove_vertices = 0;   ///< vertices pushed inward
  std::size_t reduced_vertices = 0;  ///< of which left shallower to avoid self-intersections
  MeshReport report;                 ///< validation of the result
  GrooveMeasure measured;
  std::vector<std::string> diagnostics;
  double time_ms = 0;
  std::vector<std::pair<std::string, double>> stage_ms;  ///< time per stage, ms
  bool ok() const {
    return report.closed && report.manifold && report.consistently_oriented &&
           report.self_intersections.value_or(0) == 0 && !mesh.faces.empty();
  }
};

/// Etches grooves along `seams` (polylines on the print's surface, e.g. from
/// transfer_seams) into `print` (closed, manifold, oriented). Throws UserError for bad
/// options (naming the field). Seams off the print are ignored.
EtchResult etch_grooves(const Mesh& print, const std::vector<Polyline3>& seams, const EtchOptions& = {});

/// Measures grooves of the requested width and depth etched along `seams` into `print`
/// (giving `etched`), by cross-sections.
GrooveMeasure measure_grooves(const Mesh& etched, const Mesh& print, const std::vector<Polyline3>& seams,
                              double width_mm, double depth_mm, const GrooveMeasureOptions& = {});

}  // namespace coverit
