#pragma once
// A G-code file as the printer driver streams it: its command lines (comments stripped)
// with their byte offsets, the layer starts, and the machine state before each layer
// (position, absolute E, temperatures, fan), which the resume journal records.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace coverit::devices {

/// What the printer's state is after some G-code (mm, mm/min, °C, fan 0..255).
struct GcodeState {
  double x = 0, y = 0, z = 0;
  double e = 0;               ///< extruder position in the firmware's coordinates (after G92)
  double e_total = 0;         ///< filament pushed since the start (mm, absolute)
  bool absolute = true;       ///< G90 (true) / G91
  bool e_absolute = true;     ///< M82 (true) / M83
  double feed_mm_min = 0;     ///< last F
  double nozzle_c = 0;        ///< last M104/M109 target
  double bed_c = 0;           ///< last M140/M190 target
  int fan = 0;                ///< last M106 S (0..255), M107 = 0
};

/// Applies one command (no comment, no line number) to the state.
void apply_gcode(GcodeState& s, std::string_view command);

struct GcodeLine {
  std::size_t offset = 0;  ///< byte offset of the line in the file
  std::size_t file_line = 0;  ///< 1-based line number in the file
  std::string command;     ///< without comment and surrounding spaces; never empty
};

struct GcodeLayer {
  std::size_t line = 0;    ///< index into GcodeProgram::lines of the layer's first command
  GcodeState before;       ///< state before that command runs
};

struct GcodeProgram {
  std::string name;        ///< file name (for messages)
  std::size_t bytes = 0;   ///< file size
  std::uint64_t hash = 0;  ///< FNV-1a 64 of the file's bytes (the journal checks it)
  std::vector<GcodeLine> lines;
  std::vector<GcodeLayer> layers;  ///< ";LAYER_CHANGE" marks (PrusaSlicer), else each rise of Z
  /// The layer whose first line is at or before line index i (nullptr before the first).
  const GcodeLayer* layer_at_or_before(std::size_t i) const;
};

/// Parses G-code text. Throws UserError "NAME:LINE:" for a NUL byte, a line longer than
/// Marlin's 96-byte command buffer, or a '*' in a command (it would break the checksum).
GcodeProgram parse_gcode(std::string_view text, const std::string& name);
/// Reads and parses a file (UserError when it cannot be read).
GcodeProgram load_gcode(const std::filesystem::path& file);
std::uint64_t fnv1a64(std::string_view bytes);

/// The G-code word value after letter (e.g. 'Z' in "G1 Z0.4 F600"); false when absent.
bool gcode_word(std::string_view command, char letter, double* value);

}  // namespace coverit::devices
