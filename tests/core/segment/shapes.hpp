#pragma once
// Meshes made in code for the segmentation tests.
#include <cmath>
#include <numbers>

#include "core/mesh/mesh.hpp"

namespace coverit::test {

/// Open surface of revolution: rings of radius r0 at z=0 to r1 at z=h (a cylinder when
/// r0 == r1, a frustum otherwise), `seg` around, `rings` + 1 circles of vertices.
inline Mesh tube(double r0, double r1, double h, int seg, int rings) {
  Mesh m;
  for (int j = 0; j <= rings; ++j) {
    const double t = static_cast<double>(j) / rings;
    const double r = r0 + (r1 - r0) * t;
    for (int i = 0; i < seg; ++i) {
      const double a = 2 * std::numbers::pi * i / seg;
      m.vertices.push_back({r * std::cos(a), r * std::sin(a), h * t});
    }
  }
  auto v = [&](int i, int j) { return static_cast<VertexIndex>(j * seg + (i % seg)); };
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < seg; ++i) {
      m.faces.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      m.faces.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  return m;
}

/// Closed UV sphere of radius r centred at the origin, outward faces.
inline Mesh uv_sphere(double r, int seg, int stacks) {
  Mesh m;
  m.vertices.push_back({0, 0, r});
  for (int j = 1; j < stacks; ++j) {
    const double phi = std::numbers::pi * j / stacks;
    for (int i = 0; i < seg; ++i) {
      const double a = 2 * std::numbers::pi * i / seg;
      m.vertices.push_back({r * std::sin(phi) * std::cos(a), r * std::sin(phi) * std::sin(a), r * std::cos(phi)});
    }
  }
  m.vertices.push_back({0, 0, -r});
  const VertexIndex south = static_cast<VertexIndex>(m.vertices.size() - 1);
  auto v = [&](int i, int j) { return static_cast<VertexIndex>(1 + (j - 1) * seg + (i % seg)); };
  for (int i = 0; i < seg; ++i) m.faces.push_back({0, v(i, 1), v(i + 1, 1)});
  for (int j = 1; j < stacks - 1; ++j)
    for (int i = 0; i < seg; ++i) {
      m.faces.push_back({v(i, j), v(i, j + 1), v(i + 1, j + 1)});
      m.faces.push_back({v(i, j), v(i + 1, j + 1), v(i + 1, j)});
    }
  for (int i = 0; i < seg; ++i) m.faces.push_back({v(i, stacks - 1), south, v(i + 1, stacks - 1)});
  return m;
}

}  // namespace coverit::test
