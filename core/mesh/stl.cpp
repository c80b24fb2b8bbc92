// STL, ASCII and binary. STL stores each facet's three corners; shared vertices are
// recovered by welding corners closer than a tolerance (weld_map).
//
// Binary: 80-byte header, uint32 facet count, 50 bytes per facet (normal, 3 corners as
// float32 little-endian, uint16 attribute). A binary file may start with "solid" too, so
// the size test (84 + 50·n == file size) decides, not the first word.
#include <cmath>
#include <bit>
#include <cstring>
#include <string>

#include "core/common/error.hpp"
#include "core/mesh/detail/number_format.hpp"
#include "core/mesh/detail/text_cursor.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/mesh/weld.hpp"

namespace coverit {
namespace {

float read_f32_le(const char* p) {
  std::uint32_t u;
  std::memcpy(&u, p, 4);
  if constexpr (std::endian::native == std::endian::big) u = __builtin_bswap32(u);
  return std::bit_cast<float>(u);
}

std::uint32_t read_u32_le(const char* p) {
  std::uint32_t u;
  std::memcpy(&u, p, 4);
  if constexpr (std::endian::native == std::endian::big) u = __builtin_bswap32(u);
  return u;
}

bool looks_ascii(std::string_view bytes) {
  // "solid" then text; a binary file whose header starts with "solid" is caught by the
  // size test first.
  std::size_t i = 0;
  while (i < bytes.size() && (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\r' || bytes[i] == '\n')) ++i;
  return bytes.substr(i, 5) == "solid";
}

MeshReadResult finish(std::vector<Vec3>&& corners, const std::string& name, const StlReadOptions& opt) {
  if (corners.empty()) throw UserError(name, 0, "STL has no facets");
  std::size_t distinct = 0;
  const std::vector<VertexIndex> map = weld_map(corners, opt.weld_tolerance, &distinct);
  MeshReadResult r;
  r.mesh.vertices.resize(distinct);
  for (std::size_t i = 0; i < corners.size(); ++i) r.mesh.vertices[map[i]] = corners[i];
  r.mesh.faces.resize(corners.size() / 3);
  for (std::size_t f = 0; f < r.mesh.faces.size(); ++f)
    r.mesh.faces[f] = {map[3 * f], map[3 * f + 1], map[3 * f + 2]};
  r.welded_vertices = corners.size() - distinct;
  return r;
}

MeshReadResult read_binary(std::string_view bytes, const std::string& name, const StlReadOptions& opt) {
  if (bytes.size() < 84)
    throw UserError(name, 0, "truncated binary STL: " + std::to_string(bytes.size()) +
                                 " bytes, less than the 84-byte header");
  const std::uint64_t n = read_u32_le(bytes.data() + 80);
  const std::uint64_t expected = 84 + 50 * n;
  if (bytes.size() < expected) {
    const std::uint64_t have = (bytes.size() - 84) / 50;
    throw UserError(name, 0, "truncated binary STL: header says " + std::to_string(n) +
                                 " facets (" + std::to_string(expected) + " bytes), file has " +
                                 std::to_string(bytes.size()) + " bytes (" + std::to_string(have) +
                                 " whole facets)");
  }
  if (bytes.size() > expected && bytes.size() - expected >= 50)
    throw UserError(name, 0, "binary STL facet count in header (" + std::to_string(n) +
                                 ") disagrees with the file size (" + std::to_string(bytes.size()) +
                                 " bytes = " + std::to_string((bytes.size() - 84) / 50) + " facets)");
  if (n == 0) throw UserError(name, 0, "STL has no facets (header facet count is 0)");
  std::vector<Vec3> corners(3 * n);
  const char* p = bytes.data() + 84;
  for (std::uint64_t f = 0; f < n; ++f, p += 50) {
    for (int c = 0; c < 3; ++c) {
      const char* q = p + 12 + 12 * c;
      Vec3 v{read_f32_le(q), read_f32_le(q + 4), read_f32_le(q + 8)};
      if (!is_finite(v))
        throw UserError(name, 0, "facet " + std::to_string(f) + " (byte " + std::to_string(84 + 50 * f) +
                                     "): vertex coordinate is NaN or infinite");
      corners[3 * f + c] = v;
    }
  }
  return finish(std::move(corners), name, opt);
}

MeshReadResult read_ascii(std::string_view bytes, const std::string& name, const StlReadOptions& opt) {
  detail::TextCursor c(bytes, name);
  c.skip_space();
  if (c.token() != "solid") c.fail("ASCII STL must start with 'solid'");
  c.rest_of_line();  // solid name
  std::vector<Vec3> corners;
  bool ended = false;
  while (true) {
    std::string_view t = c.token_any_line();
    if (t.empty()) break;
    if (t == "endsolid") {
      ended = true;
      break;
    }
    if (t != "facet") c.fail("expected 'facet' or 'endsolid', found '" + std::string(c.clip(t)) + "'");
    if (c.token() != "normal") c.fail("expected 'normal' after 'facet'");
    for (int i = 0; i < 3; ++i) c.number("facet normal component");
    if (c.token_any_line() != "outer" || c.token() != "loop") c.fail("expected 'outer loop'");
    for (int k = 0; k < 3; ++k) {
      if (c.token_any_line() != "vertex")
        c.fail("expected 'vertex' (a facet has exactly 3 vertices)");
      Vec3 v;
      v.x = c.number("vertex x");
      v.y = c.number("vertex y");
      v.z = c.number("vertex z");
      corners.push_back(v);
    }
    if (c.token_any_line() != "endloop") c.fail("expected 'endloop' (a facet has exactly 3 vertices)");
    if (c.token_any_line() != "endfacet") c.fail("expected 'endfacet'");
  }
  if (!ended) c.fail("unexpected end of file: missing 'endsolid'");
  MeshReadResult r = finish(std::move(corners), name, opt);
  return r;
}

}  // namespace

MeshReadResult read_stl(std::string_view bytes, const std::string& name, const StlReadOptions& opt) {
  if (bytes.empty()) throw UserError(name, 0, "empty file");
  // A file whose size matches its binary facet count is binary even if it starts with
  // "solid" (many exporters write that into the header).
  if (bytes.size() >= 84) {
    const std::uint64_t n = read_u32_le(bytes.data() + 80);
    if (84 + 50 * n == bytes.size()) return read_binary(bytes, name, opt);
  }
  if (looks_ascii(bytes)) {
    // Binary data after "solid": report as binary when it has NUL bytes.
    if (bytes.find('\0') != std::string_view::npos && bytes.size() >= 84) return read_binary(bytes, name, opt);
    return read_ascii(bytes, name, opt);
  }
  return read_binary(bytes, name, opt);
}

namespace {
void put_f32(std::string& s, float f) {
  std::uint32_t u = std::bit_cast<std::uint32_t>(f);
  if constexpr (std::endian::native == std::endian::big) u = __builtin_bswap32(u);
  char b[4];
  std::memcpy(b, &u, 4);
  s.append(b, 4);
}
}  // namespace

std::string write_stl_binary(const Mesh& m, std::string_view header) {
  std::string s(80, '\0');
  // A header must not start with "solid" or readers take the file for ASCII.
  std::string h(header.substr(0, 80));
  if (h.rfind("solid", 0) == 0) h[0] = 'S';
  std::memcpy(s.data(), h.data(), h.size());
  const std::uint32_t n = static_cast<std::uint32_t>(m.faces.size());
  char nb[4];
  std::uint32_t nl = n;
  if constexpr (std::endian::native == std::endian::big) nl = __builtin_bswap32(nl);
  std::memcpy(nb, &nl, 4);
  s.append(nb, 4);
  s.reserve(84 + 50 * std::size_t(n));
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    // The normal of the corners as stored (floats), computed as ADMesh recomputes it, so
    // that it finds it consistent even for slivers; the double normal where that
    // degenerates.
    float q[3][3];
    for (int i = 0; i < 3; ++i) {
      const Vec3& v = m.vertices[m.faces[f][i]];
      q[i][0] = float(v.x), q[i][1] = float(v.y), q[i][2] = float(v.z);
    }
    const float e1[3] = {q[1][0] - q[0][0], q[1][1] - q[0][1], q[1][2] - q[0][2]};
    const float e2[3] = {q[2][0] - q[0][0], q[2][1] - q[0][1], q[2][2] - q[0][2]};
    // ADMesh's own rounding: each first product rounded to float, the second kept in
    // double, the difference rounded to float (it decides slivers a float ulp thick).
    auto cross = [](float a, float b, float c2, float d) {
      return float(double(float(double(a) * double(b))) - double(c2) * double(d));
    };
    float c[3] = {cross(e1[1], e2[2], e1[2], e2[1]), cross(e1[2], e2[0], e1[0], e2[2]), cross(e1[0], e2[1], e1[1], e2[0])};
    const float len = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    Vec3 nrm;
    if (len > 0 && std::isfinite(len)) {
      for (float& x : c) x /= len;
      nrm = {c[0], c[1], c[2]};
    } else {
      nrm = normalized(face_area_vector(m, f));
    }
    put_f32(s, float(nrm.x));
    put_f32(s, float(nrm.y));
    put_f32(s, float(nrm.z));
    for (VertexIndex vi : m.faces[f]) {
      const Vec3& v = m.vertices[vi];
      put_f32(s, float(v.x));
      put_f32(s, float(v.y));
      put_f32(s, float(v.z));
    }
    s.append(2, '\0');
  }
  return s;
}

std::string write_stl_ascii(const Mesh& m, std::string_view solid_name) {
  std::string s = "solid " + std::string(solid_name) + "\n";
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const Vec3 nrm = normalized(face_area_vector(m, f));
    s += "facet normal ";
    detail::append_number(s, nrm.x); s += ' ';
    detail::append_number(s, nrm.y); s += ' ';
    detail::append_number(s, nrm.z);
    s += "\n outer loop\n";
    for (VertexIndex vi : m.faces[f]) {
      const Vec3& v = m.vertices[vi];
      s += "  vertex ";
      detail::append_number(s, v.x); s += ' ';
      detail::append_number(s, v.y); s += ' ';
      detail::append_number(s, v.z); s += '\n';
    }
    s += " endloop\nendfacet\n";
  }
  s += "endsolid " + std::string(solid_name) + "\n";
  return s;
}

}  // namespace coverit
