// Object File Format: "[ST][C][N][4][n]OFF", then "V F E", V vertex lines, F face lines
// "n i1 .. in [colour]". '#' starts a comment. Extra per-vertex numbers (normals,
// colours, texture coordinates) and per-face colours are skipped. Binary OFF is refused.
#include <string>

#include "core/common/error.hpp"
#include "core/mesh/detail/number_format.hpp"
#include "core/mesh/detail/text_cursor.hpp"
#include "core/mesh/mesh_io.hpp"

namespace coverit {

MeshReadResult read_off(std::string_view bytes, const std::string& name) {
  if (bytes.empty()) throw UserError(name, 0, "empty file");
  detail::TextCursor c(bytes, name);
  c.skip_space_and_comments('#');
  const std::string_view head = c.token();
  if (head.size() < 3 || head.substr(head.size() - 3) != "OFF")
    c.fail("not an OFF file: first word is '" + std::string(c.clip(head)) + "', expected OFF");
  if (head.find('4') != std::string_view::npos || head.find('n') != std::string_view::npos)
    c.fail("OFF variant '" + std::string(head) + "' (4D or n-dimensional) is not a surface mesh");
  if (!c.at_line_end() && c.peek_token() == "BINARY")
    c.fail("binary OFF is not supported; convert it to ASCII OFF, PLY or STL");
  c.skip_space_and_comments('#');
  const std::uint64_t nv = c.count_any_line("vertex count");
  const std::uint64_t nf = c.count_any_line("face count");
  if (!c.at_line_end()) c.count("edge count");
  c.rest_of_line();
  // Each vertex needs at least 6 bytes ("0 0 0\n"), each face 8: refuse absurd counts
  // before allocating.
  if (nv > bytes.size() / 6 + 1) c.fail("vertex count " + std::to_string(nv) + " is larger than the file can hold");
  if (nf > bytes.size() / 8 + 1) c.fail("face count " + std::to_string(nf) + " is larger than the file can hold");
  MeshReadResult r;
  Mesh& m = r.mesh;
  m.vertices.resize(nv);
  for (std::uint64_t i = 0; i < nv; ++i) {
    c.skip_space_and_comments('#');
    if (c.at_end())
      c.fail("truncated: expected " + std::to_string(nv) + " vertices, file ends at vertex " + std::to_string(i));
    Vec3& v = m.vertices[i];
    v.x = c.number("vertex x");
    v.y = c.number("vertex y");
    v.z = c.number("vertex z");
    c.rest_of_line();
  }
  m.faces.reserve(nf);
  std::size_t polygons = 0;
  std::vector<VertexIndex> poly;
  for (std::uint64_t f = 0; f < nf; ++f) {
    c.skip_space_and_comments('#');
    if (c.at_end())
      c.fail("truncated: expected " + std::to_string(nf) + " faces, file ends at face " + std::to_string(f));
    const std::uint64_t n = c.count("face vertex count");
    if (n < 3) c.fail("face " + std::to_string(f) + " has " + std::to_string(n) + " vertices (needs at least 3)");
    if (n > nv) c.fail("face " + std::to_string(f) + " has " + std::to_string(n) + " vertices, more than the mesh has");
    poly.clear();
    for (std::uint64_t k = 0; k < n; ++k) {
      const std::uint64_t idx = c.count("face vertex index");
      if (idx >= nv)
        c.fail("face " + std::to_string(f) + ": vertex index " + std::to_string(idx) + " out of range (" +
               std::to_string(nv) + " vertices)");
      poly.push_back(static_cast<VertexIndex>(idx));
    }
    c.rest_of_line();  // optional colour
    if (n > 3) ++polygons;
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) m.faces.push_back({poly[0], poly[k], poly[k + 1]});
  }
  if (m.faces.empty()) throw UserError(name, 0, "OFF has no faces");
  if (polygons > 0) r.warnings.push_back(std::to_string(polygons) + " polygons with more than 3 vertices triangulated");
  return r;
}

std::string write_off(const Mesh& m) {
  std::string s = "OFF\n";
  s.reserve(m.vertices.size() * 40 + m.faces.size() * 24 + 32);
  detail::append_number(s, static_cast<unsigned long long>(m.vertices.size())); s += ' ';
  detail::append_number(s, static_cast<unsigned long long>(m.faces.size())); s += " 0\n";
  for (const Vec3& v : m.vertices) {
    detail::append_number(s, v.x); s += ' ';
    detail::append_number(s, v.y); s += ' ';
    detail::append_number(s, v.z); s += '\n';
  }
  for (const Triangle& t : m.faces) {
    s += '3';
    for (VertexIndex i : t) {
      s += ' ';
      detail::append_number(s, static_cast<unsigned long long>(i));
    }
    s += '\n';
  }
  return s;
}

}  // namespace coverit
