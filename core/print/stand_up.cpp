#include "core/print/stand_up.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

namespace coverit {

std::optional<UpDirection> parse_up_direction(std::string_view s) {
  std::string t;
  for (char c : s) t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (t == "x" || t == "+x") return UpDirection::PlusX;
  if (t == "-x") return UpDirection::MinusX;
  if (t == "y" || t == "+y") return UpDirection::PlusY;
  if (t == "-y") return UpDirection::MinusY;
  if (t == "z" || t == "+z") return UpDirection::PlusZ;
  if (t == "-z") return UpDirection::MinusZ;
  return std::nullopt;
}

std::string to_string(UpDirection d) {
  switch (d) {
    case UpDirection::PlusX: return "+x";
    case UpDirection::MinusX: return "-x";
    case UpDirection::PlusY: return "+y";
    case UpDirection::MinusY: return "-y";
    case UpDirection::PlusZ: return "+z";
    case UpDirection::MinusZ: return "-z";
  }
  return "+z";
}

Mesh stand_up(const Mesh& mesh, UpDirection up) {
  Mesh out = mesh;
  // Each a rotation (determinant +1) taking `up` to (0, 0, 1).
  for (Vec3& v : out.vertices) {
    const Vec3 p = v;
    switch (up) {
      case UpDirection::PlusX: v = {-p.z, p.y, p.x}; break;
      case UpDirection::MinusX: v = {p.z, p.y, -p.x}; break;
      case UpDirection::PlusY: v = {p.x, -p.z, p.y}; break;  // +90° about X
      case UpDirection::MinusY: v = {p.x, p.z, -p.y}; break;
      case UpDirection::PlusZ: break;
      case UpDirection::MinusZ: v = {p.x, -p.y, -p.z}; break;  // 180° about X
    }
  }
  double zmin = std::numeric_limits<double>::infinity();
  for (const Vec3& v : out.vertices) zmin = std::min(zmin, v.z);
  if (std::isfinite(zmin))
    for (Vec3& v : out.vertices) v.z -= zmin;
  return out;
}

}  // namespace coverit
