// 3MF (3D Manufacturing Format) reading and writing.
//
// A 3MF file is a zip package (Open Packaging Conventions): [Content_Types].xml,
// _rels/.rels whose relationship of type .../2013/01/3dmodel names the model part (nearly
// always /3D/3dmodel.model), and the model part itself, XML:
//
//   <model unit="millimeter" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">
//     <resources>
//       <object id="1" type="model"><mesh>
//         <vertices><vertex x="0" y="0" z="0"/>...</vertices>
//         <triangles><triangle v1="0" v2="1" v3="2"/>...</triangles>
//       </mesh></object>
//       <object id="2"><components><component objectid="1" transform="..."/></components></object>
//     </resources>
//     <build><item objectid="2" transform="..."/></build>
//   </model>
//
// What is printed is the build: every item's object, with components expanded
// recursively, each placed by its transforms. The result is all of it in one Mesh.
//
// Transforms are 12 numbers "m00 m01 m02 m10 m11 m12 m20 m21 m22 m30 m31 m32" of a 4x3
// matrix applied to row vectors: x' = x*m00 + y*m10 + z*m20 + m30 (and so on for y', z').
// A component's transform places it in its parent object, so a point of a component of a
// build item goes through the component's transform first, then the item's.
//
// Units: the model's unit applies to every number. LengthUnit has mm, cm, m and inch;
// the two 3MF units it lacks are converted while reading: micron is read as millimetres
// (coordinates ×0.001) and foot as inches (×12), so declared_unit is always exact for the
// returned numbers.
//
// Production extension: components and items may name another model part with p:path
// (Bambu Studio and PrusaSlicer write such files); those parts are read too.
//
// Limits against hostile files: a part is read up to 1 GiB uncompressed, components nest at
// most 64 deep, and instancing may not expand the build beyond 2^28 vertices or triangles.
#include <zip.h>

#include <tinyxml2.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"

namespace coverit {
namespace {

constexpr std::string_view kModelRelationship = "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel";
constexpr std::string_view kCoreNamespace = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02";
constexpr std::string_view kProductionNamespace = "http://schemas.microsoft.com/3dmanufacturing/production/2015/06";
constexpr const char* kDefaultModelPart = "3D/3dmodel.model";
constexpr std::size_t kMaxPartBytes = std::size_t{1} << 30;
constexpr std::uint64_t kMaxExpanded = std::uint64_t{1} << 28;
constexpr int kMaxNesting = 64;

struct ZipCloser {
  void operator()(zip_t* z) const { zip_discard(z); }
};
struct ZipFileCloser {
  void operator()(zip_file_t* f) const { zip_fclose(f); }
};

/// The zip package, read from memory.
class Package {
public:
  Package(std::string_view bytes, const std::string& name) : name_(name) {
    if (bytes.empty()) throw UserError(name, 0, "empty file: not a 3MF package (a 3MF file is a zip archive)");
    zip_error_t err;
    zip_error_init(&err);
    zip_source_t* src = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &err);
    zip_t* z = src ? zip_open_from_source(src, ZIP_RDONLY, &err) : nullptr;
    if (!z) {
      const std::string why = zip_error_strerror(&err);
      if (src) zip_source_free(src);
      zip_error_fini(&err);
      throw UserError(name, 0, "not a zip archive (a 3MF file is a zip package): " + why);
    }
    zip_error_fini(&err);
    zip_.reset(z);
  }

  /// Whether the package has a part (a zip entry; part names are case-insensitive).
  bool has(const std::string& part) const { return zip_name_locate(zip_.get(), part.c_str(), ZIP_FL_NOCASE) >= 0; }

