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
  } catch (const nlohmann::json::exception& e) {  // out_of_range: a number no double holds (1e400)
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
      auto point = [&](const nlohmann::json& q, const std::string& what) {
        if (!q.is_array() || q.size() != 2 || !q[0].is_number() || !q[1].is_number())
          throw bad(pw, what + ": every point must be [x, y] in mm");
        const PointMm p{q[0].get<double>(), q[1].get<double>()};
        if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw bad(pw, what + ": point is not finite");
        if (p.x < 0 || p.y < 0 || p.x > sheet.width_mm || p.y > sheet.length_mm)
          throw bad(pw, what + ": point (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ") lies outside the sheet");
        return p;
      };
      std::vector<PolylineMm> marks;
      if (jp.contains("markings")) {
        if (!jp["markings"].is_array()) throw bad(pw, "\"markings\" must be an array of polylines");
        for (std::size_t m = 0; m < jp["markings"].size(); ++m) {
          const auto& jm = jp["markings"][m];
          const std::string mw = "marking " + std::to_string(m);
          if (!jm.is_array() || jm.size() < 2) throw bad(pw, mw + ": a marking needs at least 2 points");
          PolylineMm line;
          for (const auto& q : jm) line.push_back(point(q, mw));
          marks.push_back(std::move(line));
        }
      }
      std::vector<LayoutLabel> labels;
      if (jp.contains("labels")) {
        if (!jp["labels"].is_array()) throw bad(pw, "\"labels\" must be an array");
        for (std::size_t m = 0; m < jp["labels"].size(); ++m) {
          const auto& jl = jp["labels"][m];
          const std::string lw = "label " + std::to_string(m);
          if (!jl.is_object() || !jl.contains("text") || !jl["text"].is_string() || !jl.contains("at"))
            throw bad(pw, lw + ": expected {\"text\": \"...\", \"at\": [x, y]}");
          LayoutLabel l;
          l.text = jl["text"].get<std::string>();
          l.at = point(jl["at"], lw);
          if (jl.contains("height_mm")) {
            if (!jl["height_mm"].is_number() || !(jl["height_mm"].get<double>() > 0) || jl["height_mm"].get<double>() > 1000)
              throw bad(pw, lw + ": \"height_mm\" must be a number in (0, 1000]");
            l.height_mm = jl["height_mm"].get<double>();
          }
          if (jl.contains("rotation_deg")) {
            if (!jl["rotation_deg"].is_number() || !std::isfinite(jl["rotation_deg"].get<double>()))
              throw bad(pw, lw + ": \"rotation_deg\" must be a number");
            l.rotation_deg = jl["rotation_deg"].get<double>();
          }
          labels.push_back(std::move(l));
        }
      }
      sheet.part_ids.push_back(id);
      sheet.outlines.push_back(std::move(poly));
      sheet.markings.push_back(std::move(marks));
      sheet.labels.push_back(std::move(labels));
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
