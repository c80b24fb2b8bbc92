// coverit slice MODEL --out FILE.gcode: G-code from PrusaSlicer (core/print/slicer.hpp).
// Settings from a printer profile and one of its materials (--printer ID --material NAME,
// devices/profile/printer_slicer_settings.hpp), else the generic Marlin 2 defaults; the
// flags below override either.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli/commands/commands.hpp"
#include "core/common/error.hpp"
#include "core/print/slicer.hpp"
#include "devices/profile/printer_slicer_settings.hpp"

namespace coverit::cli {
namespace {

struct SliceArgs {
  std::string file, out, bed, engine;
  std::string printer, material = "pla", profiles;
  std::optional<double> layer_height, nozzle_temp, bed_temp;
  double timeout_s = 300;
  bool json = false;
  bool y_up = false;
};

// "X,Y" or "X,Y,Z" in mm.
std::vector<double> parse_bed(const std::string& s) {
  std::vector<double> v;
  std::string_view rest = s;
  while (true) {
    const auto comma = rest.find(',');
    const std::string_view part = rest.substr(0, comma);
    double d = 0;
    const auto r = std::from_chars(part.data(), part.data() + part.size(), d);
    if (part.empty() || r.ec != std::errc() || r.ptr != part.data() + part.size() || !(d > 0) || !std::isfinite(d))
      throw UserError("--bed", 0, "must be X,Y or X,Y,Z in mm, each a positive number (got '" + s + "')");
    v.push_back(d);
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  if (v.size() < 2 || v.size() > 3) throw UserError("--bed", 0, "must be X,Y or X,Y,Z in mm (got '" + s + "')");
  return v;
}

std::string duration(double s) {
  const long t = std::lround(s);
  char buf[64];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh %02ldm %02lds", t / 3600, t / 60 % 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%ldm %02lds", t / 60, t % 60);
  return buf;
}

void run_slice(const SliceArgs& a, const GlobalOptions& g) {
  SlicerSettings s;
  if (!a.printer.empty()) {
    const auto dir = a.profiles.empty() ? devices::default_printer_profile_dir() : std::filesystem::path(a.profiles);
    const devices::PrinterProfile p = devices::find_printer_profile(dir, a.printer);
    s = devices::slicer_settings(p, devices::printer_material(p, a.material));
  }
  if (a.layer_height) {
    if (!(*a.layer_height > 0) || !std::isfinite(*a.layer_height)) throw UserError("--layer-height", 0, "must be a positive number of mm");
    s.layer_height_mm = *a.layer_height;
  }
  if (a.nozzle_temp) {
    if (!(*a.nozzle_temp >= 0 && *a.nozzle_temp <= 500)) throw UserError("--nozzle-temp", 0, "must be 0 to 500 °C");
    s.nozzle_temp_c = s.first_layer_nozzle_temp_c = *a.nozzle_temp;
  }
  if (a.bed_temp) {
    if (!(*a.bed_temp >= 0 && *a.bed_temp <= 150)) throw UserError("--bed-temp", 0, "must be 0 to 150 °C");
    s.bed_temp_c = s.first_layer_bed_temp_c = *a.bed_temp;
  }
  if (!a.bed.empty()) {
    const auto b = parse_bed(a.bed);
    s.bed_x_mm = b[0];
    s.bed_y_mm = b[1];
    if (b.size() == 3) s.max_height_mm = b[2];
  }
  if (!(a.timeout_s > 0) || !std::isfinite(a.timeout_s)) throw UserError("--timeout", 0, "must be a positive number of seconds");
  SliceOptions o;
  o.engine = a.engine;
  o.timeout_s = a.timeout_s;
  o.output = a.out;
  o.up = a.y_up ? UpAxis::Y : UpAxis::Z;
  if (g.verbose) {
    o.progress = [](std::string_view stage, double f) {
      std::fprintf(stderr, "\r%-40s %3.0f%%", std::string(stage).substr(0, 40).c_str(), 100 * f);
      return true;
    };
  }
  SliceResult r;
  try {
    r = slice(a.file, s, o);
  } catch (const SliceError& e) {
    if (g.verbose) std::fprintf(stderr, "\n");
    const bool users = e.kind() == SliceErrorKind::EngineMissing || e.kind() == SliceErrorKind::BadModel ||
                       e.kind() == SliceErrorKind::TooLarge;
    if (a.json) std::cout << nlohmann::json{{"file", a.file}, {"error", to_string(e.kind())}, {"message", e.what()}}.dump(2) << "\n";
    std::cerr << "coverit: error: " << e.what() << "\n";
    throw CLI::RuntimeError(users ? kUserError : kDeviceFailure);
  }
  if (g.verbose) std::fprintf(stderr, "\n");

  if (a.json) {
    nlohmann::json j;
    j["file"] = a.file;
    j["out"] = r.gcode.string();
    j["engine"] = r.engine.string();
    j["engine_version"] = r.engine_version;
    j["estimated_time_s"] = r.estimated_time_s;
    j["filament_mm"] = r.filament_mm;
    j["filament_cm3"] = r.filament_cm3;
    j["filament_g"] = r.filament_g;
    j["layers"] = r.layer_count;
    j["first_layer_z_mm"] = r.layer_z_mm.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.layer_z_mm.front());
    j["top_z_mm"] = r.layer_z_mm.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.layer_z_mm.back());
    j["layer_height_mm"] = s.layer_height_mm;
    j["gcode_lines"] = r.gcode_lines;
    j["engine_warnings"] = r.engine_warnings;
    j["diagnostics"] = r.diagnostics;
    j["time_ms"] = r.time_ms;
    std::cout << j.dump(2) << "\n";
    return;
  }
  char line[256];
  std::cout << r.gcode.string() << ": " << a.file << " sliced by " << (r.engine_version.empty() ? "PrusaSlicer" : r.engine_version) << "\n";
  std::snprintf(line, sizeof line, "  layers                %zu (%.3g mm, top at %.3f mm)\n", r.layer_count, s.layer_height_mm,
                r.layer_z_mm.empty() ? 0.0 : r.layer_z_mm.back());
  std::cout << line;
  std::cout << "  estimated time        " << duration(r.estimated_time_s) << "\n";
  std::snprintf(line, sizeof line, "  filament              %.1f mm, %.2f cm3, %.2f g\n", r.filament_mm, r.filament_cm3, r.filament_g);
  std::cout << line;
  std::snprintf(line, sizeof line, "  time                  %.0f ms\n", r.time_ms);
  std::cout << line;
  for (const std::string& w : r.engine_warnings) std::cout << "  engine: " << w << "\n";
  for (const std::string& d : r.diagnostics) std::cout << "  note: " << d << "\n";
}

}  // namespace

