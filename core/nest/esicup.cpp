// ESICUP JSON reader, layout JSON and SVG writers.
#include "core/nest/esicup.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/common/error.hpp"

namespace coverit::nest {
namespace {

using nlohmann::json;

[[noreturn]] void bad(const std::string& file, const std::string& field, const std::string& what) {
  throw UserError(file, 0, field + ": " + what);
}

double number(const json& j, const std::string& file, const std::string& field) {
  if (!j.is_number()) bad(file, field, "expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) bad(file, field, "not a finite number");
  return v;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

}  // namespace

Problem read_esicup(std::string_view text, const std::string& file) {
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    throw UserError(file, 0, std::string("not valid JSON (byte ") + std::to_string(e.byte) + ")");
  } catch (const json::exception& e) {  // out_of_range: a number no double holds (1e400)
    throw UserError(file, 0, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) bad(file, "(top level)", "expected an object");
  Problem p;
  if (j.contains("name")) {
    if (!j["name"].is_string()) bad(file, "name", "expected a string");
    p.name = j["name"].get<std::string>();
  }
  if (!j.contains("strip_height")) bad(file, "strip_height", "missing");
  p.container.width_mm = number(j["strip_height"], file, "strip_height");
  if (!(p.container.width_mm > 0)) bad(file, "strip_height", "must be > 0");
  if (!j.contains("items")) bad(file, "items", "missing");
  const json& items = j["items"];
  if (!items.is_array() || items.empty()) bad(file, "items", "expected a non-empty array");
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string f = "items[" + std::to_string(i) + "]";
    const json& it = items[i];
    if (!it.is_object()) bad(file, f, "expected an object");
    Item item;
    if (it.contains("id")) {
      const json& id = it["id"];
      if (id.is_number_integer()) item.id = std::to_string(id.get<long long>());
      else if (id.is_string()) item.id = id.get<std::string>();
      else bad(file, f + ".id", "expected an integer or a string");
    } else {
      item.id = std::to_string(i);
    }
    if (it.contains("demand")) {
      const json& d = it["demand"];
      if (!d.is_number_integer() || d.get<long long>() < 0) bad(file, f + ".demand", "expected an integer >= 0");
      item.demand = static_cast<std::size_t>(d.get<long long>());
    }
    if (it.contains("allowed_orientations") && !it["allowed_orientations"].is_null()) {
      const json& ao = it["allowed_orientations"];
      if (!ao.is_array() || ao.empty()) bad(file, f + ".allowed_orientations", "expected a non-empty array of degrees");
      std::vector<double> a;
      for (std::size_t k = 0; k < ao.size(); ++k)
        a.push_back(number(ao[k], file, f + ".allowed_orientations[" + std::to_string(k) + "]"));
      item.rotations = Rotations::list(a);
    } else {
      item.rotations = Rotations::continuous();
    }
    if (!it.contains("shape") || !it["shape"].is_object()) bad(file, f + ".shape", "missing or not an object");
    const json& sh = it["shape"];
    if (sh.contains("type") && (!sh["type"].is_string() || sh["type"].get<std::string>() != "simple_polygon"))
      bad(file, f + ".shape.type", "only \"simple_polygon\" is supported");
    if (!sh.contains("data") || !sh["data"].is_array()) bad(file, f + ".shape.data", "missing or not an array");
    const json& data = sh["data"];
    for (std::size_t k = 0; k < data.size(); ++k) {
      const std::string fk = f + ".shape.data[" + std::to_string(k) + "]";
      if (!data[k].is_array() || data[k].size() != 2) bad(file, fk, "expected [x, y]");
      item.shape.push_back({number(data[k][0], file, fk + "[0]"), number(data[k][1], file, fk + "[1]")});
    }
    try {
      (void)clean_polygon(item.shape, "shape");
    } catch (const UserError& e) {
      bad(file, f + ".shape.data", e.what());
    }
    p.items.push_back(std::move(item));
  }
  return p;
}

std::string layout_json(const Problem& problem, const NestResult& r) {
  json j;
  j["strip_height"] = problem.container.width_mm;
  j["strip_length"] = r.strip_length_mm;
  json pl = json::array();
  for (const Placement& p : r.layout.placements) {
    json q;
    q["item"] = p.item;
    q["rotation_deg"] = p.rotation_deg;
    q["translation"] = {p.translation.x, p.translation.y};
    if (p.mirrored) q["mirrored"] = true;
    if (problem.container.sheet_length_mm) q["sheet"] = p.sheet;
    if (p.locked) q["locked"] = true;
    pl.push_back(std::move(q));
  }
  j["placements"] = std::move(pl);
  return j.dump(2) + "\n";
}

std::string layout_svg(const Problem& problem, const NestResult& r) {
  const double W = problem.container.width_mm;
  double L = 0;
  for (const SheetUse& s : r.sheets) L = std::max(L, s.length_mm);
  if (problem.container.sheet_length_mm) L = *problem.container.sheet_length_mm;
  const std::size_t nsheets = std::max<std::size_t>(1, r.sheets.size());
  const double gap = W * 0.05;
  const double total_h = static_cast<double>(nsheets) * (W + gap);
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"" << fmt(-gap) << " " << fmt(-gap) << " "
    << fmt(L + 2 * gap) << " " << fmt(total_h + gap) << "\" width=\"" << fmt(std::min(2000.0, (L + 2 * gap) * 2000 / std::max(L, total_h)))
    << "\">\n";
  o << "<!-- " << problem.name << ": density " << fmt(r.density) << ", length " << fmt(r.strip_length_mm) << " mm -->\n";
  for (std::size_t s = 0; s < nsheets; ++s) {
    const double oy = static_cast<double>(s) * (W + gap);
    o << "<rect x=\"0\" y=\"" << fmt(oy) << "\" width=\"" << fmt(L) << "\" height=\"" << fmt(W)
      << "\" fill=\"#f4f4f4\" stroke=\"#333\" stroke-width=\"" << fmt(W * 0.002) << "\"/>\n";
  }
  auto poly = [&](const Polygon& q, double oy, const std::string& fill) {
    o << "<polygon points=\"";
    for (const Point& v : q) o << fmt(v.x) << "," << fmt(oy + W - v.y) << " ";
    o << "\" fill=\"" << fill << "\" stroke=\"#222\" stroke-width=\"" << fmt(W * 0.001) << "\"/>\n";
  };
  for (const ForbiddenRegion& f : problem.forbidden)
    poly(f.shape, static_cast<double>(f.sheet) * (W + gap), "#d33");
  for (const Placement& p : r.layout.placements) {
    char c[16];
    const unsigned h = static_cast<unsigned>(p.item * 2654435761u);
    std::snprintf(c, sizeof c, "#%02x%02x%02x", 80 + (h & 0x7f), 80 + ((h >> 8) & 0x7f), 80 + ((h >> 16) & 0x7f));
    poly(placed_shape(problem, p), static_cast<double>(p.sheet) * (W + gap), p.locked ? "#888" : c);
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace coverit::nest
