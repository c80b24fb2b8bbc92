// PLY (the Stanford "Polygon File Format") reading and writing.
//
// A PLY file is a text header that declares elements (vertex, face, edge, material, ...),
// each with a count and an ordered list of properties, then the data of every element in
// the declared order: ASCII (one record per line) or binary (packed, no padding, little or
// big endian). A property is a scalar or a list: a count followed by that many items, each
// with its own declared type. Lists make records variable-length, so an element we do not
// use cannot be skipped by size: every element is read value by value, and whatever we do
// not keep is dropped.
//
// Every PLY scalar type (at most 32-bit integers, float, double) fits a double exactly, so
// every value is read as a double and counts and indices are checked to be integral.
//
// Before reading a binary element, its count is checked against the bytes that remain
// (each record needs at least its scalars and list counts, and a face at least three
// indices): a count that cannot fit is refused before anything is allocated; so is a
// binary list count. ASCII counts only bound what is reserved: reading stops at the
// record where the text ends, and a list's items must be on its record's line.
//
// Records are numbered from 0 in messages ("file ends in face 7": faces 0..6 are
// complete). Text errors name the line, binary errors the byte offset of the record.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.hpp"
#include "core/mesh/detail/text_cursor.hpp"
#include "core/mesh/mesh_io.hpp"