void register_slice(CLI::App& app, GlobalOptions& g) {
  auto args = std::make_shared<SliceArgs>();
  CLI::App* sub = app.add_subcommand("slice", "Slice a model (3MF, STL) into G-code with PrusaSlicer (prusa-slicer, headless)");
  sub->add_option("MODEL", args->file, "Model to print (3MF or STL; OBJ/OFF/PLY are converted)")->required();
  sub->add_option("--out", args->out, "G-code file to write")->required();
  sub->add_option("--printer", args->printer, "Printer profile id (firmware_profiles/printers): bed, nozzle, start/end G-code")
      ->type_name("ID");
  sub->add_option("--material", args->material, "With --printer: the profile's material (default pla)")->type_name("NAME");
  sub->add_option("--profiles", args->profiles, "Folder of printer profiles (default: the shipped ones)")->type_name("DIR");
  sub->add_option("--layer-height", args->layer_height, "Layer height, mm (default 0.2)")->type_name("MM");
  sub->add_option("--nozzle-temp", args->nozzle_temp, "Nozzle temperature, °C, all layers (default 215 first, 210 then)")->type_name("C");
  sub->add_option("--bed-temp", args->bed_temp, "Bed temperature, °C, all layers (default 60)")->type_name("C");
  sub->add_option("--bed", args->bed, "Bed size X,Y[,Z] in mm (default 220,220,250)")->type_name("X,Y,Z");
  sub->add_option("--engine", args->engine, "PrusaSlicer executable (default: $COVERIT_PRUSA_SLICER, else prusa-slicer on PATH)")
      ->type_name("PATH");
  sub->add_option("--timeout", args->timeout_s, "Stop the engine after this many seconds (default 300)")->type_name("S");
  sub->add_flag("--y-up", args->y_up, "The model's +Y is up (OBJ convention, the bunny): stand it on the bed");
  sub->add_flag("--json", args->json, "Print one JSON object");
  sub->callback([args, &g] { run_slice(*args, g); });
}

}  // namespace coverit::cli
