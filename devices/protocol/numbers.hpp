#pragma once
// Locale-independent number formatting and parsing for the codecs (std::to_chars /
// std::from_chars only).
#include <optional>
#include <string>
#include <string_view>

namespace coverit::devices {

void append_int(std::string& out, long v);
/// Fixed-point with `decimals` digits after the point, trailing zeros trimmed ("1.5", "-2").
void append_fixed(std::string& out, double v, int decimals);
std::optional<long> parse_long(std::string_view s);
std::optional<double> parse_double(std::string_view s);
/// mm -> device units, rounded to the nearest unit.
long to_device_units(double mm, double units_per_mm);
std::string_view trim(std::string_view s);

}  // namespace coverit::devices