namespace coverit {
namespace {

enum class Format { Ascii, BinaryLittleEndian, BinaryBigEndian };

enum class Type : std::uint8_t { Int8, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64 };

std::optional<Type> parse_type(std::string_view s) {
  // Both spellings of the PLY specification: the original C names and the sized ones.
  if (s == "char" || s == "int8") return Type::Int8;
  if (s == "uchar" || s == "uint8") return Type::Uint8;
  if (s == "short" || s == "int16") return Type::Int16;
  if (s == "ushort" || s == "uint16") return Type::Uint16;
  if (s == "int" || s == "int32") return Type::Int32;
  if (s == "uint" || s == "uint32") return Type::Uint32;
  if (s == "float" || s == "float32") return Type::Float32;
  if (s == "double" || s == "float64") return Type::Float64;
  return std::nullopt;
}

std::size_t type_size(Type t) {
  switch (t) {
    case Type::Int8:
    case Type::Uint8: return 1;
    case Type::Int16:
    case Type::Uint16: return 2;
    case Type::Int32:
    case Type::Uint32:
    case Type::Float32: return 4;
    case Type::Float64: return 8;
  }
  return 1;
}

/// What a property is for us: a vertex coordinate, the face's index list, or nothing.
enum class Role { Skip, X, Y, Z, FaceIndices };

struct Property {
  std::string name;
  Type type = Type::Float32;  ///< the item type for a list
  bool is_list = false;
  Type count_type = Type::Uint8;
  Role role = Role::Skip;
};

enum class Kind { Vertex, Face, Other };

struct Element {
  std::string name;
  Kind kind = Kind::Other;
  std::uint64_t count = 0;
  std::vector<Property> properties;
  std::size_t line = 0;  ///< header line that declares it
};

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  std::uint64_t vertex_count = 0;
};

std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string singular(const Element& e) {
  if (e.kind == Kind::Vertex) return "vertex";
  if (e.kind == Kind::Face) return "face";
  return "'" + e.name + "' element";
}
std::string plural(const Element& e) {
  if (e.kind == Kind::Vertex) return "vertices";
  if (e.kind == Kind::Face) return "faces";
  return "'" + e.name + "' elements";
}
std::string truncated(const Element& e, std::uint64_t index) {
  return "truncated: expected " + std::to_string(e.count) + " " + plural(e) + ", file ends in " +
         singular(e) + " " + std::to_string(index);
}
std::string record(const Element& e, std::uint64_t index) { return singular(e) + " " + std::to_string(index); }

/// Splits off the next blank-separated token of a header line (empty at its end).
std::string_view next_token(std::string_view& rest) {
  std::size_t b = 0;
  while (b < rest.size() && (rest[b] == ' ' || rest[b] == '\t' || rest[b] == '\r')) ++b;
  std::size_t e = b;
  while (e < rest.size() && !(rest[e] == ' ' || rest[e] == '\t' || rest[e] == '\r')) ++e;
  const std::string_view t = rest.substr(b, e - b);
  rest.remove_prefix(e);
  return t;
}

/// Minimum size of one record: bytes (binary) or values (ASCII).
std::uint64_t min_record_size(const Element& e, bool binary) {
  std::uint64_t n = 0;
  for (const Property& p : e.properties) {
    n += binary ? type_size(p.is_list ? p.count_type : p.type) : 1;
    // A face needs at least three indices, else it is refused anyway.
    if (p.role == Role::FaceIndices) n += 3 * (binary ? type_size(p.type) : 1);
  }
  return n;
}

/// Parses the header; leaves `c` at the first byte of the data.
Header parse_header(detail::TextCursor& c, std::string_view bytes, const std::string& name) {
  if (bytes.empty()) throw UserError(name, 0, "empty file: not a PLY file (missing 'ply' magic)");
  if (c.rest_of_line() != "ply") throw UserError(name, 1, "not a PLY file: missing 'ply' magic on the first line");

  Header h;
  bool have_format = false;
  for (;;) {
    if (c.at_end()) throw UserError(name, c.line(), "missing end_header: the PLY header never ends");
    const std::size_t line = c.line();
    std::string_view rest = c.rest_of_line();
    const std::string_view key = next_token(rest);
    auto fail = [&](const std::string& what) { throw UserError(name, line, what); };
    auto clip = [](std::string_view t) { return std::string(detail::TextCursor::clip(t)); };
    auto expect_end = [&] {
      const std::string_view extra = next_token(rest);
      if (!extra.empty()) fail("unexpected '" + clip(extra) + "' at the end of the header line");
    };

    if (key.empty() || key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      if (!have_format) fail("missing format line before end_header");
      break;
    }
    if (key == "format") {
      if (have_format) fail("second format line");
      const std::string_view f = next_token(rest);
      if (f == "ascii") {
        h.format = Format::Ascii;
      } else if (f == "binary_little_endian") {
        h.format = Format::BinaryLittleEndian;
      } else if (f == "binary_big_endian") {
        h.format = Format::BinaryBigEndian;
      } else {
        fail("unknown format '" + clip(f) + "' (expected ascii, binary_little_endian or binary_big_endian)");
      }
      const std::string_view version = next_token(rest);
      double v = 0;
      const auto r = std::from_chars(version.data(), version.data() + version.size(), v);
      if (version.empty() || r.ec != std::errc() || r.ptr != version.data() + version.size() || v != 1.0)
        fail("unsupported PLY version '" + clip(version) + "' (expected 1.0)");
      expect_end();
      have_format = true;
      continue;
    }
    if (!have_format) fail("missing format line (found '" + clip(key) + "' first)");
    if (key == "element") {
      Element e;
      e.name = std::string(next_token(rest));
      const std::string_view count = next_token(rest);
      if (e.name.empty() || count.empty()) fail("element line needs a name and a count");
      if (count.front() == '-') fail("negative count '" + clip(count) + "' for element '" + e.name + "'");
      const auto r = std::from_chars(count.data(), count.data() + count.size(), e.count);
      if (r.ec == std::errc::result_out_of_range) fail("absurd count '" + clip(count) + "' for element '" + e.name + "'");
      if (r.ec != std::errc() || r.ptr != count.data() + count.size())
        fail("bad count '" + clip(count) + "' for element '" + e.name + "'");
      expect_end();
      e.kind = e.name == "vertex" ? Kind::Vertex : e.name == "face" ? Kind::Face : Kind::Other;
      for (const Element& other : h.elements)
        if (other.name == e.name && e.kind != Kind::Other) fail("element '" + e.name + "' declared twice");
      e.line = line;
      h.elements.push_back(std::move(e));
      continue;
    }
    if (key == "property") {
      if (h.elements.empty()) fail("property before any element");
      Property p;
      std::string_view t = next_token(rest);
      if (t == "list") {
        p.is_list = true;
        const std::string_view ct = next_token(rest);
        const auto count_type = parse_type(ct);
        if (!count_type) fail("unknown type '" + clip(ct) + "' for a list count");
        p.count_type = *count_type;
        t = next_token(rest);
      }
      const auto type = parse_type(t);
      if (!type) fail("unknown type '" + clip(t) + "'");
      p.type = *type;
      p.name = std::string(next_token(rest));
      if (p.name.empty()) fail("property without a name");
      expect_end();
      h.elements.back().properties.push_back(std::move(p));
      continue;
    }
    fail("unknown header line '" + clip(key) + "'");
  }

  // Roles: which properties make the mesh.
  bool have_vertex = false;
  bool have_face = false;
  for (Element& e : h.elements) {
    if (e.kind == Kind::Vertex) {
      have_vertex = true;
      if (e.count > std::numeric_limits<VertexIndex>::max())
        throw UserError(name, e.line, "absurd vertex count " + std::to_string(e.count));
      h.vertex_count = e.count;
      for (const char* axis : {"x", "y", "z"}) {
        Property* found = nullptr;
        for (Property& p : e.properties)
          if (p.name == axis) found = &p;
        if (!found) throw UserError(name, e.line, std::string("vertex element has no property '") + axis + "'");
        if (found->is_list) throw UserError(name, e.line, std::string("vertex property '") + axis + "' is a list");
        found->role = axis[0] == 'x' ? Role::X : axis[0] == 'y' ? Role::Y : Role::Z;
      }
    } else if (e.kind == Kind::Face) {
      have_face = true;
      Property* found = nullptr;
      for (Property& p : e.properties)
        if (!found && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) found = &p;
      if (!found) throw UserError(name, e.line, "face element has no list property 'vertex_indices'");
      found->role = Role::FaceIndices;
    }
  }
  if (!have_vertex) throw UserError(name, 0, "no 'vertex' element in the PLY header");
  if (!have_face) throw UserError(name, 0, "no faces: no 'face' element in the PLY header");
  for (const Element& e : h.elements)
    if (e.kind == Kind::Face && e.count == 0) throw UserError(name, e.line, "no faces: the face element has count 0");
  return h;
}

/// Binary data: values at a byte offset, in the file's byte order.
class BinarySource {
public:
  BinarySource(std::string_view data, std::size_t pos, bool big_endian, const std::string& name)
      : d_(data), pos_(pos), big_(big_endian), name_(name) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw UserError(name_, 0, "byte offset " + std::to_string(record_begin_) + ": " + what);
  }
  [[noreturn]] void fail_here(const std::string& what) const {
    throw UserError(name_, 0, "byte offset " + std::to_string(pos_) + ": " + what);
  }

