#pragma once
// The ESICUP JSON instance format of public nesting research code, and the layout and
// SVG outputs of `coverit nest`.
//
// Instance: {name, strip_height, items:[{id, demand, allowed_orientations:[deg],
// shape:{type:"simple_polygon", data:[[x,y],...]}}]}; a missing allowed_orientations
// means any rotation. strip_height is the fixed width of the strip (our y extent).
#include <string>
#include <string_view>

#include "core/nest/nest.hpp"

namespace coverit::nest {

/// Parses an instance. `file` names it in errors, which also name the field
/// (e.g. "items[3].shape.data[2]"). Throws UserError.
Problem read_esicup(std::string_view json, const std::string& file);

/// {strip_height, strip_length, placements:[{item, rotation_deg, translation:[x,y]}]}
/// (+ mirrored and sheet where used): an item's placed shape is its polygon (as in the
/// instance) rotated about the origin, then translated. `item` is the index in items.
std::string layout_json(const Problem& problem, const NestResult& result);

/// An SVG drawing of the layout (mm, y up), one colour per item.
std::string layout_svg(const Problem& problem, const NestResult& result);

}  // namespace coverit::nest
