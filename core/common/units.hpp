#pragma once
// Length units of input files. Every public type of Cover-it is in millimetres; a unit
// only says how to read numbers that a file stores without one.
#include <optional>
#include <string>
#include <string_view>

namespace coverit {

enum class LengthUnit { Millimetre, Centimetre, Metre, Inch };

/// Millimetres per one unit.
constexpr double mm_per_unit(LengthUnit u) {
  switch (u) {
    case LengthUnit::Millimetre: return 1.0;
    case LengthUnit::Centimetre: return 10.0;
    case LengthUnit::Metre: return 1000.0;
    case LengthUnit::Inch: return 25.4;
  }
  return 1.0;
}

/// "mm", "cm", "m", "inch" (also "in"); nullopt for anything else.
std::optional<LengthUnit> parse_length_unit(std::string_view s);
std::string to_string(LengthUnit u);

}  // namespace coverit
