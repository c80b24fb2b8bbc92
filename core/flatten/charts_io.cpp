#include "core/flatten/charts_io.hpp"

#include <cctype>
#include <charconv>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/common/json_integer.hpp"

namespace coverit {

std::vector<int> read_chart_ids(std::string_view s, const std::string& name) {
  std::size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  std::vector<int> ids;
  if (i < s.size() && (s[i] == '[' || s[i] == '{')) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(s.begin(), s.end());
    } catch (const nlohmann::json::exception& e) {
      throw UserError(name, 0, std::string("invalid JSON: ") + e.what());
    }
    const nlohmann::json* arr = &j;
    if (j.is_object()) {
      if (!j.contains("face_chart")) throw UserError(name, 0, "JSON object has no \"face_chart\" array");
      arr = &j["face_chart"];
    }
    if (!arr->is_array()) throw UserError(name, 0, "\"face_chart\" is not an array");
    ids.reserve(arr->size());
    for (std::size_t k = 0; k < arr->size(); ++k) {
      const nlohmann::json& v = (*arr)[k];
      if (!v.is_number_integer()) throw UserError(name, 0, "entry " + std::to_string(k) + " is not an integer");
      if (!json_integer_in(v, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()))
        throw UserError(name, 0, "entry " + std::to_string(k) + " is out of range");
      ids.push_back(v.get<int>());
    }
    return ids;
  }
  std::size_t line = 1;
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (c == '#') {
      while (i < s.size() && s[i] != '\n') ++i;
    } else {
      int v = 0;
      const auto r = std::from_chars(s.data() + i, s.data() + s.size(), v);
      if (r.ec != std::errc() ||
          (r.ptr < s.data() + s.size() && !std::isspace(static_cast<unsigned char>(*r.ptr)) && *r.ptr != '#'))
        throw UserError(name, line, "expected an integer chart id");
      ids.push_back(v);
      i = static_cast<std::size_t>(r.ptr - s.data());
    }
  }
  return ids;
}

std::string write_chart_ids(const std::vector<int>& ids) {
  std::string s = "# coverit charts: one chart id per face\n";
  for (int v : ids) {
    s += std::to_string(v);
    s += '\n';
  }
  return s;
}

}  // namespace coverit
