#pragma once
// Inputs shared by the jobs tests: a layout of square parts and a layered G-code file.
#include <cmath>
#include <cstdio>
#include <string>

namespace coverit::test {

/// A layout JSON of `parts` squares (20 mm, 5 mm apart, rows of 8) on one 300 × 500 mm sheet.
inline std::string square_layout(int parts) {
  std::string s = "{\"sheets\":[{\"width_mm\":300,\"length_mm\":500,\"parts\":[";
  for (int i = 0; i < parts; ++i) {
    const double x = 10 + 25 * (i % 8), y = 10 + 25 * (i / 8);
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s{\"id\":\"p%d\",\"polygon\":[[%g,%g],[%g,%g],[%g,%g],[%g,%g]]}", i ? "," : "", i, x, y, x + 20, y, x + 20,
                  y + 20, x, y + 20);
    s += buf;
  }
  return s + "]}]}";
}

/// `layers` layers of `segs` short extruding moves round a circle, with heating and homing.
inline std::string layered_gcode(int layers, int segs) {
  std::string g = "M140 S60\nM104 S210\nM190 S60\nM109 S210\nG90\nM82\nG28\nG92 E0\n";
  double e = 0;
  char buf[128];
  for (int l = 0; l < layers; ++l) {
    std::snprintf(buf, sizeof buf, ";LAYER_CHANGE\nG1 Z%.1f F600\n", 0.2 * (l + 1));
    g += buf;
    for (int s = 0; s < segs; ++s) {
      const double a = 2 * M_PI * s / segs;
      e += 0.04;
      std::snprintf(buf, sizeof buf, "G1 X%.3f Y%.3f E%.4f F3000\n", 100 + 25 * std::cos(a), 100 + 25 * std::sin(a), e);
      g += buf;
    }
  }
  return g + "M104 S0\nM140 S0\n";
}

}  // namespace coverit::test