  /// The bytes of a part, nullopt if absent.
  std::optional<std::string> read(const std::string& part) const {
    const zip_int64_t index = zip_name_locate(zip_.get(), part.c_str(), ZIP_FL_NOCASE);
    if (index < 0) return std::nullopt;
    std::unique_ptr<zip_file_t, ZipFileCloser> f(zip_fopen_index(zip_.get(), static_cast<zip_uint64_t>(index), 0));
    if (!f) throw UserError(name_, 0, "cannot open zip entry '" + part + "': " + zip_strerror(zip_.get()));
    std::string data;
    std::array<char, 1 << 16> buf{};
    for (;;) {
      const zip_int64_t n = zip_fread(f.get(), buf.data(), buf.size());
      if (n < 0) throw UserError(name_, 0, "corrupt zip entry '" + part + "': " + zip_file_strerror(f.get()));
      if (n == 0) break;
      if (data.size() + static_cast<std::size_t>(n) > kMaxPartBytes)
        throw UserError(name_, 0, "zip entry '" + part + "' is larger than 1 GiB uncompressed");
      data.append(buf.data(), static_cast<std::size_t>(n));
    }
    return data;
  }

private:
  std::unique_ptr<zip_t, ZipCloser> zip_;
  const std::string& name_;
};

/// Part names in relationships and p:path are absolute ("/3D/x.model"); zip entries are not.
std::string entry_name(std::string_view part) {
  while (!part.empty() && part.front() == '/') part.remove_prefix(1);
  return std::string(part);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\n' || s.front() == '\r'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\n' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::string clip(std::string_view s) { return std::string(s.substr(0, 40)); }

/// Affine map of row vectors: p' = p * L + t, L = m[0..8] (row-major), t = m[9..11].
struct Transform {
  std::array<double, 12> m{1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};

  Vec3 apply(Vec3 p) const {
    return {p.x * m[0] + p.y * m[3] + p.z * m[6] + m[9], p.x * m[1] + p.y * m[4] + p.z * m[7] + m[10],
            p.x * m[2] + p.y * m[5] + p.z * m[8] + m[11]};
  }
  /// This transform, then `after`.
  Transform then(const Transform& after) const {
    Transform r;
    for (int row = 0; row < 4; ++row)
      for (int col = 0; col < 3; ++col) {
        double s = row == 3 ? after.m[9 + col] : 0.0;
        for (int k = 0; k < 3; ++k) s += m[row * 3 + k] * after.m[k * 3 + col];
        r.m[row * 3 + col] = s;
      }
    return r;
  }
  bool is_identity() const { return m == Transform{}.m; }
  double determinant() const {
    return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
  }
};

/// A parsed model part.
struct Part {
  std::string name;  ///< zip entry
  tinyxml2::XMLDocument doc;
  std::string core;        ///< prefix of core elements: "" or e.g. "m:"
  std::string production;  ///< prefix of production attributes, e.g. "p:"; empty if none
  std::map<std::uint64_t, std::size_t> objects;  ///< object id → index into Reader::objects_
};

struct Object {
  std::size_t part = 0;
  const tinyxml2::XMLElement* element = nullptr;
  std::uint64_t id = 0;
  enum class State { Unseen, Visiting, Done } state = State::Unseen;
  Mesh mesh;  ///< its own mesh, object coordinates
  struct Component {
    std::size_t object = 0;
    Transform transform;
  };
  std::vector<Component> components;
  // Of the whole expansion (own mesh or components), saturating at kMaxExpanded + 1.
  std::uint64_t vertices = 0;
  std::uint64_t triangles = 0;
  int height = 1;  ///< nesting levels below and including this object
};

std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) {
  return a + b > kMaxExpanded ? kMaxExpanded + 1 : a + b;
}

class Reader {
public:
  Reader(std::string_view bytes, const std::string& name) : package_(bytes, name), name_(name) {}

