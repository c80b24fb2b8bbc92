#pragma once
// The one mesh type of the core: an indexed triangle mesh in millimetres.
//
// It is a plain value (saveable, comparable, cheap to pass to any stage). Algorithms that
// need a halfedge structure (CGAL Surface_mesh) build one inside their own .cpp from
// this type (core/mesh/detail/), so that CGAL headers stay out of public headers and
// builds stay parallel. A Mesh may be broken (non-manifold, open, degenerate):
// validate() says how, repair() fixes what is safe to fix.
#include <array>
#include <cstdint>
#include <vector>

#include "core/common/vec3.hpp"

namespace coverit {

using VertexIndex = std::uint32_t;
using Triangle = std::array<VertexIndex, 3>;

struct BoundingBox {
  Vec3 min{};  ///< mm
  Vec3 max{};  ///< mm
  Vec3 size() const { return max - min; }
  bool empty = true;
};

struct Mesh {
  std::vector<Vec3> vertices;    ///< positions, mm
  std::vector<Triangle> faces;   ///< counter-clockwise seen from outside

  std::size_t num_vertices() const { return vertices.size(); }
  std::size_t num_faces() const { return faces.size(); }
  bool operator==(const Mesh&) const = default;
};

BoundingBox bounding_box(const Mesh& m);

/// Twice the area vector of face f (its direction is the face normal), mm².
Vec3 face_area_vector(const Mesh& m, std::size_t f);
/// Area of face f, mm².
double face_area(const Mesh& m, std::size_t f);
/// Total surface area, mm².
double surface_area(const Mesh& m);
/// Signed enclosed volume (positive when closed and outward-oriented), mm³.
double signed_volume(const Mesh& m);

/// Multiplies every coordinate by s (uniform scale about the origin).
void scale(Mesh& m, double s);

}  // namespace coverit
