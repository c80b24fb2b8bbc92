// PrusaSlicer as a subprocess: config from SlicerSettings, fit check, run with a deadline,
// failures mapped to SliceError, statistics read back from the G-code comments.
#include "core/print/slicer.hpp"

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <numbers>
#include <system_error>

#include "core/common/subprocess.hpp"
#include "core/mesh/mesh_io.hpp"

namespace coverit {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kInstallHint = "install it with `apt-get install --no-install-recommends prusa-slicer`";

// Shortest decimal that reads back the same double; no locale.
std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string mm(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 1);
  return std::string(buf, r.ptr);
}

[[noreturn]] void bad(const char* field, const std::string& why) {
  throw UserError(std::string("SlicerSettings.") + field, 0, why);
}

void positive(const char* field, double v, const char* unit) {
  if (!(v > 0) || !std::isfinite(v)) bad(field, "must be a positive number of " + std::string(unit) + " (got " + num(v) + ")");
}
void in_range(const char* field, double v, double lo, double hi, const char* unit) {
  if (!(v >= lo && v <= hi)) bad(field, "must be between " + num(lo) + " and " + num(hi) + " " + unit + " (got " + num(v) + ")");
}
void count(const char* field, int v, int lo, int hi) {
  if (v < lo || v > hi) bad(field, "must be a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) + " (got " + std::to_string(v) + ")");
}

// PrusaSlicer string options: backslash and newline escaped, carriage returns dropped.
std::string escape_gcode(const std::string& s) {
  std::string out;
  out.reserve(s.size() + 16);
  for (char c : s) {
    if (c == '\\') out += "\\\\";
    else if (c == '\n') out += "\\n";
    else if (c == '\r') continue;
    else out.push_back(c);
  }
  return out;
}

std::string bed_shape_points(const SlicerSettings& s) {
  std::vector<std::pair<double, double>> pts;
  if (s.bed_shape == BedShape::Rectangle) {
    const auto [ox, oy] = s.origin_mm.value_or(std::pair<double, double>{0, 0});
    pts = {{-ox, -oy}, {s.bed_x_mm - ox, -oy}, {s.bed_x_mm - ox, s.bed_y_mm - oy}, {-ox, s.bed_y_mm - oy}};
  } else {
    const double r = s.bed_x_mm / 2;
    const auto [ox, oy] = s.origin_mm.value_or(std::pair<double, double>{r, r});
    for (int i = 0; i < 72; ++i) {
      const double a = 2 * std::numbers::pi * i / 72;
      pts.emplace_back(r + r * std::cos(a) - ox, r + r * std::sin(a) - oy);
    }
  }
  std::string out;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i) out += ",";
    // Rounded to µm so that -0 and 1e-15 noise never reach the engine.
    auto clean = [](double v) { v = std::round(v * 1000) / 1000; return v == 0 ? 0.0 : v; };
    out += num(clean(pts[i].first)) + "x" + num(clean(pts[i].second));
  }
  return out;
}

// Output lines the engine always prints that mean nothing to a user.
bool is_noise(std::string_view line) {
  return line.empty() || line.find("] [trace]") != std::string_view::npos || line.find("] [debug]") != std::string_view::npos ||
         line.find("] [info]") != std::string_view::npos;
}

bool contains(std::string_view hay, std::string_view needle) {
  return hay.find(needle) != std::string_view::npos;
}

std::string joined_tail(const std::vector<std::string>& tail) {
  std::string s;
  for (const std::string& l : tail) s += "\n  " + l;
  return s;
}

