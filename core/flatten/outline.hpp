#pragma once
// What gets cut and drawn for each patch: the cut line (outline grown by an optional
// seam allowance, a proper polygon offset), the fold line, notches at equal arc length on
// both sides of every seam, seam ids, the patch id and a grain arrow. All in mm, in the
// patch's own frame (Patch::uv).
#include <array>
#include <string>
#include <vector>

#include "core/flatten/flatten.hpp"

namespace coverit {

struct OutlineOptions {
  double seam_allowance_mm = 0;    ///< glue or sewing flap around each patch, mm; 0 = none
  bool round_allowance = false;    ///< round (true) or mitred (false) flap corners
  double arc_tolerance_mm = 0.05;  ///< chord error of rounded corners, mm
  double notch_spacing_mm = 30;    ///< one notch per this much seam length (≥ 1 per seam), mm
  double notch_length_mm = 3;      ///< notch tick length, into the patch, mm
  double label_height_mm = 6;      ///< patch id text height at most, mm (shrinks to fit)
  double seam_label_height_mm = 2.5;  ///< seam id text height, mm
};

struct SeamLabel {
  int seam = -1;
  Vec2 pos;              ///< text centre, mm
  double angle_rad = 0;  ///< text baseline direction
  std::string text;      ///< e.g. "S12>3" (seam 12, meets patch 3)
};

struct PatchOutline {
  int patch = -1;
  std::vector<Vec2> cut;   ///< closed, counter-clockwise, mm
  std::vector<Vec2> fold;  ///< the patch outline when an allowance is added (a marking), else empty
  std::vector<std::array<Vec2, 2>> notches;  ///< tick segments, mm
  std::vector<SeamLabel> seam_labels;
  Vec2 label_pos;              ///< patch id text centre, mm
  double label_height_mm = 0;  ///< patch id text height, mm
  std::vector<std::vector<Vec2>> grain_arrow;  ///< polylines (shaft, head); empty: no grain
  Vec2 min, max;               ///< bounding box of everything drawn, mm
};

std::vector<PatchOutline> patch_outlines(const FlattenResult& r, const OutlineOptions& = {});

/// Polygon offset of a closed polygon by d mm (outwards for d > 0), exact integer
/// arithmetic (Clipper, 0.1 µm grid). Returns the largest resulting polygon, CCW.
std::vector<Vec2> offset_polygon(const std::vector<Vec2>& poly, double d_mm, bool round = false,
                                 double arc_tolerance_mm = 0.05);

}  // namespace coverit
