// SVG size and units, DXF parsed back, PDF tiles, grid layout.
#include <gtest/gtest.h>

#include <charconv>
#include <regex>
#include <sstream>

#include "core/export/drawing.hpp"
#include "core/export/patch_layout.hpp"
#include "core/flatten/flatten.hpp"
#include "core/flatten/outline.hpp"
#include "tests/support/standin_charts.hpp"

using namespace coverit;

namespace {
Drawing square_drawing() {
  Drawing d;
  d.width_mm = 120;
  d.height_mm = 80;
  DrawLayer cut{"cut", 0xFF0000, 1, 0.2, {}, {}};
  cut.paths.push_back({{{10, 10}, {60, 10}, {60, 60}, {10, 60}}, true});
  DrawLayer label{"label", 0x00FF00, 3, 0.2, {}, {}};
  label.texts.push_back({{35, 35}, 5, 0, "A&1"});
  d.layers = {cut, label};
  return d;
}

struct DxfPolyline {
  std::string layer;
  bool closed = false;
  std::vector<Vec2> pts;
};

// A minimal DXF reader: group code / value pairs, POLYLINE+VERTEX+SEQEND entities.
std::vector<DxfPolyline> parse_dxf(const std::string& s, std::vector<std::string>* layers) {
  std::istringstream in(s);
  std::vector<std::pair<int, std::string>> g;
  std::string c, v;
  while (std::getline(in, c) && std::getline(in, v)) g.push_back({std::stoi(c), v});
  EXPECT_FALSE(g.empty());
  EXPECT_EQ(g.back().second, "EOF");
  std::vector<DxfPolyline> out;
  DxfPolyline* cur = nullptr;
  bool in_vertex = false, in_layer_table = false;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const auto& [code, val] = g[i];
    if (code == 0) {
      in_vertex = false;
      in_layer_table = val == "LAYER";
      if (val == "POLYLINE") {
        out.emplace_back();
        cur = &out.back();
      } else if (val == "VERTEX" && cur) {
        in_vertex = true;
        cur->pts.push_back({});
      } else if (val == "SEQEND") {
        cur = nullptr;
      }
    } else if (in_layer_table && code == 2) {
      layers->push_back(val);
    } else if (cur && !in_vertex && code == 8) {
      cur->layer = val;
    } else if (cur && !in_vertex && code == 70) {
      cur->closed = (std::stoi(val) & 1) != 0;
    } else if (cur && in_vertex && code == 10) {
      cur->pts.back().x = std::stod(val);
    } else if (cur && in_vertex && code == 20) {
      cur->pts.back().y = std::stod(val);
    }
  }
  return out;
}
}  // namespace

TEST(Svg, TrueSizeInMillimetres) {
  const std::string s = write_svg(square_drawing());
  EXPECT_NE(s.find("width=\"120mm\""), std::string::npos) << s;
  EXPECT_NE(s.find("height=\"80mm\""), std::string::npos);
  EXPECT_NE(s.find("viewBox=\"0 0 120 80\""), std::string::npos);
  EXPECT_NE(s.find("inkscape:label=\"cut\""), std::string::npos);
  EXPECT_NE(s.find("inkscape:groupmode=\"layer\""), std::string::npos);
  // y is flipped: (10,10) in the drawing is 70 from the top; a 50 mm square stays 50 mm
  EXPECT_NE(s.find("M10 70 L60 70 L60 20 L10 20 Z"), std::string::npos) << s;
  EXPECT_NE(s.find("A&amp;1"), std::string::npos);
}

TEST(Dxf, ParsesBackToTheSameOutlines) {
  const Mesh m = standin::sphere(25, 32, 16);
  const FlattenResult r = flatten({m, standin::sphere_octants(m)});
  const GridLayout g = grid_layout(patch_outlines(r));
  const std::string s = write_dxf(g.drawing);
  EXPECT_NE(s.find("AC1009"), std::string::npos);
  std::vector<std::string> layers;
  const std::vector<DxfPolyline> polys = parse_dxf(s, &layers);
  EXPECT_EQ(layers, (std::vector<std::string>{"cut", "marking", "label"}));
  std::vector<const DxfPolyline*> cuts;
  for (const auto& p : polys)
    if (p.layer == "cut") cuts.push_back(&p);
  ASSERT_EQ(cuts.size(), r.patches.size());
  const DrawLayer& cut = g.drawing.layers[0];
  for (std::size_t i = 0; i < cuts.size(); ++i) {
    EXPECT_TRUE(cuts[i]->closed);
    ASSERT_EQ(cuts[i]->pts.size(), cut.paths[i].points.size());
    for (std::size_t k = 0; k < cuts[i]->pts.size(); ++k) {
      EXPECT_NEAR(cuts[i]->pts[k].x, cut.paths[i].points[k].x, 1e-4);
      EXPECT_NEAR(cuts[i]->pts[k].y, cut.paths[i].points[k].y, 1e-4);
    }
  }
  // the 50 mm calibration square is on the marking layer, 50 mm wide
  bool found = false;
  for (const auto& p : polys)
    if (p.layer == "marking" && p.pts.size() == 4 && std::abs(p.pts[1].x - p.pts[0].x - 50) < 1e-6) found = true;
  EXPECT_TRUE(found);
}

TEST(Layout, PatchesDoNotOverlapAndFitTheSheet) {
  const Mesh m = standin::sphere(40, 32, 16);
  const FlattenResult r = flatten({m, standin::sphere_octants(m)});
  const std::vector<PatchOutline> ol = patch_outlines(r);
  GridLayoutOptions o;
  o.sheet_width_mm = 200;
  const GridLayout g = grid_layout(ol, o);
  EXPECT_LE(g.drawing.width_mm, 200 + 1e-9);
  ASSERT_EQ(g.placements.size(), ol.size());
  for (std::size_t i = 0; i < ol.size(); ++i)
    for (std::size_t j = i + 1; j < ol.size(); ++j) {
      const auto& a = ol[static_cast<std::size_t>(g.placements[i].patch)];
      const auto& b = ol[static_cast<std::size_t>(g.placements[j].patch)];
      const Vec2 a0 = a.min + g.placements[i].offset, a1 = a.max + g.placements[i].offset;
      const Vec2 b0 = b.min + g.placements[j].offset, b1 = b.max + g.placements[j].offset;
      const bool apart = a1.x <= b0.x || b1.x <= a0.x || a1.y <= b0.y || b1.y <= a0.y;
      EXPECT_TRUE(apart) << i << " " << j;
    }
}

TEST(Pdf, TilesOntoA4) {
  Drawing d = square_drawing();
  d.width_mm = 400;  // wider than a page: 3 columns
  const PdfOptions o = pdf_page("a4");
  const auto [cols, rows] = pdf_tiles(d, o);
  EXPECT_EQ(cols, 3);
  EXPECT_EQ(rows, 1);
  const std::string pdf = write_pdf(d, o);
  ASSERT_GT(pdf.size(), 100u);
  EXPECT_EQ(pdf.substr(0, 5), "%PDF-");
  // page count: calibration page + tiles; A4 media box in points
  std::size_t pages = 0;
  for (std::size_t p = pdf.find("/Type /Page"); p != std::string::npos; p = pdf.find("/Type /Page", p + 1))
    if (pdf.compare(p, 12, "/Type /Pages") != 0) ++pages;
  EXPECT_EQ(pages, 4u);
  EXPECT_NE(pdf.find("595.27"), std::string::npos);  // 210 mm in points
  EXPECT_EQ(pdf_page("letter").page_width_mm, 215.9);
}