fs::path resolve_engine(const SliceOptions& o) {
  auto usable = [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
  };
  if (!o.engine.empty()) {
    const fs::path p = o.engine.has_parent_path() ? o.engine : find_on_path(o.engine.string());
    if (p.empty() || !usable(p))
      throw SliceError(SliceErrorKind::EngineMissing, "PrusaSlicer not found at " + o.engine.string() +
                                                          " (the engine path given): no executable file there; " + kInstallHint +
                                                          ", or give the path of prusa-slicer");
    return p;
  }
  if (const char* env = std::getenv("COVERIT_PRUSA_SLICER"); env && *env) {
    const fs::path p = env;
    if (!usable(p))
      throw SliceError(SliceErrorKind::EngineMissing, "PrusaSlicer not found at " + p.string() +
                                                          " (from COVERIT_PRUSA_SLICER): no executable file there; " + kInstallHint +
                                                          ", or point COVERIT_PRUSA_SLICER at prusa-slicer");
    return p;
  }
  const fs::path p = find_on_path("prusa-slicer");
  if (p.empty())
    throw SliceError(SliceErrorKind::EngineMissing, std::string("PrusaSlicer (prusa-slicer) is not on PATH: ") + kInstallHint +
                                                        ", or set COVERIT_PRUSA_SLICER to its path");
  return p;
}

