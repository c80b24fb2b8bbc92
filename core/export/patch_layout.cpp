#include "core/export/patch_layout.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>

namespace coverit {

GridLayout grid_layout(const std::vector<PatchOutline>& ol, const GridLayoutOptions& o) {
  GridLayout g;
  Drawing& d = g.drawing;
  d.layers = {{"cut", 0xD00000, 1, 0.2, {}, {}}, {"marking", 0x0050C0, 5, 0.15, {}, {}}, {"label", 0x008000, 3, 0.15, {}, {}}};
  struct Item {
    int index;  // −1: calibration square
    Vec2 min, max;
  };
  std::vector<Item> items;
  if (o.calibration_square) items.push_back({-1, {0, 0}, {50, 50}});
  for (std::size_t i = 0; i < ol.size(); ++i) items.push_back({static_cast<int>(i), ol[i].min, ol[i].max});
  std::stable_sort(items.begin() + (o.calibration_square ? 1 : 0), items.end(), [](const Item& a, const Item& b) {
    return a.max.y - a.min.y > b.max.y - b.min.y;
  });
  // Shelves from the top down; y grows downwards during packing, flipped at the end.
  double x = o.margin_mm, y = o.margin_mm, shelf_h = 0, width = 0;
  struct Pos {
    int index;
    Vec2 min, max;
    double x, y;
  };
  std::vector<Pos> pos;
  for (const Item& it : items) {
    const double w = it.max.x - it.min.x, h = it.max.y - it.min.y;
    if (x > o.margin_mm && x + w > o.sheet_width_mm - o.margin_mm) {
      x = o.margin_mm;
      y += shelf_h + o.gap_mm;
      shelf_h = 0;
    }
    pos.push_back({it.index, it.min, it.max, x, y});
    x += w + o.gap_mm;
    width = std::max(width, x - o.gap_mm);
    shelf_h = std::max(shelf_h, h);
  }
  d.width_mm = width + o.margin_mm;
  d.height_mm = y + shelf_h + o.margin_mm;
  DrawLayer& cut = d.layers[0];
  DrawLayer& mark = d.layers[1];
  DrawLayer& label = d.layers[2];
  for (const Pos& p : pos) {
    // top-left of the item at (p.x, p.y) from the top; in y-up drawing coordinates:
    const Vec2 off{p.x - p.min.x, d.height_mm - p.y - (p.max.y - p.min.y) - p.min.y};
    if (p.index < 0) {
      const Vec2 a = off;
      mark.paths.push_back({{a, a + Vec2{50, 0}, a + Vec2{50, 50}, a + Vec2{0, 50}}, true});
      label.texts.push_back({a + Vec2{25, 25}, 4, 0, "50 mm"});
      continue;
    }
    const PatchOutline& q = ol[static_cast<std::size_t>(p.index)];
    g.placements.push_back({q.patch, off});
    auto moved = [&](const std::vector<Vec2>& v) {
      std::vector<Vec2> r(v.size());
      for (std::size_t i = 0; i < v.size(); ++i) r[i] = v[i] + off;
      return r;
    };
    cut.paths.push_back({moved(q.cut), true});
    if (!q.fold.empty()) mark.paths.push_back({moved(q.fold), true});
    for (const auto& n : q.notches) mark.paths.push_back({{n[0] + off, n[1] + off}, false});
    for (const auto& a : q.grain_arrow) mark.paths.push_back({moved(a), false});
    label.texts.push_back({q.label_pos + off, q.label_height_mm, 0, std::to_string(q.patch)});
    for (const SeamLabel& s : q.seam_labels) label.texts.push_back({s.pos + off, 2.0, s.angle_rad, s.text});
  }
  return g;
}

GridLayout placed_layout(const std::vector<PatchOutline>& ol, const std::vector<PatchTransform>& placed,
                         double width_mm, double height_mm) {
  GridLayout g;
  Drawing& d = g.drawing;
  d.layers = {{"cut", 0xD00000, 1, 0.2, {}, {}}, {"marking", 0x0050C0, 5, 0.15, {}, {}}, {"label", 0x008000, 3, 0.15, {}, {}}};
  d.width_mm = width_mm;
  d.height_mm = height_mm;
  DrawLayer& cut = d.layers[0];
  DrawLayer& mark = d.layers[1];
  DrawLayer& label = d.layers[2];
  for (const PatchTransform& t : placed) {
    const double a = t.rotation_deg * std::numbers::pi / 180;
    const double c = std::cos(a), s = std::sin(a);
    auto map = [&](Vec2 p) {
      if (t.mirrored) p.x = -p.x;
      return Vec2{c * p.x - s * p.y + t.translation.x, s * p.x + c * p.y + t.translation.y};
    };
    auto moved = [&](const std::vector<Vec2>& v) {
      std::vector<Vec2> r(v.size());
      for (std::size_t i = 0; i < v.size(); ++i) r[i] = map(v[i]);
      if (t.mirrored) std::reverse(r.begin(), r.end());  // keep counter-clockwise
      return r;
    };
    if (t.outline < 0) {
      mark.paths.push_back({moved({{0, 0}, {50, 0}, {50, 50}, {0, 50}}), true});
      label.texts.push_back({map({25, 25}), 4, a, "50 mm"});
      continue;
    }
    const PatchOutline& q = ol.at(static_cast<std::size_t>(t.outline));
    // The offset that puts the patch's own origin where the transform puts it.
    g.placements.push_back({q.patch, map({0, 0})});
    cut.paths.push_back({moved(q.cut), true});
    if (!q.fold.empty()) mark.paths.push_back({moved(q.fold), true});
    for (const auto& n : q.notches) mark.paths.push_back({{map(n[0]), map(n[1])}, false});
    for (const auto& ar : q.grain_arrow) mark.paths.push_back({moved(ar), false});
    label.texts.push_back({map(q.label_pos), q.label_height_mm, t.mirrored ? 0 : a, std::to_string(q.patch)});
    for (const SeamLabel& sl : q.seam_labels)
      label.texts.push_back({map(sl.pos), 2.0, sl.angle_rad + a, sl.text});
  }
  return g;
}

}  // namespace coverit