  MeshReadResult run() {
    MeshReadResult out;
    const Part& root = load_part(find_model_part(), nullptr, nullptr);
    const tinyxml2::XMLElement* model = root.doc.RootElement();

    const char* unit_attr = model->Attribute("unit");
    const std::string_view unit = unit_attr ? trim(unit_attr) : "millimeter";
    double unit_scale = 1.0;
    if (unit == "micron") {
      out.declared_unit = LengthUnit::Millimetre;
      unit_scale = 0.001;
    } else if (unit == "millimeter") {
      out.declared_unit = LengthUnit::Millimetre;
    } else if (unit == "centimeter") {
      out.declared_unit = LengthUnit::Centimetre;
    } else if (unit == "meter") {
      out.declared_unit = LengthUnit::Metre;
    } else if (unit == "inch") {
      out.declared_unit = LengthUnit::Inch;
    } else if (unit == "foot") {
      out.declared_unit = LengthUnit::Inch;
      unit_scale = 12.0;
    } else {
      fail(root, model->GetLineNum(), "unknown unit '" + clip(unit) + "'");
    }

    // The build: resolve and count everything first, so that cycles, nesting and the
    // expanded size are refused before the output is allocated.
    struct Item {
      std::size_t object;
      Transform transform;
    };
    std::vector<Item> items;
    std::uint64_t vertices = 0;
    std::uint64_t triangles = 0;
    std::size_t skipped = 0;
    const tinyxml2::XMLElement* build = child(model, root, "build");
    for (const tinyxml2::XMLElement* e = build ? build->FirstChildElement() : nullptr; e; e = e->NextSiblingElement()) {
      if (!is(e, root, "item")) continue;
      const std::size_t object = resolve(root, e, "build item");
      const char* type = objects_[object].element->Attribute("type");
      // Supports generated by a slicer and "other" objects are not part of the model.
      if (type && (std::string_view(type) == "support" || std::string_view(type) == "other")) {
        ++skipped;
        continue;
      }
      count(object, 0);
      vertices = saturating_add(vertices, objects_[object].vertices);
      triangles = saturating_add(triangles, objects_[object].triangles);
      items.push_back({object, parse_transform(root, e)});
    }
    if (skipped > 0)
      out.warnings.push_back(std::to_string(skipped) + " build items of type support or other ignored");
    if (vertices > kMaxExpanded || triangles > kMaxExpanded)
      throw UserError(name_, 0, "the build expands to more than " + std::to_string(kMaxExpanded) +
                                    " vertices or triangles (components instanced too often)");

    out.mesh.vertices.reserve(vertices);
    out.mesh.faces.reserve(triangles);
    for (const Item& item : items) emit(item.object, item.transform, out.mesh);
    if (out.mesh.faces.empty())
      throw UserError(name_, 0, items.empty() ? "no triangles: the build has no items" : "no triangles in the build");
    if (unit_scale != 1.0) scale(out.mesh, unit_scale);
    return out;
  }

private:
  [[noreturn]] void fail(const Part& part, int line, const std::string& what) const {
    throw UserError(name_, 0, part.name + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what);
  }

  /// The model part named by _rels/.rels, else the usual name.
  std::string find_model_part() {
    const auto rels = package_.read("_rels/.rels");
    if (!rels) return kDefaultModelPart;
    tinyxml2::XMLDocument doc;
    if (doc.Parse(rels->data(), rels->size()) != tinyxml2::XML_SUCCESS)
      throw UserError(name_, 0, "_rels/.rels:" + std::to_string(doc.ErrorLineNum()) + ": XML parse error: " +
                                    doc.ErrorStr());
    const tinyxml2::XMLElement* root = doc.RootElement();
    for (const tinyxml2::XMLElement* r = root ? root->FirstChildElement() : nullptr; r; r = r->NextSiblingElement()) {
      const char* type = r->Attribute("Type");
      const char* target = r->Attribute("Target");
      if (type && target && trim(type) == kModelRelationship) {
        const std::string part = entry_name(trim(target));
        // A stale relationship with the usual part present: read that one.
        if (!package_.has(part) && package_.has(kDefaultModelPart)) return kDefaultModelPart;
        return part;
      }
    }
    return kDefaultModelPart;
  }