// A private folder for the config and the engine's output, removed on every way out.
class WorkDir {
public:
  WorkDir() {
    std::string tmpl = (fs::temp_directory_path() / "coverit-slice-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw UserError(tmpl, 0, std::string("cannot create a working folder: ") + std::strerror(errno));
    path_ = tmpl;
  }
  WorkDir(const WorkDir&) = delete;
  WorkDir& operator=(const WorkDir&) = delete;
  ~WorkDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

private:
  fs::path path_;
};

// Moves the finished G-code to its place: rename, or copy + rename across file systems.
void deliver(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  if (to.has_parent_path()) fs::create_directories(to.parent_path(), ec);
  fs::rename(from, to, ec);
  if (!ec) return;
  const fs::path tmp = to.string() + ".part";
  fs::copy_file(from, tmp, fs::copy_options::overwrite_existing, ec);
  if (!ec) fs::rename(tmp, to, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw UserError(to.string(), 0, "cannot write the G-code: " + ec.message());
  }
}

std::optional<double> parse_number(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// "; key = value" → value, if the line is that key.
std::optional<std::string_view> comment_value(std::string_view line, std::string_view key) {
  if (line.size() < key.size() + 5 || line.substr(0, 2) != "; " || line.substr(2, key.size()) != key) return std::nullopt;
  std::string_view rest = line.substr(2 + key.size());
  if (rest.substr(0, 3) != " = ") return std::nullopt;
  return rest.substr(3);
}

}  // namespace

std::string to_string(FirmwareFlavour f) {
  switch (f) {
    case FirmwareFlavour::Marlin2: return "marlin2";
    case FirmwareFlavour::Marlin: return "marlin";
    case FirmwareFlavour::RepRap: return "reprap";
  }
  return "marlin2";
}

namespace {
constexpr std::pair<InfillPattern, const char*> kPatterns[] = {
    {InfillPattern::Rectilinear, "rectilinear"}, {InfillPattern::Grid, "grid"},
    {InfillPattern::Triangles, "triangles"},     {InfillPattern::Stars, "stars"},
    {InfillPattern::Cubic, "cubic"},             {InfillPattern::Line, "line"},
    {InfillPattern::Concentric, "concentric"},   {InfillPattern::Honeycomb, "honeycomb"},
    {InfillPattern::Gyroid, "gyroid"},           {InfillPattern::AdaptiveCubic, "adaptivecubic"},
    {InfillPattern::Lightning, "lightning"},
};
}  // namespace

std::string to_string(InfillPattern p) {
  for (const auto& [k, name] : kPatterns)
    if (k == p) return name;
  return "gyroid";
}

std::optional<FirmwareFlavour> parse_firmware_flavour(std::string_view s) {
  for (FirmwareFlavour f : {FirmwareFlavour::Marlin2, FirmwareFlavour::Marlin, FirmwareFlavour::RepRap})
    if (s == to_string(f)) return f;
  return std::nullopt;
}

std::optional<InfillPattern> parse_infill_pattern(std::string_view s) {
  for (const auto& [k, name] : kPatterns)
    if (s == name) return k;
  return std::nullopt;
}

std::string to_string(SliceErrorKind k) {
  switch (k) {
    case SliceErrorKind::EngineMissing: return "engine-missing";
    case SliceErrorKind::BadModel: return "bad-model";
    case SliceErrorKind::TooLarge: return "too-large";
    case SliceErrorKind::Timeout: return "timeout";
    case SliceErrorKind::Crashed: return "crashed";
    case SliceErrorKind::EngineFailed: return "engine-failed";
  }
  return "engine-failed";
}

void validate(const SlicerSettings& s) {
  positive("bed_x_mm", s.bed_x_mm, "mm");
  if (s.bed_shape == BedShape::Rectangle) positive("bed_y_mm", s.bed_y_mm, "mm");
  positive("max_height_mm", s.max_height_mm, "mm");
  if (s.origin_mm && (!std::isfinite(s.origin_mm->first) || !std::isfinite(s.origin_mm->second)))
    bad("origin_mm", "must be two finite numbers of mm");
  in_range("nozzle_diameter_mm", s.nozzle_diameter_mm, 0.1, 2.0, "mm");
  in_range("filament_diameter_mm", s.filament_diameter_mm, 1.0, 3.5, "mm");
  in_range("z_offset_mm", s.z_offset_mm, -5, 5, "mm");
  in_range("layer_height_mm", s.layer_height_mm, 0.01, s.nozzle_diameter_mm, "mm (at most the nozzle diameter)");
  in_range("first_layer_height_mm", s.first_layer_height_mm, 0.01, s.nozzle_diameter_mm, "mm (at most the nozzle diameter)");
  count("perimeters", s.perimeters, 0, 50);
  count("top_layers", s.top_layers, 0, 100);
  count("bottom_layers", s.bottom_layers, 0, 100);
  in_range("infill_percent", s.infill_percent, 0, 100, "%");
  count("skirts", s.skirts, 0, 20);
  in_range("brim_width_mm", s.brim_width_mm, 0, 100, "mm");
  if (s.filament_type.empty() || s.filament_type.find_first_of("\n\r;=") != std::string::npos)
    bad("filament_type", "must be a short name such as PLA (no newline, ';' or '=')");
  in_range("filament_density_g_cm3", s.filament_density_g_cm3, 0, 25, "g/cm3");
  in_range("nozzle_temp_c", s.nozzle_temp_c, 0, 500, "°C");
  in_range("first_layer_nozzle_temp_c", s.first_layer_nozzle_temp_c, 0, 500, "°C");
  in_range("bed_temp_c", s.bed_temp_c, 0, 150, "°C");
  in_range("first_layer_bed_temp_c", s.first_layer_bed_temp_c, 0, 150, "°C");
  in_range("extrusion_multiplier", s.extrusion_multiplier, 0.5, 2, "");
  count("fan_min_percent", s.fan_min_percent, 0, 100);
  count("fan_max_percent", s.fan_max_percent, s.fan_min_percent, 100);
  count("fan_off_first_layers", s.fan_off_first_layers, 0, 1000);
  in_range("retract_length_mm", s.retract_length_mm, 0, 20, "mm");
  positive("retract_speed_mm_s", s.retract_speed_mm_s, "mm/s");
  in_range("retract_lift_mm", s.retract_lift_mm, 0, 10, "mm");
  in_range("retract_min_travel_mm", s.retract_min_travel_mm, 0, 100, "mm");
  positive("perimeter_speed_mm_s", s.perimeter_speed_mm_s, "mm/s");
  positive("external_perimeter_speed_mm_s", s.external_perimeter_speed_mm_s, "mm/s");
  positive("infill_speed_mm_s", s.infill_speed_mm_s, "mm/s");
  positive("solid_infill_speed_mm_s", s.solid_infill_speed_mm_s, "mm/s");
  positive("top_solid_infill_speed_mm_s", s.top_solid_infill_speed_mm_s, "mm/s");
  positive("travel_speed_mm_s", s.travel_speed_mm_s, "mm/s");
  positive("first_layer_speed_mm_s", s.first_layer_speed_mm_s, "mm/s");
  for (const auto& [key, value] : s.extra_engine_options) {
    if (key.empty() || key.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
      bad("extra_engine_options", "key '" + key + "' is not a PrusaSlicer config key ([a-z0-9_]+)");
    if (value.find_first_of("\n\r") != std::string::npos)
      bad("extra_engine_options", "value of '" + key + "' must be one line (write \\n for a new line)");
  }
}

std::string prusa_slicer_config(const SlicerSettings& s) {
  validate(s);
  std::string out = "# PrusaSlicer config written by Cover-it " COVERIT_VERSION "\n";
  auto put = [&out](std::string_view key, const std::string& value) {
    out.append(key);
    out.append(" = ");
    out.append(value);
    out.push_back('\n');
  };
  auto flag = [](bool b) { return std::string(b ? "1" : "0"); };
  put("printer_technology", "FFF");
  put("bed_shape", bed_shape_points(s));
  put("max_print_height", num(s.max_height_mm));
  put("nozzle_diameter", num(s.nozzle_diameter_mm));
  put("filament_diameter", num(s.filament_diameter_mm));
  put("gcode_flavor", to_string(s.flavour));
  put("use_relative_e_distances", flag(s.relative_e));
  put("z_offset", num(s.z_offset_mm));
  put("layer_height", num(s.layer_height_mm));
  put("first_layer_height", num(s.first_layer_height_mm));
  put("perimeters", std::to_string(s.perimeters));
  put("top_solid_layers", std::to_string(s.top_layers));
  put("bottom_solid_layers", std::to_string(s.bottom_layers));
  put("fill_density", num(s.infill_percent) + "%");
  put("fill_pattern", to_string(s.infill_pattern));
  put("skirts", std::to_string(s.skirts));
  put("brim_width", num(s.brim_width_mm));
  put("support_material", flag(s.supports));
  put("filament_type", s.filament_type);
  put("filament_density", num(s.filament_density_g_cm3));
  put("temperature", num(s.nozzle_temp_c));
  put("first_layer_temperature", num(s.first_layer_nozzle_temp_c));
  put("bed_temperature", num(s.bed_temp_c));
  put("first_layer_bed_temperature", num(s.first_layer_bed_temp_c));
  put("extrusion_multiplier", num(s.extrusion_multiplier));
  put("cooling", flag(s.cooling));
  put("fan_always_on", flag(s.cooling));
  put("min_fan_speed", std::to_string(s.fan_min_percent));
  put("max_fan_speed", std::to_string(s.fan_max_percent));
  put("disable_fan_first_layers", std::to_string(s.fan_off_first_layers));
  put("retract_length", num(s.retract_length_mm));
  put("retract_speed", num(s.retract_speed_mm_s));
  put("retract_lift", num(s.retract_lift_mm));
  put("retract_before_travel", num(s.retract_min_travel_mm));
  put("perimeter_speed", num(s.perimeter_speed_mm_s));
  put("external_perimeter_speed", num(s.external_perimeter_speed_mm_s));
  put("infill_speed", num(s.infill_speed_mm_s));
  put("solid_infill_speed", num(s.solid_infill_speed_mm_s));
  put("top_solid_infill_speed", num(s.top_solid_infill_speed_mm_s));
  put("travel_speed", num(s.travel_speed_mm_s));
  put("first_layer_speed", num(s.first_layer_speed_mm_s));
  put("gcode_comments", "0");
  put("start_gcode", escape_gcode(s.start_gcode));
  put("end_gcode", escape_gcode(s.end_gcode));
  for (const auto& [key, value] : s.extra_engine_options) put(key, value);
  return out;
}

std::optional<double> parse_engine_duration(std::string_view s) {
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  if (s.empty()) return std::nullopt;
  double total = 0;
  bool any = false;
  while (!s.empty()) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    if (s.empty()) break;
    long v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr == s.data() + s.size() || v < 0) return std::nullopt;
    const char unit = *r.ptr;
    const double f = unit == 'd' ? 86400 : unit == 'h' ? 3600 : unit == 'm' ? 60 : unit == 's' ? 1 : -1;
    if (f < 0) return std::nullopt;
    total += f * static_cast<double>(v);
    any = true;
    s.remove_prefix(static_cast<std::size_t>(r.ptr - s.data()) + 1);
  }
  if (!any) return std::nullopt;
  return total;
}

