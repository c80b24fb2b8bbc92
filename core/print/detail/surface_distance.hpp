#pragma once
// Distance from points to a triangle mesh (CGAL AABB tree inside surface_distance.cpp;
// no CGAL here). The signed distance uses angle-weighted pseudo-normals (Bærentzen and
// Aanæs 2005): the sign of (p − closest point) · pseudo-normal of the feature (face,
// edge or vertex) the closest point lies on is exact for a closed, manifold,
// consistently oriented mesh.
#include <cstddef>
#include <memory>
#include <vector>

#include "core/mesh/mesh.hpp"

namespace coverit::detail {

class SurfaceDistance {
public:
  /// Builds the tree over the non-degenerate faces of m (m must outlive nothing: the
  /// positions are copied).
  explicit SurfaceDistance(const Mesh& m);
  ~SurfaceDistance();
  SurfaceDistance(const SurfaceDistance&) = delete;
  SurfaceDistance& operator=(const SurfaceDistance&) = delete;

  struct Hit {
    Vec3 point{};           ///< closest point on the surface, mm
    std::size_t face = 0;   ///< index of its face in the mesh given to the constructor
    double distance = 0;    ///< unsigned, mm
  };
  /// A previous answer near the next query makes the next query faster.
  struct Hint {
    bool valid = false;
    Hit hit;
  };

  bool empty() const;
  /// Faces near which the pseudo-normal sign is not trusted (e.g. self-intersecting
  /// ones): when the closest point lies on one, side() takes the majority of three ray
  /// parity counts instead.
  void distrust_faces(const std::vector<std::size_t>& faces);
  /// Inside/outside by ray parity (majority of three rays): +1 outside, −1 inside.
  int ray_side(const Vec3& p) const;
  /// Closest point on the surface. `hint` (optional) is read and updated.
  Hit closest(const Vec3& p, Hint* hint = nullptr) const;
  /// Distance, negative inside (requires a closed oriented mesh for a meaningful sign).
  double signed_distance(const Vec3& p, Hint* hint = nullptr, Hit* hit = nullptr) const;
  /// The sign alone for a known closest hit: +1 outside, −1 inside, 0 on the surface.
  int side(const Vec3& p, const Hit& hit) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coverit::detail
