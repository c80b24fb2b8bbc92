#pragma once
// A simple SVG reader for cut input: <path> with M/L/H/V/Z (absolute and relative),
// <polyline> and <polygon>. Lengths in mm: when the root has width="..mm" and a viewBox,
// user units are scaled to it; otherwise one user unit is one mm. Curves (C, Q, A, S, T)
// are errors naming the element's line (flatten them before cutting).
#include <filesystem>
#include <string>
#include <vector>

#include "devices/protocol/toolpath.hpp"

namespace coverit::devices {

/// Throws UserError("FILE:LINE: ...") on what it cannot read.
std::vector<PolylineMm> read_svg_polylines(const std::filesystem::path& file);
std::vector<PolylineMm> parse_svg_polylines(const std::string& text, const std::string& file);

}  // namespace coverit::devices