GcodeStats read_gcode_stats(const fs::path& gcode) {
  std::ifstream in(gcode, std::ios::binary);
  if (!in) throw UserError(gcode.string(), 0, "cannot open the G-code file");
  GcodeStats st;
  bool after_layer_change = false;
  std::string line;
  while (std::getline(in, line)) {
    ++st.lines;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] != ';') continue;
    const std::string_view l = line;
    if (l == ";LAYER_CHANGE") {
      ++st.layer_count;
      after_layer_change = true;
      continue;
    }
    if (l.substr(0, 3) == ";Z:") {
      if (after_layer_change)
        if (auto z = parse_number(l.substr(3))) st.layer_z_mm.push_back(*z);
      after_layer_change = false;
      continue;
    }
    if (l.substr(0, 2) != "; ") continue;
    if (st.engine_version.empty() && l.substr(0, 15) == "; generated by ") {
      std::string_view v = l.substr(15);
      v = v.substr(0, v.find(" on "));
      st.engine_version = std::string(v);
    } else if (auto v1 = comment_value(l, "filament used [mm]")) {
      st.filament_mm = parse_number(*v1);
    } else if (auto v2 = comment_value(l, "filament used [cm3]")) {
      st.filament_cm3 = parse_number(*v2);
    } else if (auto v3 = comment_value(l, "total filament used [g]")) {
      st.filament_g = parse_number(*v3);
    } else if (auto v4 = comment_value(l, "filament used [g]")) {
      if (!st.filament_g) st.filament_g = parse_number(*v4);
    } else if (auto v5 = comment_value(l, "estimated printing time (normal mode)")) {
      st.estimated_time_s = parse_engine_duration(*v5);
    } else if (auto v6 = comment_value(l, "estimated printing time (silent mode)")) {
      st.estimated_time_silent_s = parse_engine_duration(*v6);
    }
  }
  return st;
}

