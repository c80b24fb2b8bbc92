#pragma once
#include <cstdint>
#include <vector>

#include "core/mesh/mesh.hpp"

namespace coverit::bench {
/// Chart id per face from CGAL VSA (L21 metric, hierarchical seeding) with `charts` proxies.
std::vector<std::uint32_t> vsa_charts(const Mesh& m, std::size_t charts);
}  // namespace coverit::bench