  /// Finds or reads and indexes a model part; `from` in `from_part` refers to it (errors).
  Part& load_part(const std::string& part_name, const Part* from_part, const tinyxml2::XMLElement* from) {
    for (const auto& p : parts_)
      if (p->name == part_name) return *p;
    const auto bytes = package_.read(part_name);
    if (!bytes) {
      const std::string what = "missing model part '" + part_name + "' in the 3MF package";
      if (from_part && from) fail(*from_part, from->GetLineNum(), what);
      throw UserError(name_, 0, what);
    }
    parts_.push_back(std::make_unique<Part>());
    Part& part = *parts_.back();
    part.name = part_name;
    if (part.doc.Parse(bytes->data(), bytes->size()) != tinyxml2::XML_SUCCESS)
      fail(part, part.doc.ErrorLineNum(), std::string("XML parse error: ") + part.doc.ErrorStr());
    const tinyxml2::XMLElement* model = part.doc.RootElement();
    if (!model) fail(part, 0, "XML parse error: no root element");
    // Namespaces by prefix: the root is <model> or <PREFIX:model>; the production
    // extension's prefix is whatever the root binds to its namespace.
    const std::string_view root_name = model->Name();
    const std::size_t colon = root_name.find(':');
    if (root_name.substr(colon == std::string_view::npos ? 0 : colon + 1) != "model")
      fail(part, model->GetLineNum(), "root element is <" + clip(root_name) + ">, expected <model>");
    part.core = colon == std::string_view::npos ? "" : std::string(root_name.substr(0, colon + 1));
    for (const tinyxml2::XMLAttribute* a = model->FirstAttribute(); a; a = a->Next()) {
      const std::string_view an = a->Name();
      if (an.starts_with("xmlns:") && trim(a->Value()) == kProductionNamespace)
        part.production = std::string(an.substr(6)) + ":";
      if (an == "xmlns" && !part.core.empty() && trim(a->Value()) == kCoreNamespace) part.core.clear();
    }

    const std::size_t part_index = parts_.size() - 1;
    const tinyxml2::XMLElement* resources = child(model, part, "resources");
    for (const tinyxml2::XMLElement* e = resources ? resources->FirstChildElement() : nullptr; e;
         e = e->NextSiblingElement()) {
      if (!is(e, part, "object")) continue;
      const std::uint64_t id = parse_id(part, e, "id");
      if (!part.objects.emplace(id, objects_.size()).second)
        fail(part, e->GetLineNum(), "duplicate object id " + std::to_string(id));
      Object& o = objects_.emplace_back();
      o.part = part_index;
      o.element = e;
      o.id = id;
    }
    return part;
  }

  static bool is(const tinyxml2::XMLElement* e, const Part& part, std::string_view local) {
    const std::string_view n = e->Name();
    return n.size() == part.core.size() + local.size() && n.starts_with(part.core) && n.ends_with(local);
  }
  static const tinyxml2::XMLElement* child(const tinyxml2::XMLElement* e, const Part& part, std::string_view local) {
    for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement())
      if (is(c, part, local)) return c;
    return nullptr;
  }

