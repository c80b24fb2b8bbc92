#pragma once
// Drag-knife compensation. A drag knife's tip trails the holder's axis by the blade offset
// r and swivels freely, so the holder must run ahead of the wanted tip path: each segment
// is shifted forward by r along its own direction, and at a corner turning more than a
// threshold the holder swings on an arc of radius r around the corner point, which turns
// the blade in place (the tip stays on the corner) until it points along the next segment.
// Smaller turns are joined straight (the tip rounds them by about r·θ²/8).
#include <optional>

#include "devices/protocol/toolpath.hpp"

namespace coverit::devices {

struct DragKnifeOptions {
  double offset_mm = 0.25;           ///< blade offset: tip behind the holder axis, mm
  double swivel_threshold_deg = 10;  ///< corners turning more than this get a swivel arc, degrees
  double arc_tolerance_mm = 0.01;    ///< largest chord deviation of a swivel arc, mm
};

struct DragKnifeResult {
  PolylineMm holder;        ///< what to send: the holder's path, mm
  PointMm blade_dir{1, 0};  ///< unit direction tip -> holder at the end
  std::size_t swivels = 0;  ///< arcs inserted
};

/// `tip`: the path the blade tip must cut (at least 2 distinct points). `blade_dir`: where
/// the blade points (tip -> holder, unit) when it is lowered; absent: assumed along the
/// first segment. With a known direction the holder is lowered at tip[0] + r·blade_dir and
/// swivels the blade onto the first segment before moving.
DragKnifeResult compensate_drag_knife(const PolylineMm& tip, std::optional<PointMm> blade_dir, const DragKnifeOptions& options = {});

}  // namespace coverit::devices
