#pragma once
// The print as it goes to the printer: turned so that the model's up axis is +Z and
// dropped onto the bed (lowest point at z = 0). Slicers take +Z as up; an OBJ model is
// often +Y up (the Stanford bunny), and lying on its side it prints badly or not at all.
#include <optional>
#include <string>
#include <string_view>

#include "core/mesh/mesh.hpp"

namespace coverit {

/// One of the six axis directions.
enum class UpDirection { PlusX, MinusX, PlusY, MinusY, PlusZ, MinusZ };

/// "x", "+x", "-x", ..., "z" (case-insensitive); nullopt for anything else.
std::optional<UpDirection> parse_up_direction(std::string_view s);
/// "+x", "-x", "+y", "-y", "+z", "-z".
std::string to_string(UpDirection d);

/// The mesh rotated (a proper rotation, orientation kept) so that `up` becomes +Z, then
/// moved along Z so that its lowest point is at z = 0. X and Y positions are kept.
Mesh stand_up(const Mesh& mesh, UpDirection up);

}  // namespace coverit