  std::uint64_t parse_id(const Part& part, const tinyxml2::XMLElement* e, const char* attr) const {
    const char* v = e->Attribute(attr);
    if (!v) fail(part, e->GetLineNum(), std::string("<") + e->Name() + "> without '" + attr + "'");
    const std::string_view t = trim(v);
    std::uint64_t id = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), id);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
      fail(part, e->GetLineNum(), std::string("bad ") + attr + " '" + clip(t) + "'");
    return id;
  }

  double parse_number(const Part& part, const tinyxml2::XMLElement* e, std::string_view text, const char* what) const {
    const std::string_view t = trim(text);
    const char* b = t.data();
    const char* end = t.data() + t.size();
    if (b != end && *b == '+') ++b;
    double v = 0;
    const auto r = std::from_chars(b, end, v);
    if (b == end || r.ec == std::errc::invalid_argument || r.ptr != end)
      fail(part, e->GetLineNum(), std::string(what) + " '" + clip(t) + "' is not a number");
    if (r.ec != std::errc() || !std::isfinite(v))
      fail(part, e->GetLineNum(), std::string(what) + " '" + clip(t) + "' is not a finite number (NaN or infinite)");
    return v;
  }

  Transform parse_transform(const Part& part, const tinyxml2::XMLElement* e) const {
    Transform t;
    const char* attr = e->Attribute("transform");
    if (!attr) return t;
    std::string_view rest = attr;
    int n = 0;
    for (;;) {
      rest = trim(rest);
      if (rest.empty()) break;
      std::size_t len = 0;
      while (len < rest.size() && rest[len] != ' ' && rest[len] != '\t' && rest[len] != '\n' && rest[len] != '\r') ++len;
      if (n == 12) fail(part, e->GetLineNum(), "transform has more than 12 numbers");
      t.m[static_cast<std::size_t>(n++)] = parse_number(part, e, rest.substr(0, len), "transform value");
      rest.remove_prefix(len);
    }
    if (n != 12) fail(part, e->GetLineNum(), "transform has " + std::to_string(n) + " numbers, expected 12");
    return t;
  }

  /// The object an item or component refers to (objectid, and p:path for another part).
  std::size_t resolve(const Part& from, const tinyxml2::XMLElement* e, const char* what) {
    const std::uint64_t id = parse_id(from, e, "objectid");
    const Part* part = &from;
    if (!from.production.empty()) {
      if (const char* path = e->Attribute((from.production + "path").c_str())) part = &load_part(entry_name(trim(path)), &from, e);
    }
    const auto it = part->objects.find(id);
    if (it == part->objects.end())
      fail(from, e->GetLineNum(), std::string(what) + " refers to unknown objectid " + std::to_string(id) +
                                      (part != &from ? " in " + part->name : std::string()));
    return it->second;
  }

  /// Parses object `index` and everything below it; counts its expansion.
  void count(std::size_t index, int depth) {
    Object& o = objects_[index];  // a deque: stays valid while parts are loaded
    if (o.state == Object::State::Done) return;
    const Part& part = *parts_[o.part];
    if (o.state == Object::State::Visiting)
      fail(part, o.element->GetLineNum(), "component cycle: object " + std::to_string(o.id) + " contains itself");
    if (depth >= kMaxNesting)
      fail(part, o.element->GetLineNum(), "components nested more than " + std::to_string(kMaxNesting) + " deep");
    o.state = Object::State::Visiting;
    if (const tinyxml2::XMLElement* mesh = child(o.element, part, "mesh")) {
      parse_mesh(part, mesh, o.mesh);
      o.vertices = o.mesh.vertices.size();
      o.triangles = o.mesh.faces.size();
    } else if (const tinyxml2::XMLElement* components = child(o.element, part, "components")) {
      for (const tinyxml2::XMLElement* c = components->FirstChildElement(); c; c = c->NextSiblingElement()) {
        if (!is(c, part, "component")) continue;
        const std::size_t sub = resolve(part, c, "component");
        const Transform t = parse_transform(part, c);
        count(sub, depth + 1);
        const Object& s = objects_[sub];
        o.vertices = saturating_add(o.vertices, s.vertices);
        o.triangles = saturating_add(o.triangles, s.triangles);
        o.height = std::max(o.height, s.height + 1);
        o.components.push_back({sub, t});
      }
    }
    if (o.height > kMaxNesting)
      fail(part, o.element->GetLineNum(), "components nested more than " + std::to_string(kMaxNesting) + " deep");
    o.state = Object::State::Done;
  }

  void parse_mesh(const Part& part, const tinyxml2::XMLElement* mesh, Mesh& m) const {
    if (const tinyxml2::XMLElement* vs = child(mesh, part, "vertices")) {
      for (const tinyxml2::XMLElement* v = vs->FirstChildElement(); v; v = v->NextSiblingElement()) {
        if (!is(v, part, "vertex")) continue;
        Vec3 p;
        for (int k = 0; k < 3; ++k) {
          const char* name = k == 0 ? "x" : k == 1 ? "y" : "z";
          const char* a = v->Attribute(name);
          if (!a) fail(part, v->GetLineNum(), std::string("vertex without coordinate ") + name);
          p[k] = parse_number(part, v, a, (std::string("vertex coordinate ") + name).c_str());
        }
        m.vertices.push_back(p);
      }
    }
    if (m.vertices.size() > std::numeric_limits<VertexIndex>::max())
      fail(part, mesh->GetLineNum(), "too many vertices in one object");
    if (const tinyxml2::XMLElement* ts = child(mesh, part, "triangles")) {
      for (const tinyxml2::XMLElement* t = ts->FirstChildElement(); t; t = t->NextSiblingElement()) {
        if (!is(t, part, "triangle")) continue;
        Triangle tri{};
        for (int k = 0; k < 3; ++k) {
          const char* name = k == 0 ? "v1" : k == 1 ? "v2" : "v3";
          const char* a = t->Attribute(name);
          if (!a) fail(part, t->GetLineNum(), std::string("triangle without ") + name);
          const std::string_view s = trim(a);
          std::uint64_t i = 0;
          const auto r = std::from_chars(s.data(), s.data() + s.size(), i);
          if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
            fail(part, t->GetLineNum(), std::string("triangle index ") + name + " '" + clip(s) + "' is not an index");
          if (i >= m.vertices.size())
            fail(part, t->GetLineNum(), std::string("triangle index ") + name + " = " + std::to_string(i) +
                                            " out of range (" + std::to_string(m.vertices.size()) + " vertices)");
          tri[static_cast<std::size_t>(k)] = static_cast<VertexIndex>(i);
        }
        m.faces.push_back(tri);
      }
    }
  }

  /// Appends object `index` placed by `t` (nesting bounded by count()).
  void emit(std::size_t index, const Transform& t, Mesh& out) const {
    const Object& o = objects_[index];
    if (!o.mesh.vertices.empty() || !o.mesh.faces.empty()) {
      const auto base = static_cast<VertexIndex>(out.vertices.size());
      // Untransformed numbers are copied, bit for bit (x*1 + 0 would turn -0 into +0).
      if (t.is_identity()) {
        out.vertices.insert(out.vertices.end(), o.mesh.vertices.begin(), o.mesh.vertices.end());
      } else {
        for (const Vec3& v : o.mesh.vertices) out.vertices.push_back(t.apply(v));
      }
      // A mirroring transform turns the faces inside out: keep them outward.
      const bool mirrored = t.determinant() < 0;
      for (const Triangle& f : o.mesh.faces) {
        if (mirrored) {
          out.faces.push_back({base + f[0], base + f[2], base + f[1]});
        } else {
          out.faces.push_back({base + f[0], base + f[1], base + f[2]});
        }
      }
    }
    for (const Object::Component& c : o.components) emit(c.object, c.transform.then(t), out);
  }

  Package package_;
  const std::string& name_;
  std::vector<std::unique_ptr<Part>> parts_;  ///< parts_[0] is the root model part
  std::deque<Object> objects_;
};

