#include <charconv>

#include "core/export/drawing.hpp"

namespace coverit {
namespace {
struct Dxf {
  std::string s;
  void code(int c, const std::string& v) {
    s += std::to_string(c);
    s += '\n';
    s += v;
    s += '\n';
  }
  void code(int c, double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 4);
    code(c, std::string(buf, r.ptr));
  }
  void code_i(int c, int v) { code(c, std::to_string(v)); }
};
}  // namespace

std::string write_dxf(const Drawing& d) {
  Dxf x;
  x.code(0, "SECTION");
  x.code(2, "HEADER");
  x.code(9, "$ACADVER");
  x.code(1, "AC1009");
  x.code(9, "$INSUNITS");
  x.code_i(70, 4);  // millimetres
  x.code(9, "$EXTMIN");
  x.code(10, 0.0);
  x.code(20, 0.0);
  x.code(9, "$EXTMAX");
  x.code(10, d.width_mm);
  x.code(20, d.height_mm);
  x.code(0, "ENDSEC");
  x.code(0, "SECTION");
  x.code(2, "TABLES");
  x.code(0, "TABLE");
  x.code(2, "LTYPE");
  x.code_i(70, 1);
  x.code(0, "LTYPE");
  x.code(2, "CONTINUOUS");
  x.code_i(70, 0);
  x.code(3, "Solid line");
  x.code_i(72, 65);
  x.code_i(73, 0);
  x.code(40, 0.0);
  x.code(0, "ENDTAB");
  x.code(0, "TABLE");
  x.code(2, "LAYER");
  x.code_i(70, static_cast<int>(d.layers.size()));
  for (const DrawLayer& l : d.layers) {
    x.code(0, "LAYER");
    x.code(2, l.name);
    x.code_i(70, 0);
    x.code_i(62, l.dxf_color);
    x.code(6, "CONTINUOUS");
  }
  x.code(0, "ENDTAB");
  x.code(0, "ENDSEC");
  x.code(0, "SECTION");
  x.code(2, "ENTITIES");
  for (const DrawLayer& l : d.layers) {
    for (const DrawPath& p : l.paths) {
      if (p.points.size() < 2) continue;
      x.code(0, "POLYLINE");
      x.code(8, l.name);
      x.code_i(66, 1);
      x.code(10, 0.0);
      x.code(20, 0.0);
      x.code(30, 0.0);
      x.code_i(70, p.closed ? 1 : 0);
      for (const Vec2& q : p.points) {
        x.code(0, "VERTEX");
        x.code(8, l.name);
        x.code(10, q.x);
        x.code(20, q.y);
        x.code(30, 0.0);
      }
      x.code(0, "SEQEND");
      x.code(8, l.name);
    }
    for (const DrawText& t : l.texts) {
      x.code(0, "TEXT");
      x.code(8, l.name);
      x.code(10, t.pos.x);
      x.code(20, t.pos.y);
      x.code(30, 0.0);
      x.code(40, t.height_mm);
      x.code(1, t.text);
      x.code(50, t.angle_rad * 57.29577951308232);
      x.code_i(72, 1);  // centred
      x.code_i(73, 2);  // middle
      x.code(11, t.pos.x);
      x.code(21, t.pos.y);
      x.code(31, 0.0);
    }
  }
  x.code(0, "ENDSEC");
  x.code(0, "EOF");
  return x.s;
}

}  // namespace coverit
