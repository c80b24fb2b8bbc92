#pragma once
// Seam polylines: the chart boundaries of a segmentation as 3D polylines, and their
// transfer onto the print (a re-meshed inward offset of the segmented mesh), where the
// grooves are etched along them (core/print/groove.hpp).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/common/progress.hpp"
#include "core/mesh/mesh.hpp"

namespace coverit {

/// A chain of points, mm. Open chains run between seam junctions (or ends); closed
/// chains (`closed`) repeat no point: the last joins the first.
struct Polyline3 {
  std::vector<Vec3> points;
  bool closed = false;
  /// The two charts the seam separates (chart_a < chart_b); −1 where unknown.
  std::int64_t chart_a = -1, chart_b = -1;
  bool operator==(const Polyline3&) const = default;
};

/// Total length of the chain, mm (closing segment included when closed).
double polyline_length(const Polyline3& p);

/// The chart boundaries of `chart_of_face` (one id per face of m): every edge whose
/// faces carry different ids, chained between junctions (vertices where other than two
/// such edges meet). Throws UserError when the ids do not match the faces.
std::vector<Polyline3> chart_seams(const Mesh& m, const std::vector<std::uint32_t>& chart_of_face);

struct SeamTransferOptions {
  /// How far the print lies inside the model (the offset), mm, ≥ 0. Each seam point is
  /// moved this far along the model's inward normal before it is snapped to the closest
  /// point of the print; without it, seams in concave creases (where the offset is a
  /// rounded channel equidistant from the crease) would snap to either side.
  double offset_mm = 0;
  /// Taubin smoothing passes on the seam points before the transfer (removes the
  /// zigzag of seams that run along mesh edges); junctions and chain ends stay. ≥ 0.
  /// Off by default: the patches are cut along that zigzag, so the groove follows it.
  int smoothing_passes = 0;
  /// A seam point whose target lies farther than this from the print has no print
  /// beneath it (a thin part vanished in the offset): it is dropped and the chain split
  /// there. mm; 0 = automatic: offset_mm + 1.
  double max_snap_mm = 0;
  /// Largest distance between consecutive points after the transfer, mm, > 0.
  double spacing_mm = 0.25;
  ProgressFn progress;
};

struct SeamTransferResult {
  std::vector<Polyline3> seams;        ///< on the print surface, mm
  double max_snap_mm = 0;              ///< largest distance a kept point moved onto the print
  std::size_t dropped_points = 0;      ///< seam points with no print beneath (max_snap_mm)
  double max_smoothing_shift_mm = 0;   ///< largest shift of a seam point by smoothing
  double length_mm = 0;                ///< total length of the transferred seams
};

/// Carries seams drawn on `model` (e.g. chart_seams) onto `print`. Both meshes in mm.
SeamTransferResult transfer_seams(const Mesh& model, const std::vector<Polyline3>& seams, const Mesh& print,
                                  const SeamTransferOptions& = {});

}  // namespace coverit