  /// Refuses a count whose records cannot fit in the remaining bytes.
  void check_count(const Element& e) const {
    const std::uint64_t min = min_record_size(e, true);
    const std::uint64_t remaining = d_.size() - pos_;
    if (e.count <= remaining / min) return;
    bool fixed = true;
    for (const Property& p : e.properties) fixed = fixed && !p.is_list;
    if (fixed) fail_here(truncated(e, remaining / min));
    fail_here("truncated: expected " + std::to_string(e.count) + " " + plural(e) + " of at least " +
              std::to_string(min) + " bytes each, but only " + std::to_string(remaining) +
              " bytes remain (room for at most " + std::to_string(remaining / min) + ")");
  }
  void begin_record(const Element&, std::uint64_t) { record_begin_ = pos_; }
  void end_record(const Element&, std::uint64_t) {}

  double value(Type t, const Element& e, std::uint64_t index) {
    const std::size_t n = type_size(t);
    if (d_.size() - pos_ < n) fail(truncated(e, index));
    std::uint64_t bits = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const auto byte = static_cast<std::uint64_t>(static_cast<unsigned char>(d_[pos_ + k]));
      bits |= byte << (8 * (big_ ? n - 1 - k : k));
    }
    pos_ += n;
    switch (t) {
      case Type::Int8: return static_cast<std::int8_t>(static_cast<std::uint8_t>(bits));
      case Type::Uint8: return static_cast<std::uint8_t>(bits);
      case Type::Int16: return static_cast<std::int16_t>(static_cast<std::uint16_t>(bits));
      case Type::Uint16: return static_cast<std::uint16_t>(bits);
      case Type::Int32: return static_cast<std::int32_t>(static_cast<std::uint32_t>(bits));
      case Type::Uint32: return static_cast<std::uint32_t>(bits);
      case Type::Float32: return std::bit_cast<float>(static_cast<std::uint32_t>(bits));
      case Type::Float64: return std::bit_cast<double>(bits);
    }
    return 0;
  }

  void check_list(std::uint64_t n, Type t, const Element& e, std::uint64_t index) const {
    const std::uint64_t remaining = d_.size() - pos_;
    if (n > remaining / type_size(t))
      fail("truncated: " + record(e, index) + " declares a list of " + std::to_string(n) + " items but only " +
           std::to_string(remaining) + " bytes remain (of " + std::to_string(e.count) + " " + plural(e) + ")");
  }

  std::uint64_t max_records(const Element& e) const { return (d_.size() - pos_) / min_record_size(e, true); }
  std::size_t trailing_bytes() const { return d_.size() - pos_; }

