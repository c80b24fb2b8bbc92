#include "core/common/units.hpp"

namespace coverit {

std::optional<LengthUnit> parse_length_unit(std::string_view s) {
  if (s == "mm" || s == "millimeter" || s == "millimetre") return LengthUnit::Millimetre;
  if (s == "cm" || s == "centimeter" || s == "centimetre") return LengthUnit::Centimetre;
  if (s == "m" || s == "meter" || s == "metre") return LengthUnit::Metre;
  if (s == "inch" || s == "in") return LengthUnit::Inch;
  return std::nullopt;
}

std::string to_string(LengthUnit u) {
  switch (u) {
    case LengthUnit::Millimetre: return "mm";
    case LengthUnit::Centimetre: return "cm";
    case LengthUnit::Metre: return "m";
    case LengthUnit::Inch: return "inch";
  }
  return "mm";
}

}  // namespace coverit
