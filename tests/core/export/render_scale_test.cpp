// The exported drawings measured where users open them: the SVG rendered by librsvg, by
// Inkscape and by a browser (Chromium, headless), the PDF tile rasterised by poppler. A
// 50 mm square must come out 50 mm (at the renderer's stated resolution) in each. The
// programs are installed by scripts/setup.sh; a missing one fails the test.
#include <gtest/gtest.h>
#include <png.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/export/drawing.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
namespace fs = std::filesystem;

namespace {

// A 120 × 80 mm drawing with one 50 mm red square (cut layer, 0.2 mm stroke).
Drawing square_drawing() {
  Drawing d;
  d.width_mm = 120;
  d.height_mm = 80;
  DrawLayer cut{"cut", 0xFF0000, 1, 0.2, {}, {}};
  cut.paths.push_back({{{10, 10}, {60, 10}, {60, 60}, {10, 60}}, true});
  d.layers = {cut};
  return d;
}

struct Box {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  int width() const { return x1 - x0 + 1; }
  int height() const { return y1 - y0 + 1; }
  bool empty() const { return x1 < 0; }
};

// Bounding box of the red pixels of a PNG (any bit depth / colour type, via libpng).
Box red_box(const fs::path& file) {
  Box b;
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, file.c_str())) {
    ADD_FAILURE() << "cannot read " << file << ": " << img.message;
    return b;
  }
  img.format = PNG_FORMAT_RGBA;
  std::vector<unsigned char> px(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, px.data(), 0, nullptr)) {
    ADD_FAILURE() << "cannot decode " << file << ": " << img.message;
    return b;
  }
  for (int y = 0; y < static_cast<int>(img.height); ++y)
    for (int x = 0; x < static_cast<int>(img.width); ++x) {
      const unsigned char* p = &px[(static_cast<std::size_t>(y) * img.width + static_cast<std::size_t>(x)) * 4];
      if (p[3] > 100 && p[0] > 150 && p[1] < 110 && p[2] < 110) {
        b.x0 = std::min(b.x0, x);
        b.y0 = std::min(b.y0, y);
        b.x1 = std::max(b.x1, x);
        b.y1 = std::max(b.y1, y);
      }
    }
  return b;
}

int run(const std::string& cmd) {
  const int rc = std::system((cmd + " >/dev/null 2>&1").c_str());
  return rc;
}

void require_tool(const char* tool) {
  ASSERT_EQ(run(std::string("command -v ") + tool), 0) << tool << " is not installed (scripts/setup.sh installs it)";
}

fs::path write_file(const fs::path& dir, const std::string& name, const std::string& body) {
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << body;
  return p;
}

// 50 mm plus the 0.2 mm stroke at `dpi`, in pixels; a renderer is right within 1 px + 0.5 %.
void expect_square(const Box& b, double dpi, const char* who) {
  ASSERT_FALSE(b.empty()) << who << ": no red pixels";
  const double want = (50 + 0.2) / 25.4 * dpi;
  const double tol = 1.5 + 0.005 * want;
  EXPECT_NEAR(b.width(), want, tol) << who;
  EXPECT_NEAR(b.height(), want, tol) << who;
}

}  // namespace

TEST(RenderScale, SvgWithLibrsvg) {
  require_tool("rsvg-convert");
  const fs::path dir = test::temp_dir();
  const fs::path svg = write_file(dir, "square.svg", write_svg(square_drawing()));
  ASSERT_EQ(run("rsvg-convert -d 96 -p 96 -f png -o '" + (dir / "r.png").string() + "' '" + svg.string() + "'"), 0);
  expect_square(red_box(dir / "r.png"), 96, "rsvg-convert at 96 dpi");
}

TEST(RenderScale, SvgWithInkscape) {
  require_tool("inkscape");
  const fs::path dir = test::temp_dir();
  const fs::path svg = write_file(dir, "square.svg", write_svg(square_drawing()));
  // HOME in the temp folder: Inkscape writes its preferences there on first start.
  ASSERT_EQ(run("HOME='" + dir.string() + "' inkscape --export-type=png --export-dpi=96 --export-area-page --export-filename='" +
                (dir / "i.png").string() + "' '" + svg.string() + "'"),
            0);
  expect_square(red_box(dir / "i.png"), 96, "inkscape at 96 dpi");
}

TEST(RenderScale, SvgInABrowser) {
  const char* chromium = std::getenv("COVERIT_CHROMIUM");
  const std::string exe = chromium ? chromium : "chromium";
  require_tool(exe.c_str());
  const fs::path dir = test::temp_dir();
  const fs::path svg = write_file(dir, "square.svg", write_svg(square_drawing()));
  // A page that shows the SVG at its own size: CSS mm are 96/25.4 px at zoom 1.
  const fs::path html = write_file(dir, "page.html",
                                   "<!doctype html><html><body style=\"margin:0;background:#fff\"><img src=\"square.svg\">"
                                   "</body></html>");
  ASSERT_EQ(run("HOME='" + dir.string() + "' " + exe + " --headless --no-sandbox --disable-gpu --hide-scrollbars "
                "--force-device-scale-factor=1 --window-size=800,600 --screenshot='" + (dir / "c.png").string() +
                "' 'file://" + html.string() + "'"),
            0);
  expect_square(red_box(dir / "c.png"), 96, "chromium (CSS px)");
}

TEST(RenderScale, PdfTilePrintsAtOneToOne) {
  require_tool("pdftoppm");
  const fs::path dir = test::temp_dir();
  const PdfOptions o = pdf_page("a4");
  const fs::path pdf = write_file(dir, "square.pdf", write_pdf(square_drawing(), o));
  // Page 1 is the calibration page, page 2 the only tile. 254 dpi = 10 px per mm.
  ASSERT_EQ(run("pdftoppm -r 254 -f 2 -l 2 -png -singlefile '" + pdf.string() + "' '" + (dir / "p").string() + "'"), 0);
  expect_square(red_box(dir / "p.png"), 254, "pdftoppm tile at 254 dpi");
  // The page itself is A4: 2100 × 2970 px at 254 dpi.
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&img, (dir / "p.png").c_str()));
  EXPECT_NEAR(img.width, 2100, 2);
  EXPECT_NEAR(img.height, 2970, 2);
  png_image_free(&img);
}
