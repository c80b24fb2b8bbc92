#include "devices/plan/layout_input.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/common/error.hpp"

namespace coverit::devices {

std::vector<LayoutSheet> parse_layout(const std::string& text, const std::string& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw UserError(file, 0, std::string("not JSON: ") + e.what());
  }
  auto bad = [&](const std::string& where, const std::string& what) { return UserError(file, 0, where + ": " + what); };
  if (!j.is_object() || !j.contains("sheets") || !j["sheets"].is_array())
    throw bad("layout", "expected an object with a \"sheets\" array");
  std::vector<LayoutSheet> out;
  for (std::size_t s = 0; s < j["sheets"].size(); ++s) {
    const auto& js = j["sheets"][s];
    const std::string sw = "sheet " + std::to_string(s);
    if (!js.is_object()) throw bad(sw, "expected an object");
    LayoutSheet sheet;
    for (const char* key : {"width_mm", "length_mm"}) {
      if (!js.contains(key) || !js[key].is_number() || !(js[key].get<double>() > 0))
        throw bad(sw, std::string("\"") + key + "\" must be a positive number");
    }
    sheet.width_mm = js["width_mm"].get<double>();
    sheet.length_mm = js["length_mm"].get<double>();
    if (!js.contains("parts") || !js["parts"].is_array()) throw bad(sw, "expected a \"parts\" array");
    for (std::size_t k = 0; k < js["parts"].size(); ++k) {
      const auto& jp = js["parts"][k];
      std::string id = "#" + std::to_string(k);
      if (jp.is_object() && jp.contains("id") && jp["id"].is_string()) id = jp["id"].get<std::string>();
      else if (jp.is_object() && jp.contains("id") && jp["id"].is_number_integer()) id = std::to_string(jp["id"].get<long>());
      const std::string pw = sw + " part " + id;
      if (!jp.is_object() || !jp.contains("polygon") || !jp["polygon"].is_array()) throw bad(pw, "expected a \"polygon\" array of [x, y]");
      PolylineMm poly;
      for (const auto& q : jp["polygon"]) {
        if (!q.is_array() || q.size() != 2 || !q[0].is_number() || !q[1].is_number())
          throw bad(pw, "every polygon point must be [x, y] in mm");
        const PointMm p{q[0].get<double>(), q[1].get<double>()};
        if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw bad(pw, "point is not finite");
        if (p.x < 0 || p.y < 0 || p.x > sheet.width_mm || p.y > sheet.length_mm)
          throw bad(pw, "point (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ") lies outside the sheet");
        poly.push_back(p);
      }
      if (poly.size() < 3) throw bad(pw, "a polygon needs at least 3 points");
      if (!(poly.front() == poly.back())) poly.push_back(poly.front());
      sheet.part_ids.push_back(id);
      sheet.outlines.push_back(std::move(poly));
    }
    out.push_back(std::move(sheet));
  }
  if (out.empty()) throw bad("layout", "no sheets");
  return out;
}

std::vector<LayoutSheet> read_layout(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UserError(file.string(), 0, "cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_layout(ss.str(), file.string());
}

}  // namespace coverit::devices