private:
  std::string_view d_;
  std::size_t pos_ = 0;
  std::size_t record_begin_ = 0;
  bool big_ = false;
  const std::string& name_;
};

/// ASCII data: one record per line, values separated by blanks.
class AsciiSource {
public:
  AsciiSource(detail::TextCursor& c, std::size_t size) : c_(c), size_(size) {}

  [[noreturn]] void fail(const std::string& what) const { c_.fail(what); }

  /// How many records of `e` could fit in the remaining text: every value takes at least
  /// one character and one separator. Text readers find truncation record by record (to
  /// name the record where the file ends), so this only bounds what is reserved.
  std::uint64_t max_records(const Element& e) const {
    const std::uint64_t remaining = size_ - c_.pos();
    return (remaining + 1) / 2 / min_record_size(e, false);
  }
  void begin_record(const Element& e, std::uint64_t index) {
    c_.skip_space();
    if (c_.at_end()) c_.fail(truncated(e, index));
  }
  void end_record(const Element& e, std::uint64_t index) {
    if (!c_.at_line_end())
      c_.fail(record(e, index) + ": more values on the line than the header declares ('" +
              std::string(detail::TextCursor::clip(c_.token())) + "')");
  }

  double value(Type, const Element& e, std::uint64_t index) {
    const std::string_view t = c_.token();
    if (t.empty()) {
      if (c_.at_end()) c_.fail(truncated(e, index));
      c_.fail(record(e, index) + ": fewer values on the line than the header declares");
    }
    // Permissive on purpose (nan/inf accepted): only coordinates must be finite, and
    // they are checked by the caller with a clearer message.
    double v = 0;
    const char* b = t.data();
    const char* end = t.data() + t.size();
    if (*b == '+') ++b;
    const auto r = std::from_chars(b, end, v);
    if (r.ec != std::errc() || r.ptr != end)
      c_.fail(record(e, index) + ": bad number '" + std::string(detail::TextCursor::clip(t)) + "'");
    return v;
  }

  /// Nothing to check up front: list items must be on the record's line, so a wrong
  /// count ends at the line end or the file end, with the record named.
  void check_list(std::uint64_t, Type, const Element&, std::uint64_t) const {}

private:
  detail::TextCursor& c_;
  std::size_t size_;
};

/// A list count or vertex index read as a double: a non-negative integer, or nullopt.
std::optional<std::uint64_t> as_whole(double v) {
  if (!(v >= 0) || v > 9.0e15 || v != std::floor(v)) return std::nullopt;
  return static_cast<std::uint64_t>(v);
}

