#pragma once
// What a cutter is asked to do, in millimetres: polylines with the tool down, in order.
#include <optional>
#include <string>
#include <vector>

namespace coverit::devices {

struct PointMm {
  double x = 0;
  double y = 0;
  bool operator==(const PointMm&) const = default;
};
using PolylineMm = std::vector<PointMm>;

struct ToolPath {
  std::vector<PolylineMm> polylines;  ///< each: tool down at the first point, up after the last
  std::string tool = "knife";         ///< a tool name of the profile
  std::optional<double> speed;        ///< in the profile's speed unit; absent: the profile's default
  std::optional<double> force;        ///< in the profile's force unit; absent: the profile's default
};

/// Device integer coordinates (only codecs and drivers see them).
struct DevicePoint {
  long x = 0;
  long y = 0;
  bool operator==(const DevicePoint&) const = default;
};

/// Total pen-down length of the polylines, mm.
double total_length_mm(const std::vector<PolylineMm>& polylines);

}  // namespace coverit::devices
