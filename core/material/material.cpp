#include "core/material/material.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <set>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"

namespace coverit {

std::optional<Grain> parse_grain(std::string_view s) {
  if (s == "none") return Grain::None;
  if (s == "lengthwise") return Grain::Lengthwise;
  if (s == "nap") return Grain::Nap;
  return std::nullopt;
}

std::string to_string(Grain g) {
  switch (g) {
    case Grain::None: return "none";
    case Grain::Lengthwise: return "lengthwise";
    case Grain::Nap: return "nap";
  }
  return "none";
}

std::optional<std::vector<double>> parse_rotations(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  if (s == "any") return std::vector<double>{};
  std::vector<double> out;
  while (true) {
    const std::size_t comma = s.find(',');
    std::string_view item = s.substr(0, comma);
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.front()))) item.remove_prefix(1);
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.back()))) item.remove_suffix(1);
    double v = 0;
    const auto r = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || r.ec != std::errc() || r.ptr != item.data() + item.size() || !(v >= 0 && v < 360))
      return std::nullopt;
    if (std::find(out.begin(), out.end(), v) != out.end()) return std::nullopt;  // repeated
    out.push_back(v);
    if (comma == std::string_view::npos) break;
    s.remove_prefix(comma + 1);
  }
  return out;
}

std::string rotations_to_string(const std::vector<double>& r) {
  if (r.empty()) return "any";
  std::string out;
  for (double v : r) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    out += (out.empty() ? "" : ",") + std::string(buf, res.ptr);
  }
  return out;
}

namespace {

std::string trimmed(const char* s) {
  std::string_view v = s ? s : "";
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.front()))) v.remove_prefix(1);
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.back()))) v.remove_suffix(1);
  return std::string(v);
}

double parse_number(const tinyxml2::XMLElement* e, const std::string& file, double lo, double hi) {
  const std::string t = trimmed(e->GetText());
  double v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(v))
    throw UserError(file, e->GetLineNum(), std::string("<") + e->Name() + ">: '" + t + "' is not a number");
  if (v < lo || v > hi)
    throw UserError(file, e->GetLineNum(),
                    std::string("<") + e->Name() + ">: " + t + " is out of range [" + std::to_string(lo) + ", " +
                        std::to_string(hi) + "]");
  return v;
}

double attr_number(const tinyxml2::XMLElement* e, const tinyxml2::XMLAttribute* a, const std::string& file, double lo, double hi) {
  const std::string t = trimmed(a->Value());
  double v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(v))
    throw UserError(file, e->GetLineNum(), std::string("<cut>: attribute '") + a->Name() + "': '" + t + "' is not a number");
  if (v < lo || v > hi)
    throw UserError(file, e->GetLineNum(),
                    std::string("<cut>: attribute '") + a->Name() + "': " + t + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

CutSettings parse_cut(const tinyxml2::XMLElement* e, const std::string& file) {
  const std::size_t line = e->GetLineNum();
  if (e->FirstChildElement() || (e->GetText() && !trimmed(e->GetText()).empty())) throw UserError(file, line, "<cut> takes attributes only");
  CutSettings c;
  bool family = false;
  for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
    const std::string_view n = a->Name();
    const std::string v = trimmed(a->Value());
    if (n == "family") {
      if (v != "any" && v != "hpgl" && v != "gpgl" && v != "grbl") throw UserError(file, line, "<cut>: family '" + v + "' is not any, hpgl, gpgl or grbl");
      c.family = v;
      family = true;
    } else if (n == "speed") {
      c.speed = attr_number(e, a, file, 0, 1e6);
    } else if (n == "force") {
      c.force = attr_number(e, a, file, 0, 1e6);
    } else if (n == "passes") {
      const double p = attr_number(e, a, file, 1, 20);
      if (p != std::floor(p)) throw UserError(file, line, "<cut>: passes must be a whole number");
      c.passes = static_cast<int>(p);
    } else if (n == "overcut-mm") {
      c.overcut_mm = attr_number(e, a, file, 0, 20);
    } else if (n == "marking-tool") {
      if (v.empty()) throw UserError(file, line, "<cut>: marking-tool is empty");
      c.marking_tool = v;
    } else if (n == "from-back") {
      if (v != "true" && v != "false") throw UserError(file, line, "<cut>: from-back '" + v + "' is not true or false");
      c.from_back = v == "true";
    } else {
      throw UserError(file, line, "<cut>: unknown attribute '" + std::string(n) + "'");
    }
  }
  if (!family) throw UserError(file, line, "<cut>: attribute 'family' is missing");
  return c;
}

}  // namespace