void append_number(std::string& out, double v) {
  // Shortest text that reads back as the same double, independent of the locale.
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

std::string model_xml(const Mesh& m) {
  std::string s;
  s.reserve(200 + m.num_vertices() * 60 + m.num_faces() * 50);
  s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<model unit=\"millimeter\" xml:lang=\"en-US\" xmlns=\"";
  s += kCoreNamespace;
  s += "\">\n <metadata name=\"Application\">Cover-it</metadata>\n <resources>\n";
  s += "  <object id=\"1\" type=\"model\">\n   <mesh>\n    <vertices>\n";
  for (const Vec3& v : m.vertices) {
    s += "     <vertex x=\"";
    append_number(s, v.x);
    s += "\" y=\"";
    append_number(s, v.y);
    s += "\" z=\"";
    append_number(s, v.z);
    s += "\"/>\n";
  }
  s += "    </vertices>\n    <triangles>\n";
  for (const Triangle& t : m.faces) {
    s += "     <triangle v1=\"" + std::to_string(t[0]) + "\" v2=\"" + std::to_string(t[1]) + "\" v3=\"" +
         std::to_string(t[2]) + "\"/>\n";
  }
  s += "    </triangles>\n   </mesh>\n  </object>\n </resources>\n";
  s += " <build>\n  <item objectid=\"1\"/>\n </build>\n</model>\n";
  return s;
}

}  // namespace

