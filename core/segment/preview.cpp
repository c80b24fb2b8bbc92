#include "core/segment/preview.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace coverit {

namespace {
void append(std::string& s, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}
void append(std::string& s, unsigned long long v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}
}  // namespace

std::array<std::uint8_t, 3> chart_colour(std::uint32_t id) {
  const double h = std::fmod(0.11 + 0.618033988749895 * id, 1.0) * 6.0;
  const double s = id % 2 ? 0.55 : 0.75, v = id % 3 == 1 ? 0.8 : 0.95;
  const int i = static_cast<int>(h);
  const double fr = h - i, p = v * (1 - s), q = v * (1 - s * fr), t = v * (1 - s * (1 - fr));
  double r = v, g = t, b = p;
  switch (i % 6) {
    case 0: r = v, g = t, b = p; break;
    case 1: r = q, g = v, b = p; break;
    case 2: r = p, g = v, b = t; break;
    case 3: r = p, g = q, b = v; break;
    case 4: r = t, g = p, b = v; break;
    default: r = v, g = p, b = q; break;
  }
  auto c = [](double x) { return static_cast<std::uint8_t>(std::lround(std::clamp(x, 0.0, 1.0) * 255)); };
  return {c(r), c(g), c(b)};
}

std::string write_chart_preview_ply(const Mesh& m, const std::vector<std::uint32_t>& chart_of_face) {
  std::string s;
  s.reserve(64 * (m.vertices.size() + m.faces.size()) + 256);
  s += "ply\nformat ascii 1.0\ncomment Cover-it segmentation preview: one colour per chart\n";
  s += "element vertex ";
  append(s, static_cast<unsigned long long>(m.vertices.size()));
  s += "\nproperty float x\nproperty float y\nproperty float z\nelement face ";
  append(s, static_cast<unsigned long long>(m.faces.size()));
  s += "\nproperty list uchar int vertex_indices\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
       "property int chart\nend_header\n";
  for (const Vec3& v : m.vertices) {
    append(s, v.x);
    s += ' ';
    append(s, v.y);
    s += ' ';
    append(s, v.z);
    s += '\n';
  }
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    s += "3";
    for (VertexIndex v : m.faces[f]) {
      s += ' ';
      append(s, static_cast<unsigned long long>(v));
    }
    const std::uint32_t c = f < chart_of_face.size() ? chart_of_face[f] : 0;
    for (std::uint8_t x : chart_colour(c)) {
      s += ' ';
      append(s, static_cast<unsigned long long>(x));
    }
    s += ' ';
    append(s, static_cast<unsigned long long>(c));
    s += '\n';
  }
  return s;
}

std::string write_face_charts(const std::vector<std::uint32_t>& chart_of_face) {
  std::string s;
  s.reserve(6 * chart_of_face.size());
  for (std::uint32_t c : chart_of_face) {
    append(s, static_cast<unsigned long long>(c));
    s += '\n';
  }
  return s;
}

}  // namespace coverit
