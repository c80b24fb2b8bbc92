#pragma once
// Whole numbers read from JSON without wrapping: nlohmann's get<int>() keeps the low
// bits, so 2^32 + 1 would read as 1. Check the range first, then get<int>().
#include <cstdint>

#include <nlohmann/json.hpp>

namespace coverit {

/// True when `j` is an integer (signed or unsigned in the JSON) within [lo, hi].
inline bool json_integer_in(const nlohmann::json& j, std::int64_t lo, std::int64_t hi) {
  if (!j.is_number_integer()) return false;
  if (j.is_number_unsigned()) {
    const std::uint64_t u = j.get<std::uint64_t>();
    return hi >= 0 && u <= static_cast<std::uint64_t>(hi) && (lo <= 0 || u >= static_cast<std::uint64_t>(lo));
  }
  const std::int64_t v = j.get<std::int64_t>();
  return v >= lo && v <= hi;
}

}  // namespace coverit
