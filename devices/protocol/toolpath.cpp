#include "devices/protocol/toolpath.hpp"

#include <cmath>

namespace coverit::devices {

double total_length_mm(const std::vector<PolylineMm>& polylines) {
  double len = 0;
  for (const PolylineMm& p : polylines)
    for (std::size_t i = 1; i < p.size(); ++i) len += std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
  return len;
}

}  // namespace coverit::devices
