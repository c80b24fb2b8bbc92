#pragma once
// Locale-independent, round-trippable number output for the writers.
#include <charconv>
#include <string>

namespace coverit::detail {

/// Shortest decimal form that reads back as the same double.
inline void append_number(std::string& s, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

inline void append_number(std::string& s, unsigned long long v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

}  // namespace coverit::detail