MeshReadResult read_3mf(std::string_view bytes, const std::string& name) {
  Reader reader(bytes, name);
  return reader.run();
}

std::string write_3mf(const Mesh& m) {
  const std::string content_types =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">\n"
      " <Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>\n"
      " <Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/>\n"
      "</Types>\n";
  const std::string rels = std::string(
                               "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                               "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\n"
                               " <Relationship Target=\"/3D/3dmodel.model\" Id=\"rel0\" Type=\"") +
                           std::string(kModelRelationship) + "\"/>\n</Relationships>\n";
  const std::string model = model_xml(m);

  // An in-memory zip: a buffer source that the archive writes into on zip_close. The
  // extra reference (zip_source_keep) keeps it alive after the archive is gone.
  zip_error_t err;
  zip_error_init(&err);
  zip_source_t* out = zip_source_buffer_create(nullptr, 0, 0, &err);
  zip_t* z = out ? zip_open_from_source(out, ZIP_TRUNCATE, &err) : nullptr;
  if (!z) {
    const std::string why = zip_error_strerror(&err);
    if (out) zip_source_free(out);
    zip_error_fini(&err);
    throw InternalError("write_3mf: cannot create an in-memory zip: " + why);
  }
  zip_error_fini(&err);
  zip_source_keep(out);
  auto fail = [&](const std::string& what) {
    const std::string why = zip_strerror(z);
    zip_discard(z);
    zip_source_free(out);
    throw InternalError("write_3mf: " + what + ": " + why);
  };
  const std::pair<const char*, const std::string*> entries[] = {
      {"[Content_Types].xml", &content_types}, {"_rels/.rels", &rels}, {"3D/3dmodel.model", &model}};
  for (const auto& [entry, data] : entries) {
    zip_source_t* s = zip_source_buffer(z, data->data(), data->size(), 0);
    if (!s) fail(std::string("cannot add ") + entry);
    const zip_int64_t index = zip_file_add(z, entry, s, ZIP_FL_ENC_UTF_8 | ZIP_FL_OVERWRITE);
    if (index < 0) {
      zip_source_free(s);
      fail(std::string("cannot add ") + entry);
    }
    const auto i = static_cast<zip_uint64_t>(index);
    // Deflate level 6 (zlib's usual): libzip's default, 9, is several times slower on
    // mesh XML for a few percent. A fixed time stamp: the same mesh gives the same bytes.
    if (zip_set_file_compression(z, i, ZIP_CM_DEFLATE, 6) < 0 || zip_file_set_mtime(z, i, 1577836800, 0) < 0)
      fail(std::string("cannot set up ") + entry);
  }
  if (zip_close(z) < 0) fail("cannot finish the zip");

  // Read back what the archive wrote into the buffer source.
  std::string bytes;
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_source_stat(out, &st) == 0 && (st.valid & ZIP_STAT_SIZE)) bytes.reserve(st.size);
  if (zip_source_open(out) < 0) {
    zip_source_free(out);
    throw InternalError("write_3mf: cannot read the in-memory zip back");
  }
  std::array<char, 1 << 16> buf{};
  for (;;) {
    const zip_int64_t n = zip_source_read(out, buf.data(), buf.size());
    if (n < 0) {
      zip_source_close(out);
      zip_source_free(out);
      throw InternalError("write_3mf: cannot read the in-memory zip back");
    }
    if (n == 0) break;
    bytes.append(buf.data(), static_cast<std::size_t>(n));
  }
  zip_source_close(out);
  zip_source_free(out);
  return bytes;
}

}  // namespace coverit
