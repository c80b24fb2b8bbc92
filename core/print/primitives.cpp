#include "core/print/primitives.hpp"

#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace coverit {

Mesh icosphere(double radius_mm, int subdivisions, Vec3 centre) {
  Mesh m;
  const double p = (1 + std::sqrt(5.0)) / 2;
  const Vec3 v[12] = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
                      {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
  for (const Vec3& x : v) m.vertices.push_back(normalized(x));
  m.faces = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
             {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::unordered_map<std::uint64_t, VertexIndex> mid;
    auto midpoint = [&](VertexIndex a, VertexIndex b) {
      const std::uint64_t key = a < b ? (std::uint64_t(a) << 32 | b) : (std::uint64_t(b) << 32 | a);
      const auto [it, inserted] = mid.try_emplace(key, VertexIndex(m.vertices.size()));
      if (inserted) m.vertices.push_back(normalized(m.vertices[a] + m.vertices[b]));
      return it->second;
    };
    std::vector<Triangle> faces;
    faces.reserve(m.faces.size() * 4);
    for (const Triangle& t : m.faces) {
      const VertexIndex a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      faces.push_back({t[0], a, c});
      faces.push_back({t[1], b, a});
      faces.push_back({t[2], c, b});
      faces.push_back({a, b, c});
    }
    m.faces = std::move(faces);
  }
  for (Vec3& x : m.vertices) x = centre + x * radius_mm;
  return m;
}

Mesh box_mesh(Vec3 lo, Vec3 hi, int n) {
  if (n < 1) n = 1;
  Mesh m;
  std::unordered_map<std::uint64_t, VertexIndex> index;  // grid point → vertex
  auto vertex = [&](int i, int j, int k) {
    const std::uint64_t key = (std::uint64_t(i) << 40) | (std::uint64_t(j) << 20) | std::uint64_t(k);
    const auto [it, inserted] = index.try_emplace(key, VertexIndex(m.vertices.size()));
    if (inserted)
      m.vertices.push_back({lo.x + (hi.x - lo.x) * i / n, lo.y + (hi.y - lo.y) * j / n, lo.z + (hi.z - lo.z) * k / n});
    return it->second;
  };
  // Each face: fixed axis `a` at side s (0 or n); (u, w) the other two axes, ordered so
  // that u × w points outward on the side s = n.
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s <= n; s += n) {
      const int u = (a + 1) % 3, w = (a + 2) % 3;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          int c[4][3];
          const int uv[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
          for (int q = 0; q < 4; ++q) {
            c[q][a] = s;
            c[q][u] = uv[q][0];
            c[q][w] = uv[q][1];
          }
          VertexIndex idx[4];
          for (int q = 0; q < 4; ++q) idx[q] = vertex(c[q][0], c[q][1], c[q][2]);
          if (s == n) {
            m.faces.push_back({idx[0], idx[1], idx[2]});
            m.faces.push_back({idx[0], idx[2], idx[3]});
          } else {
            m.faces.push_back({idx[0], idx[2], idx[1]});
            m.faces.push_back({idx[0], idx[3], idx[2]});
          }
        }
    }
  return m;
}

}  // namespace coverit
