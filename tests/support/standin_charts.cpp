#include "tests/support/standin_charts.hpp"

#include <cmath>
#include <numbers>
#include <unordered_map>

namespace coverit::standin {
namespace {
std::uint64_t ekey(VertexIndex a, VertexIndex b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}
Vec3 centroid(const Mesh& m, std::size_t f) {
  const Triangle& t = m.faces[f];
  return (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
}
// Rings of vertices (j = 0..rings) of `segments` each, with quads between; pos(i, j).
template <class Pos>
void grid(Mesh& m, int segments, int rings, Pos pos) {
  const auto base = static_cast<VertexIndex>(m.vertices.size());
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i < segments; ++i) m.vertices.push_back(pos(i, j));
  auto v = [&](int i, int j) { return base + static_cast<VertexIndex>(j * segments + (i % segments)); };
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      m.faces.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      m.faces.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
}
constexpr double kPi = std::numbers::pi;
}  // namespace

std::vector<int> charts_by_normal(const Mesh& m, double max_angle_deg) {
  const std::size_t n = m.num_faces();
  std::vector<Vec3> nrm(n);
  for (std::size_t f = 0; f < n; ++f) nrm[f] = normalized(face_area_vector(m, f));
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> edge_faces;
  for (std::size_t f = 0; f < n; ++f)
    for (int k = 0; k < 3; ++k) edge_faces[ekey(m.faces[f][k], m.faces[f][(k + 1) % 3])].push_back(static_cast<std::uint32_t>(f));
  const double cos_max = std::cos(max_angle_deg * kPi / 180);
  std::vector<int> chart(n, -1);
  int next = 0;
  std::vector<std::uint32_t> stack;
  for (std::size_t s = 0; s < n; ++s) {
    if (chart[s] >= 0) continue;
    const int c = next++;
    const Vec3 seed = nrm[s];
    chart[s] = c;
    stack.assign(1, static_cast<std::uint32_t>(s));
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k)
        for (std::uint32_t g : edge_faces[ekey(m.faces[f][k], m.faces[f][(k + 1) % 3])])
          if (chart[g] < 0 && dot(nrm[g], seed) >= cos_max) {
            chart[g] = c;
            stack.push_back(g);
          }
    }
  }
  return chart;
}

Mesh open_cylinder(double r, double h, int segments, int rings) {
  Mesh m;
  grid(m, segments, rings, [&](int i, int j) {
    const double a = 2 * kPi * i / segments;
    return Vec3{r * std::cos(a), r * std::sin(a), h * j / rings};
  });
  return m;
}

std::vector<int> cylinder_halves(const Mesh& cyl) {
  std::vector<int> c(cyl.num_faces());
  for (std::size_t f = 0; f < c.size(); ++f) c[f] = centroid(cyl, f).x >= 0 ? 0 : 1;
  return c;
}

Mesh closed_cylinder(double r, double h, int segments, int rings) {
  Mesh m = open_cylinder(r, h, segments, rings);
  const auto bottom = static_cast<VertexIndex>(m.vertices.size());
  m.vertices.push_back({0, 0, 0});
  m.vertices.push_back({0, 0, h});
  const auto top = bottom + 1;
  const auto seg = static_cast<VertexIndex>(segments);
  for (VertexIndex i = 0; i < seg; ++i) {
    m.faces.push_back({bottom, (i + 1) % seg, i});
    m.faces.push_back({top, static_cast<VertexIndex>(rings) * seg + i, static_cast<VertexIndex>(rings) * seg + (i + 1) % seg});
  }
  return m;
}

std::vector<int> closed_cylinder_charts(const Mesh& m) {
  std::vector<int> c(m.num_faces());
  for (std::size_t f = 0; f < c.size(); ++f) {
    const Vec3 n = normalized(face_area_vector(m, f));
    c[f] = n.z < -0.9 ? 1 : (n.z > 0.9 ? 2 : 0);
  }
  return c;
}

Mesh open_cone(double r, double h, int segments, int rings) {
  Mesh m;
  grid(m, segments, rings - 1, [&](int i, int j) {
    const double a = 2 * kPi * i / segments, t = 1.0 - static_cast<double>(j) / rings;  // t: 1 at base
    return Vec3{r * t * std::cos(a), r * t * std::sin(a), h * (1 - t)};
  });
  const auto apex = static_cast<VertexIndex>(m.vertices.size());
  m.vertices.push_back({0, 0, h});
  const auto last = static_cast<VertexIndex>((rings - 1) * segments);
  const auto seg = static_cast<VertexIndex>(segments);
  for (VertexIndex i = 0; i < seg; ++i) m.faces.push_back({last + i, last + (i + 1) % seg, apex});
  return m;
}

Mesh hemisphere(double r, int segments, int rings) {
  Mesh m;
  grid(m, segments, rings - 1, [&](int i, int j) {
    const double a = 2 * kPi * i / segments, phi = 0.5 * kPi * j / rings;
    return Vec3{r * std::cos(phi) * std::cos(a), r * std::cos(phi) * std::sin(a), r * std::sin(phi)};
  });
  const auto pole = static_cast<VertexIndex>(m.vertices.size());
  m.vertices.push_back({0, 0, r});
  const auto last = static_cast<VertexIndex>((rings - 1) * segments);
  const auto seg = static_cast<VertexIndex>(segments);
  for (VertexIndex i = 0; i < seg; ++i) m.faces.push_back({last + i, last + (i + 1) % seg, pole});
  return m;
}

Mesh sphere(double r, int segments, int rings) {
  Mesh m;
  grid(m, segments, rings - 2, [&](int i, int j) {
    const double a = 2 * kPi * i / segments, phi = -0.5 * kPi + kPi * (j + 1) / rings;
    return Vec3{r * std::cos(phi) * std::cos(a), r * std::cos(phi) * std::sin(a), r * std::sin(phi)};
  });
  const auto south = static_cast<VertexIndex>(m.vertices.size());
  m.vertices.push_back({0, 0, -r});
  m.vertices.push_back({0, 0, r});
  const auto north = south + 1;
  const auto seg = static_cast<VertexIndex>(segments);
  const auto last = static_cast<VertexIndex>((rings - 2) * segments);
  for (VertexIndex i = 0; i < seg; ++i) {
    m.faces.push_back({south, (i + 1) % seg, i});
    m.faces.push_back({last + i, last + (i + 1) % seg, north});
  }
  return m;
}

std::vector<int> sphere_octants(const Mesh& m) {
  std::vector<int> c(m.num_faces());
  for (std::size_t f = 0; f < c.size(); ++f) {
    const Vec3 p = centroid(m, f);
    c[f] = (p.x >= 0 ? 1 : 0) + (p.y >= 0 ? 2 : 0) + (p.z >= 0 ? 4 : 0);
  }
  return c;
}

std::vector<int> charts_by_axis(const Mesh& m) {
  std::vector<int> c(m.num_faces());
  for (std::size_t f = 0; f < c.size(); ++f) {
    const Vec3 n = face_area_vector(m, f);
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(n[k]) > std::abs(n[axis])) axis = k;
    c[f] = 2 * axis + (n[axis] >= 0 ? 1 : 0);
  }
  return c;
}

}  // namespace coverit::standin
