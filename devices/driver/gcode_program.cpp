#include "devices/driver/gcode_program.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>

#include "core/common/error.hpp"
#include "devices/protocol/marlin.hpp"

namespace coverit::devices {
namespace {

// Marlin's MAX_CMD_SIZE is 96 including the terminator and our "N<n> " and "*<c>".
constexpr std::size_t kMaxCommand = 80;

bool is_code(std::string_view c, char letter, int number) {
  if (c.empty() || (c[0] != letter && c[0] != letter + 32)) return false;
  int v = 0;
  auto [p, ec] = std::from_chars(c.data() + 1, c.data() + c.size(), v);
  if (ec != std::errc() || v != number) return false;
  return p == c.data() + c.size() || *p == ' ' || *p == '\t';
}

}  // namespace

bool gcode_word(std::string_view c, char letter, double* value) {
  for (std::size_t i = 1; i < c.size(); ++i) {
    if ((c[i] == letter || c[i] == letter + 32) && (c[i - 1] == ' ' || c[i - 1] == '\t')) {
      double v = 0;
      const char* b = c.data() + i + 1;
      const char* e = c.data() + c.size();
      if (b < e && *b == '+') ++b;
      auto [p, ec] = std::from_chars(b, e, v);
      if (ec != std::errc() || p == b) {
        if (value) *value = 0;
        return true;  // a bare letter ("G28 X")
      }
      if (value) *value = v;
      return true;
    }
  }
  return false;
}

void apply_gcode(GcodeState& s, std::string_view c) {
  double v = 0;
  if (is_code(c, 'G', 0) || is_code(c, 'G', 1)) {
    auto axis = [&](char a, double& pos) {
      if (gcode_word(c, a, &v)) pos = s.absolute ? v : pos + v;
    };
    axis('X', s.x);
    axis('Y', s.y);
    axis('Z', s.z);
    if (gcode_word(c, 'E', &v)) {
      const double before = s.e;
      s.e = (s.absolute && s.e_absolute) ? v : s.e + v;
      s.e_total += s.e - before;
    }
    if (gcode_word(c, 'F', &v)) s.feed_mm_min = v;
  } else if (is_code(c, 'G', 90)) {
    s.absolute = true;
    s.e_absolute = true;  // Marlin: G90 also makes E absolute
  } else if (is_code(c, 'G', 91)) {
    s.absolute = false;
    s.e_absolute = false;
  } else if (is_code(c, 'M', 82)) {
    s.e_absolute = true;
  } else if (is_code(c, 'M', 83)) {
    s.e_absolute = false;
  } else if (is_code(c, 'G', 92)) {
    const bool any = gcode_word(c, 'X', nullptr) || gcode_word(c, 'Y', nullptr) || gcode_word(c, 'Z', nullptr) ||
                     gcode_word(c, 'E', nullptr);
    if (!any) s.x = s.y = s.z = s.e = 0;
    if (gcode_word(c, 'X', &v)) s.x = v;
    if (gcode_word(c, 'Y', &v)) s.y = v;
    if (gcode_word(c, 'Z', &v)) s.z = v;
    if (gcode_word(c, 'E', &v)) s.e = v;
  } else if (is_code(c, 'G', 28)) {
    const bool x = gcode_word(c, 'X', nullptr), y = gcode_word(c, 'Y', nullptr), z = gcode_word(c, 'Z', nullptr);
    const bool all = !x && !y && !z;
    if (all || x) s.x = 0;
    if (all || y) s.y = 0;
    if (all || z) s.z = 0;
  } else if (is_code(c, 'M', 104) || is_code(c, 'M', 109)) {
    if (gcode_word(c, 'S', &v)) s.nozzle_c = v;
  } else if (is_code(c, 'M', 140) || is_code(c, 'M', 190)) {
    if (gcode_word(c, 'S', &v)) s.bed_c = v;
  } else if (is_code(c, 'M', 106)) {
    s.fan = gcode_word(c, 'S', &v) ? std::clamp(static_cast<int>(v + 0.5), 0, 255) : 255;
  } else if (is_code(c, 'M', 107)) {
    s.fan = 0;
  }
}

std::uint64_t fnv1a64(std::string_view b) {
  std::uint64_t h = 1469598103934665603ull;
  for (char c : b) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 1099511628211ull;
  }
  return h;
}

const GcodeLayer* GcodeProgram::layer_at_or_before(std::size_t i) const {
  const GcodeLayer* best = nullptr;
  for (const GcodeLayer& l : layers) {
    if (l.line > i) break;
    best = &l;
  }
  return best;
}

GcodeProgram parse_gcode(std::string_view text, const std::string& name) {
  GcodeProgram p;
  p.name = name;
  p.bytes = text.size();
  p.hash = fnv1a64(text);
  const bool marked = text.find(";LAYER_CHANGE") != std::string_view::npos;
  GcodeState st;
  bool layer_pending = false;
  double max_z = 0;
  bool any_z = false;
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    ++line_no;
    const std::string_view raw = text.substr(pos, end - pos);
    if (raw.find('\0') != std::string_view::npos) throw UserError(name, line_no, "NUL byte: not a G-code text file");
    if (marked && raw.rfind(";LAYER_CHANGE", 0) == 0) layer_pending = true;
    std::string cmd = marlin::strip_comment(raw);
    if (!cmd.empty()) {
      if (cmd.find('*') != std::string::npos) throw UserError(name, line_no, "'*' in a command (reserved for the checksum)");
      if (cmd.size() > kMaxCommand)
        throw UserError(name, line_no, "command of " + std::to_string(cmd.size()) + " bytes is longer than Marlin takes (" +
                                           std::to_string(kMaxCommand) + ")");
      if (cmd[0] == 'N' || cmd[0] == 'n') {
        // A file with its own line numbers: drop them (the driver numbers lines itself).
        const auto sp = cmd.find(' ');
        cmd = sp == std::string::npos ? std::string() : cmd.substr(sp + 1);
      }
    }
    if (!cmd.empty()) {
      bool starts_layer = false;
      if (marked) {
        starts_layer = layer_pending;
        layer_pending = false;
      } else if ((is_code(cmd, 'G', 0) || is_code(cmd, 'G', 1)) && gcode_word(cmd, 'Z', nullptr)) {
        GcodeState next = st;
        apply_gcode(next, cmd);
        if (!any_z || next.z > max_z + 1e-9) {
          starts_layer = any_z || next.z > 0;
          max_z = next.z;
          any_z = true;
        }
      }
      if (starts_layer) p.layers.push_back({p.lines.size(), st});
      apply_gcode(st, cmd);
      p.lines.push_back({pos, line_no, std::move(cmd)});
    }
    pos = end + 1;
  }
  return p;
}

GcodeProgram load_gcode(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UserError(file.string(), 0, "cannot open G-code file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_gcode(ss.str(), file.string());
}

}  // namespace coverit::devices
