#pragma once
// Distortion of a flattening, per triangle and per chart.
//
// Per triangle: the singular values of the (affine) map from the 3D triangle to its 2D
// image (sigma_max ≥ sigma_min; both 1 for an isometry). Per chart: Sander et al.'s
// texture stretch (2001) of the inverse map 2D→3D: the L2 stretch is the root mean
// square of the stretch over all directions, area-weighted over the 3D surface, and L∞
// is the largest singular value of 2D→3D anywhere (= 1 / smallest sigma_min). Both are
// 1 for an isometry and ≥ 1 once the 2D area equals the 3D area.
#include <cstddef>
#include <vector>

#include "core/common/vec2.hpp"
#include "core/common/vec3.hpp"
#include "core/mesh/mesh.hpp"

namespace coverit {

struct TriangleDistortion {
  double sigma_max = 1;  ///< largest singular value of 3D→2D (2D length / 3D length)
  double sigma_min = 1;  ///< smallest singular value of 3D→2D
  double area_3d = 0;    ///< mm²
  double area_2d = 0;    ///< signed, mm² (< 0: flipped)
  bool flipped = false;  ///< 2D orientation reversed (or degenerate)
  /// Sander L2 stretch of 2D→3D on this triangle: sqrt((1/σmax² + 1/σmin²)/2).
  double l2() const;
  /// Sander L∞ stretch of 2D→3D on this triangle: 1/σmin.
  double linf() const;
};

/// The affine map taking triangle (a,b,c) in 3D to (p,q,r) in 2D.
TriangleDistortion triangle_distortion(const Vec3& a, const Vec3& b, const Vec3& c, Vec2 p, Vec2 q, Vec2 r);

struct ChartDistortion {
  double l2_stretch = 1;    ///< Sander L2, area-weighted over 3D area, unitless
  double linf_stretch = 1;  ///< Sander L∞ (max over triangles), unitless
  double area_3d = 0;       ///< mm²
  double area_2d = 0;       ///< mm² (signed sum)
  double area_ratio = 1;    ///< area_2d / area_3d
  std::size_t flipped = 0;  ///< triangles with reversed or zero 2D area
  std::size_t worst_triangle = 0;  ///< local index of the largest per-triangle L∞
};

/// Distortion of a chart (local vertices/faces) flattened to uv (one per vertex).
/// Degenerate 3D triangles (zero area) count as neither stretched nor flipped.
ChartDistortion chart_distortion(const std::vector<Vec3>& xyz, const std::vector<Triangle>& faces,
                                 const std::vector<Vec2>& uv, std::vector<TriangleDistortion>* per_triangle = nullptr);

}  // namespace coverit
