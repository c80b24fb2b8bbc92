// Wavefront OBJ: "v x y z [w]" and "f a b c ..." with a, a/t, a/t/n or a//n corners,
// 1-based or negative (relative) indices. Polygons are fan-triangulated; groups,
// objects, materials, normals, texture coordinates, lines and points are ignored (with a
// warning where they carry structure the user may expect to be kept).
#include <cmath>
#include <string>

#include "core/common/error.hpp"
#include "core/mesh/detail/number_format.hpp"
#include "core/mesh/detail/text_cursor.hpp"
#include "core/mesh/mesh_io.hpp"

namespace coverit {
namespace {

// A positive index beyond the vertices read so far is legal if the vertex comes later
// in the file; it is checked at the end.
struct ForwardReference {
  std::int64_t index;  // 1-based
  std::size_t line;
};

std::int64_t parse_corner_index(detail::TextCursor& c, std::string_view t) {
  // The vertex index is the part before the first '/'.
  const std::size_t slash = t.find('/');
  const std::string_view v = t.substr(0, slash);
  std::int64_t i = 0;
  const char* b = v.data();
  const char* e = v.data() + v.size();
  const auto r = std::from_chars(b, e, i);
  if (v.empty() || r.ec != std::errc() || r.ptr != e)
    c.fail("bad face vertex index '" + std::string(c.clip(t)) + "'");
  if (i == 0) c.fail("face vertex index 0 (OBJ indices start at 1)");
  // Texture and normal indices are not used, but must be integers when present.
  std::string_view rest = slash == std::string_view::npos ? std::string_view() : t.substr(slash + 1);
  while (!rest.empty()) {
    const std::size_t next = rest.find('/');
    const std::string_view part = rest.substr(0, next);
    std::int64_t k = 0;
    if (!part.empty()) {
      const auto rk = std::from_chars(part.data(), part.data() + part.size(), k);
      if (rk.ec != std::errc() || rk.ptr != part.data() + part.size())
        c.fail("bad face texture/normal index in '" + std::string(c.clip(t)) + "'");
    }
    if (next == std::string_view::npos) break;
    rest = rest.substr(next + 1);
  }
  return i;
}

}  // namespace

MeshReadResult read_obj(std::string_view bytes, const std::string& name) {
  if (bytes.empty()) throw UserError(name, 0, "empty file");
  detail::TextCursor c(bytes, name);
  MeshReadResult r;
  Mesh& m = r.mesh;
  std::size_t polygons = 0, groups = 0, ignored_elements = 0;
  std::vector<VertexIndex> poly;
  std::vector<ForwardReference> forward;
  while (!c.at_end()) {
    c.skip_space();
    if (c.at_end()) break;
    const std::size_t line = c.line();
    const std::string_view key = c.token();
    if (key == "v") {
      Vec3 v;
      v.x = c.number("vertex x");
      v.y = c.number("vertex y");
      v.z = c.number("vertex z");
      if (!c.at_line_end()) {
        const double w = c.number("vertex w");
        if (w == 0) c.fail("vertex weight w is 0");
        v = v / w;
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
          c.fail("vertex divided by its weight w is not finite");
      }
      // Trailing vertex colours (r g b) are a common extension: ignore them.
      c.rest_of_line();
      m.vertices.push_back(v);
    } else if (key == "f") {
      poly.clear();
      while (!c.at_line_end()) {
        const std::string_view t = c.token();
        std::int64_t i = parse_corner_index(c, t);
        const std::int64_t n = static_cast<std::int64_t>(m.vertices.size());
        if (i < 0) {
          i = n + i + 1;  // -1 is the last vertex defined so far
          if (i < 1)
            c.fail("relative face vertex index " + std::string(c.clip(t)) + " reaches before the first vertex (" +
                   std::to_string(n) + " vertices defined so far)");
        } else if (i > n) {
          if (i > std::int64_t(bytes.size())) c.fail("face vertex index " + std::string(c.clip(t)) + " out of range");
          forward.push_back({i, c.line()});
        }
        poly.push_back(static_cast<VertexIndex>(i - 1));
      }
      c.rest_of_line();
      if (poly.size() < 3)
        throw UserError(name, line, "face with " + std::to_string(poly.size()) + " vertices (needs at least 3)");
      if (poly.size() > 3) ++polygons;
      for (std::size_t k = 1; k + 1 < poly.size(); ++k) m.faces.push_back({poly[0], poly[k], poly[k + 1]});
    } else if (key == "g" || key == "o") {
      ++groups;
      c.rest_of_line();
    } else if (key == "l" || key == "p" || key == "curv" || key == "surf") {
      ++ignored_elements;
      c.rest_of_line();
    } else if (!key.empty() && key[0] == '#') {
      c.rest_of_line();
    } else if (key == "vn" || key == "vt" || key == "vp" || key == "s" || key == "usemtl" || key == "mtllib" ||
               key == "mg" || key == "cstype" || key == "deg" || key == "end" || key == "parm") {
      c.rest_of_line();
    } else {
      throw UserError(name, line, "unknown OBJ statement '" + std::string(c.clip(key)) + "'");
    }
  }
  for (const ForwardReference& ref : forward)
    if (ref.index > std::int64_t(m.vertices.size()))
      throw UserError(name, ref.line, "face vertex index " + std::to_string(ref.index) + " out of range (the file has " +
                                          std::to_string(m.vertices.size()) + " vertices)");
  if (m.faces.empty()) throw UserError(name, 0, "OBJ has no faces");
  if (polygons > 0) r.warnings.push_back(std::to_string(polygons) + " polygons with more than 3 vertices triangulated");
  if (groups > 0) r.warnings.push_back(std::to_string(groups) + " groups/objects ignored: the file is read as one mesh");
  if (ignored_elements > 0) r.warnings.push_back(std::to_string(ignored_elements) + " line/point/curve elements ignored");
  return r;
}

std::string write_obj(const Mesh& m) {
  std::string s = "# Cover-it\n";
  s.reserve(s.size() + m.vertices.size() * 40 + m.faces.size() * 24);
  for (const Vec3& v : m.vertices) {
    s += "v ";
    detail::append_number(s, v.x); s += ' ';
    detail::append_number(s, v.y); s += ' ';
    detail::append_number(s, v.z); s += '\n';
  }
  for (const Triangle& t : m.faces) {
    s += 'f';
    for (VertexIndex i : t) {
      s += ' ';
      detail::append_number(s, static_cast<unsigned long long>(i) + 1);
    }
    s += '\n';
  }
  return s;
}

}  // namespace coverit