SliceResult slice(const fs::path& model, const SlicerSettings& s, const SliceOptions& o) {
  const auto t0 = Clock::now();
  const std::string config = prusa_slicer_config(s);  // validates the settings
  if (!(o.timeout_s > 0) || !std::isfinite(o.timeout_s))
    throw UserError("SliceOptions.timeout_s", 0, "must be a positive number of seconds");
  const fs::path engine = resolve_engine(o);
  const std::string name = model.string();

  // The model: ours to read first, so a bad file or an oversized part is named clearly.
  std::error_code ec;
  if (!fs::is_regular_file(model, ec)) throw SliceError(SliceErrorKind::BadModel, name + ": no such model file");
  LoadResult loaded;
  try {
    loaded = load_mesh(model);
  } catch (const UserError& e) {
    throw SliceError(SliceErrorKind::BadModel, std::string("bad model: ") + e.what());
  }
  if (o.up == UpAxis::Y)
    for (Vec3& v : loaded.mesh.vertices) v = Vec3{v.x, -v.z, v.y};  // +90° about X: +Y becomes +Z
  SliceResult r;
  r.engine = engine;
  r.model_bbox = bounding_box(loaded.mesh);
  const Vec3 size = r.model_bbox.size();
  if (o.check_fit) {
    constexpr double eps = 1e-6;
    const bool footprint_ok = s.bed_shape == BedShape::Rectangle ? size.x <= s.bed_x_mm + eps && size.y <= s.bed_y_mm + eps
                                                                  : std::hypot(size.x, size.y) <= s.bed_x_mm + eps;
    if (!footprint_ok || size.z > s.max_height_mm + eps) {
      const std::string bed = s.bed_shape == BedShape::Rectangle ? mm(s.bed_x_mm) + " x " + mm(s.bed_y_mm)
                                                                 : "diameter " + mm(s.bed_x_mm);
      throw SliceError(SliceErrorKind::TooLarge, name + ": the model (" + mm(size.x) + " x " + mm(size.y) + " x " + mm(size.z) +
                                                     " mm) is larger than the printer: bed " + bed + " mm, height " +
                                                     mm(s.max_height_mm) + " mm");
    }
  }

  WorkDir work;
  const fs::path ini = work.path() / "config.ini";
  const fs::path out = work.path() / "out.gcode";
  const fs::path datadir = work.path() / "engine-data";
  fs::create_directories(datadir);
  write_file_atomically(ini, config);
  fs::path input = fs::absolute(model);
  const MeshFormat fmt = loaded.format;
  if ((fmt != MeshFormat::Stl && fmt != MeshFormat::ThreeMf) || o.up != UpAxis::Z) {
    // PrusaSlicer reads STL, 3MF, OBJ and AMF; ours are converted so units stay ours,
    // and a turned model is handed over as turned.
    input = work.path() / "model.3mf";
    write_file_atomically(input, write_3mf(loaded.mesh));
    if (fmt != MeshFormat::Stl && fmt != MeshFormat::ThreeMf) r.diagnostics.push_back("converted " + name + " to 3MF for the engine");
    if (o.up == UpAxis::Y) r.diagnostics.push_back("turned +90 degrees about X (Y up)");
  }

  // Run ----------------------------------------------------------------------------------
  std::deque<std::string> tail;
  constexpr std::size_t kTailLines = 12;
  bool cancelled = false;
  bool engine_said_too_large = false, engine_said_bad_model = false, engine_said_empty_first_layer = false;
  double last_fraction = 0;
  SubprocessOptions so;
  so.timeout_s = o.timeout_s;
  so.working_dir = work.path();
  so.unset_env = {"DISPLAY", "WAYLAND_DISPLAY"};  // headless: never a window
  so.on_line = [&](std::string_view line, bool) {
    if (is_noise(line)) return;
    if (contains(line, "could not fit on the bed")) engine_said_too_large = true;
    if (contains(line, "Loading of a model file failed") || contains(line, "No such file") || contains(line, "stl_open"))
      engine_said_bad_model = true;
    if (contains(line, "no extrusions in the first layer")) engine_said_empty_first_layer = true;
    if (contains(line, "] [warning]")) r.engine_warnings.emplace_back(line);
    tail.emplace_back(line);
    if (tail.size() > kTailLines) tail.pop_front();
    // Progress lines: "NN => stage".
    const auto arrow = line.find(" => ");
    if (arrow != std::string_view::npos && arrow > 0 && arrow <= 3) {
      int pct = 0;
      const auto pr = std::from_chars(line.data(), line.data() + arrow, pct);
      if (pr.ec == std::errc() && pr.ptr == line.data() + arrow && pct >= 0 && pct <= 100) {
        last_fraction = std::max(last_fraction, pct / 100.0);
        if (o.progress && !o.progress(line.substr(arrow + 4), last_fraction)) cancelled = true;
      }
    }
  };
  so.keep_going = [&] { return !cancelled && !(o.cancel && o.cancel->load()); };
  const std::vector<std::string> argv = {engine.string(), "--loglevel", "2",   "--datadir", datadir.string(),  "--export-gcode",
                                         "--load",        ini.string(), "-o",  out.string(), input.string()};
  if (o.progress && !o.progress("starting PrusaSlicer", 0)) throw Cancelled();
  const SubprocessResult run = run_subprocess(argv, so);
  const std::vector<std::string> tail_v(tail.begin(), tail.end());
  const std::string t = joined_tail(tail_v);

  switch (run.end) {
    case SubprocessEnd::SpawnFailed:
      if (run.spawn_errno == ENOENT)
        throw SliceError(SliceErrorKind::EngineMissing, "PrusaSlicer not found at " + engine.string() + ": " + kInstallHint);
      throw SliceError(SliceErrorKind::EngineFailed, "cannot run " + engine.string() + ": " + std::strerror(run.spawn_errno));
    case SubprocessEnd::Cancelled:
      throw Cancelled();
    case SubprocessEnd::TimedOut: {
      throw SliceError(SliceErrorKind::Timeout, "PrusaSlicer took longer than the timeout of " + num(o.timeout_s) + " s slicing " +
                                                     name + " and was stopped" + (t.empty() ? "" : "; its last output:" + t),
                       tail_v);
    }
    case SubprocessEnd::Signalled:
      if (engine_said_too_large)
        throw SliceError(SliceErrorKind::TooLarge, name + ": PrusaSlicer says the objects could not fit on the bed (" +
                                                       mm(s.bed_x_mm) + " x " + mm(s.bed_y_mm) + " mm)", tail_v);
      throw SliceError(SliceErrorKind::Crashed, "PrusaSlicer crashed (" + signal_name(run.signal) + ") slicing " + name +
                                                    (t.empty() ? std::string(" with no output") : "; its last output:" + t),
                       tail_v);
    case SubprocessEnd::Exited:
      break;
  }
  if (run.exit_code != 0) {
    if (engine_said_too_large)
      throw SliceError(SliceErrorKind::TooLarge, name + ": PrusaSlicer says the objects could not fit on the bed (" + mm(s.bed_x_mm) +
                                                     " x " + mm(s.bed_y_mm) + " mm)", tail_v);
    if (engine_said_empty_first_layer)
      throw SliceError(SliceErrorKind::BadModel, name + ": nothing of the model lies on the bed in the first layer (PrusaSlicer: " +
                                                     "no extrusions in the first layer); it needs a flat face down" +
                                                     (o.up == UpAxis::Z ? " (is it a Y-up model? slice it with up = Y)" : ""),
                       tail_v);
    if (engine_said_bad_model)
      throw SliceError(SliceErrorKind::BadModel, name + ": PrusaSlicer could not read the model" + (t.empty() ? "" : ":" + t), tail_v);
    throw SliceError(SliceErrorKind::EngineFailed, "PrusaSlicer failed (exit status " + std::to_string(run.exit_code) + ") slicing " +
                                                       name + (t.empty() ? std::string(" with no output") : "; its last output:" + t),
                     tail_v);
  }
  if (!fs::is_regular_file(out, ec) || fs::file_size(out, ec) == 0)
    throw SliceError(SliceErrorKind::EngineFailed,
                     "PrusaSlicer exited normally but wrote no G-code for " + name + (t.empty() ? "" : "; its last output:" + t), tail_v);

  // Read back ------------------------------------------------------------------------------
  const GcodeStats st = read_gcode_stats(out);
  r.engine_version = st.engine_version;
  r.layer_count = st.layer_count;
  r.layer_z_mm = st.layer_z_mm;
  r.gcode_lines = st.lines;
  r.estimated_time_silent_s = st.estimated_time_silent_s;
  if (st.estimated_time_s) r.estimated_time_s = *st.estimated_time_s;
  else r.diagnostics.push_back("the G-code has no estimated printing time comment");
  if (st.filament_mm) r.filament_mm = *st.filament_mm;
  else r.diagnostics.push_back("the G-code has no filament length comment");
  if (st.filament_cm3) r.filament_cm3 = *st.filament_cm3;
  if (st.filament_g) r.filament_g = *st.filament_g;
  if (st.layer_count == 0) r.diagnostics.push_back("the G-code has no ;LAYER_CHANGE comments");
  if (st.engine_version.rfind("PrusaSlicer", 0) != 0)
    r.diagnostics.push_back("the G-code header does not name PrusaSlicer (" + st.engine_version + ")");

  r.gcode = o.output.empty() ? fs::path(model).replace_extension(".gcode") : o.output;
  deliver(out, r.gcode);
  if (o.progress) o.progress("done", 1.0);
  r.time_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return r;
}

}  // namespace coverit
