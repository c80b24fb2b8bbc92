#pragma once
// First hit of a ray with a triangle mesh (CGAL AABB tree inside ray_cast.cpp; no CGAL
// here). Used to measure the grooves on the etched print by cross-sections.
#include <memory>
#include <optional>

#include "core/mesh/mesh.hpp"

namespace coverit::detail {

class RayCaster {
public:
  /// Builds the tree over the non-degenerate faces of m (positions are copied).
  explicit RayCaster(const Mesh& m);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// Distance along the unit direction `dir` from `origin` to the first surface point,
  /// if one lies within max_distance (mm).
  std::optional<double> first_hit(const Vec3& origin, const Vec3& dir, double max_distance) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coverit::detail