/// Reads every element in order from `src` (binary or ASCII) into `out`.
template <class Source>
void read_data(Source& src, const Header& h, MeshReadResult& out) {
  std::vector<VertexIndex> polygon;
  std::size_t triangulated = 0;
  for (const Element& e : h.elements) {
    if (e.properties.empty()) continue;  // no data at all, whatever the count
    if constexpr (requires { src.check_count(e); }) src.check_count(e);
    // Reserve no more than the rest of the file can hold.
    const std::uint64_t expected = std::min(e.count, src.max_records(e));
    if (e.kind == Kind::Vertex) out.mesh.vertices.reserve(expected);
    if (e.kind == Kind::Face) out.mesh.faces.reserve(out.mesh.faces.size() + expected);
    for (std::uint64_t i = 0; i < e.count; ++i) {
      src.begin_record(e, i);
      Vec3 p{};
      polygon.clear();
      for (const Property& prop : e.properties) {
        if (!prop.is_list) {
          const double v = src.value(prop.type, e, i);
          if (prop.role == Role::X) p.x = v;
          if (prop.role == Role::Y) p.y = v;
          if (prop.role == Role::Z) p.z = v;
          continue;
        }
        const double c = src.value(prop.count_type, e, i);
        const auto n = as_whole(c);
        if (!n) src.fail(record(e, i) + ": bad list count " + num(c) + " for '" + prop.name + "'");
        src.check_list(*n, prop.type, e, i);
        for (std::uint64_t k = 0; k < *n; ++k) {
          const double v = src.value(prop.type, e, i);
          if (prop.role != Role::FaceIndices) continue;
          const auto idx = as_whole(v);
          if (!idx || *idx >= h.vertex_count)
            src.fail(record(e, i) + ": vertex index " + num(v) + " out of range (" + std::to_string(h.vertex_count) +
                     " vertices)");
          polygon.push_back(static_cast<VertexIndex>(*idx));
        }
        if (prop.role == Role::FaceIndices && *n < 3)
          src.fail(record(e, i) + " has " + std::to_string(*n) + " vertices (at least 3 needed)");
      }
      src.end_record(e, i);
      if (e.kind == Kind::Vertex) {
        for (const char* axis : {"x", "y", "z"}) {
          const double v = axis[0] == 'x' ? p.x : axis[0] == 'y' ? p.y : p.z;
          if (!std::isfinite(v))
            src.fail(record(e, i) + ": coordinate " + axis + " is " + (std::isnan(v) ? "NaN" : "infinite") +
                     ", not a finite number");
        }
        out.mesh.vertices.push_back(p);
      } else if (e.kind == Kind::Face) {
        // Polygons become fans around their first vertex.
        for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
          out.mesh.faces.push_back({polygon[0], polygon[k], polygon[k + 1]});
        if (polygon.size() > 3) ++triangulated;
      }
    }
  }
  if (triangulated > 0)
    out.warnings.push_back(std::to_string(triangulated) + " polygons with more than 3 vertices triangulated");
}

void append_number(std::string& out, double v) {
  // Shortest representation that reads back as the same double (never more than
  // max_digits10 significant digits), independent of the locale.
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void append_le(std::string& out, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<char>((v >> (8 * k)) & 0xffu));
}

std::string ply_header(const Mesh& m, const char* format, const char* coord_type) {
  // "int" is what every reader knows; "uint" only when indices need the 32nd bit.
  const char* index_type =
      m.num_vertices() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()) ? "uint" : "int";
  std::string h = "ply\nformat ";
  h += format;
  h += " 1.0\ncomment Cover-it\nelement vertex " + std::to_string(m.num_vertices()) + "\n";
  for (const char* axis : {"x", "y", "z"}) h += std::string("property ") + coord_type + " " + axis + "\n";
  h += "element face " + std::to_string(m.num_faces()) + "\n";
  h += std::string("property list uchar ") + index_type + " vertex_indices\nend_header\n";
  return h;
}

}  // namespace

MeshReadResult read_ply(std::string_view bytes, const std::string& name) {
  detail::TextCursor c(bytes, name);
  const Header h = parse_header(c, bytes, name);
  MeshReadResult out;
  if (h.format == Format::Ascii) {
    AsciiSource src(c, bytes.size());
    read_data(src, h, out);
    c.skip_space();
    if (!c.at_end()) out.warnings.push_back("data after the last element ignored (line " + std::to_string(c.line()) + ")");
  } else {
    BinarySource src(bytes, c.pos(), h.format == Format::BinaryBigEndian, name);
    read_data(src, h, out);
    if (src.trailing_bytes() > 0)
      out.warnings.push_back(std::to_string(src.trailing_bytes()) + " bytes after the last element ignored");
  }
  return out;
}

std::string write_ply_ascii(const Mesh& m) {
  std::string out = ply_header(m, "ascii", "double");
  for (const Vec3& v : m.vertices) {
    append_number(out, v.x);
    out += ' ';
    append_number(out, v.y);
    out += ' ';
    append_number(out, v.z);
    out += '\n';
  }
  for (const Triangle& t : m.faces) {
    out += '3';
    for (VertexIndex i : t) {
      out += ' ';
      out += std::to_string(i);
    }
    out += '\n';
  }
  return out;
}

std::string write_ply_binary(const Mesh& m) {
  std::string out = ply_header(m, "binary_little_endian", "float");
  out.reserve(out.size() + m.num_vertices() * 12 + m.num_faces() * 13);
  for (const Vec3& v : m.vertices)
    for (int k = 0; k < 3; ++k) append_le(out, std::bit_cast<std::uint32_t>(static_cast<float>(v[k])));
  for (const Triangle& t : m.faces) {
    out.push_back(3);
    for (VertexIndex i : t) append_le(out, i);
  }
  return out;
}

}  // namespace coverit