Material parse_material_xml(std::string_view xml, const std::string& file) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS)
    throw UserError(file, static_cast<std::size_t>(std::max(0, doc.ErrorLineNum())),
                    std::string("malformed XML: ") + (doc.ErrorStr() ? doc.ErrorStr() : "?"));
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string_view(root->Name()) != "material")
    throw UserError(file, root ? root->GetLineNum() : 0, "the root element must be <material>");
  Material m;
  m.file = file;
  for (const tinyxml2::XMLAttribute* a = root->FirstAttribute(); a; a = a->Next()) {
    if (std::string_view(a->Name()) == "name") m.name = trimmed(a->Value());
    else throw UserError(file, root->GetLineNum(), std::string("<material>: unknown attribute '") + a->Name() + "'");
  }
  if (m.name.empty()) throw UserError(file, root->GetLineNum(), "<material>: attribute 'name' is missing or empty");
  std::set<std::string> seen;
  for (const tinyxml2::XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string n = e->Name();
    const std::size_t line = e->GetLineNum();
    if (n == "cut") {
      m.cut.push_back(parse_cut(e, file));
      for (std::size_t k = 0; k + 1 < m.cut.size(); ++k)
        if (m.cut[k].family == m.cut.back().family) throw UserError(file, line, "<cut family=\"" + m.cut.back().family + "\"> given twice");
      continue;
    }
    if (!seen.insert(n).second) throw UserError(file, line, "<" + n + "> given twice");
    if (e->FirstChildElement()) throw UserError(file, line, "<" + n + "> must hold text only");
    if (n == "description") {
      m.description = trimmed(e->GetText());
    } else if (n == "developability_tolerance") {
      m.dev_tolerance = parse_number(e, file, 1e-6, 1.0);
    } else if (n == "stretch_limit") {
      m.stretch_limit = parse_number(e, file, 1.0, 2.0);
    } else if (n == "max_linf_stretch") {
      m.max_linf_stretch = parse_number(e, file, 1.0, 3.0);
    } else if (n == "seam_allowance_mm") {
      m.seam_allowance_mm = parse_number(e, file, 0.0, 50.0);
    } else if (n == "grain_rotations_deg") {
      const std::string t = trimmed(e->GetText());
      const auto r = parse_rotations(t);
      if (!r) throw UserError(file, line, "<grain_rotations_deg>: '" + t + "' is not 'any' or a list like 0,180 (each in [0, 360), no repeats)");
      m.grain_rotations_deg = *r;
    } else if (n == "thickness_mm") {
      m.thickness_mm = parse_number(e, file, 0.0, 50.0);
    } else if (n == "grain") {
      const std::string t = trimmed(e->GetText());
      const auto g = parse_grain(t);
      if (!g) throw UserError(file, line, "<grain>: '" + t + "' is not none, lengthwise or nap");
      m.grain = *g;
    } else if (n == "one_sided") {
      const std::string t = trimmed(e->GetText());
      if (t == "true") m.one_sided = true;
      else if (t == "false") m.one_sided = false;
      else throw UserError(file, line, "<one_sided>: '" + t + "' is not true or false");
    } else {
      throw UserError(file, line, "unknown element <" + n + "> in <material>");
    }
  }
  for (const char* req : {"developability_tolerance", "stretch_limit", "max_linf_stretch", "thickness_mm", "grain",
                          "one_sided", "seam_allowance_mm", "grain_rotations_deg"})
    if (!seen.count(req)) throw UserError(file, root->GetLineNum(), std::string("<material>: <") + req + "> is missing");
  if (m.max_linf_stretch < m.stretch_limit)
    throw UserError(file, root->GetLineNum(), "<max_linf_stretch> must be >= <stretch_limit> (L∞ stretch is never below L2)");
  return m;
}

Material load_material(const std::filesystem::path& file) {
  return parse_material_xml(read_file_bytes(file), file.string());
}

std::vector<std::filesystem::path> material_dirs() {
  std::vector<std::filesystem::path> d;
  if (const char* env = std::getenv("COVERIT_MATERIALS_DIR"); env && *env) d.emplace_back(env);
#ifdef COVERIT_SOURCE_MATERIALS_DIR
  d.emplace_back(COVERIT_SOURCE_MATERIALS_DIR);
#endif
  return d;
}

std::vector<std::string> material_names() {
  std::set<std::string> names;
  for (const auto& dir : material_dirs()) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (e.path().extension() == ".xml") names.insert(e.path().stem().string());
  }
  return {names.begin(), names.end()};
}

Material find_material(const std::string& name_or_path) {
  if (name_or_path.ends_with(".xml")) return load_material(name_or_path);
  for (const auto& dir : material_dirs()) {
    const auto p = dir / (name_or_path + ".xml");
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) return load_material(p);
  }
  std::string known;
  for (const std::string& n : material_names()) known += (known.empty() ? "" : ", ") + n;
  throw UserError("--material", 0, "unknown material '" + name_or_path + "' (known: " + known + ")");
}

Material apply_overrides(Material m, const MaterialOverrides& o, const std::string& source) {
  auto check = [&](double v, double lo, double hi, const char* field) {
    if (!(v >= lo && v <= hi) || !std::isfinite(v))
      throw UserError(source, 0, std::string(field) + ": " + std::to_string(v) + " is out of range [" +
                                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
  };
  if (o.dev_tolerance) check(*o.dev_tolerance, 1e-6, 1.0, "dev_tolerance"), m.dev_tolerance = *o.dev_tolerance;
  if (o.stretch_limit) check(*o.stretch_limit, 1.0, 2.0, "stretch_limit"), m.stretch_limit = *o.stretch_limit;
  if (o.thickness_mm) check(*o.thickness_mm, 0.0, 50.0, "thickness_mm"), m.thickness_mm = *o.thickness_mm;
  if (o.max_linf_stretch) check(*o.max_linf_stretch, 1.0, 3.0, "max_linf_stretch"), m.max_linf_stretch = *o.max_linf_stretch;
  if (o.seam_allowance_mm) check(*o.seam_allowance_mm, 0.0, 50.0, "seam_allowance_mm"), m.seam_allowance_mm = *o.seam_allowance_mm;
  if (o.grain) m.grain = *o.grain;
  if (o.one_sided) m.one_sided = *o.one_sided;
  return m;
}

}  // namespace coverit
