#pragma once
// Single-stroke text for pen labels: Hershey fonts in the .jhf format (Debian's
// hershey-fonts-data, /usr/share/hershey-fonts), read by our own parser. A glyph line is
// a 5-column number, a 3-column count of coordinate pairs, then the pairs as characters
// offset from 'R' (the first pair the left and right bearing; " R" lifts the pen). Lines
// may wrap; glyphs follow in ASCII order from the space (32).
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "devices/protocol/toolpath.hpp"

namespace coverit::devices {

struct HersheyGlyph {
  int left = 0;   ///< bearing, font units (x grows right)
  int right = 0;
  std::vector<std::vector<std::pair<int, int>>> strokes;  ///< font units, y grows downwards
};

struct HersheyFont {
  std::map<char, HersheyGlyph> glyphs;  ///< ASCII 32..126
  std::string file;
};

/// Parses .jhf text (file names it in errors: UserError "FILE:LINE: ...").
HersheyFont parse_hershey_font(std::string_view text, const std::string& file);
HersheyFont load_hershey_font(const std::filesystem::path& file);
/// /usr/share/hershey-fonts/futural.jhf (Roman simplex), or $COVERIT_HERSHEY_FONT.
std::filesystem::path default_hershey_font();

struct TextOptions {
  double height_mm = 5;      ///< cap height, mm (21 font units)
  double rotation_deg = 0;   ///< baseline direction, degrees clockwise from +x in a y-down sheet (SVG rotate)
};

/// The text as pen strokes, centred on `centre` (mm). Characters the font lacks are
/// skipped (counted in *missing when given).
std::vector<PolylineMm> text_strokes(const HersheyFont& font, std::string_view text, PointMm centre, const TextOptions& options = {},
                                     std::size_t* missing = nullptr);

}  // namespace coverit::devices
