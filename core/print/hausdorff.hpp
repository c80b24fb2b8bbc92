#pragma once
// Sampled Hausdorff distance between two meshes, both directions (CGAL AABB trees).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/mesh/mesh.hpp"

namespace coverit {

struct HausdorffOptions {
  /// Random points per mesh (area-weighted), besides all its vertices. ≥ 0.
  std::size_t samples = 20000;
  /// Seed of the sampler, so that runs compare.
  std::uint64_t seed = 1;
};

struct HausdorffResult {
  double a_to_b_mm = 0;       ///< max over samples of A of the distance to B
  double b_to_a_mm = 0;       ///< max over samples of B of the distance to A
  double mean_a_to_b_mm = 0;
  double mean_b_to_a_mm = 0;
  std::size_t samples = 0;    ///< points measured in total
  double max_mm() const { return a_to_b_mm > b_to_a_mm ? a_to_b_mm : b_to_a_mm; }
};

/// Both meshes in mm; an empty mesh gives infinite distances.
HausdorffResult hausdorff_distance(const Mesh& a, const Mesh& b, const HausdorffOptions& = {});

/// Every vertex of m plus `n` area-weighted random points on its faces, appended to out.
void sample_surface(const Mesh& m, std::size_t n, std::uint64_t seed, std::vector<Vec3>& out);

}  // namespace coverit
