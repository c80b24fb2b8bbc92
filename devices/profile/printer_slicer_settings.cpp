#include "devices/profile/printer_slicer_settings.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <string>

#include "core/common/error.hpp"

namespace coverit::devices {
namespace {

// True when a line of the G-code (comments stripped) is the command `cmd` ("M83").
bool has_command(const std::string& gcode, std::string_view cmd) {
  std::istringstream in(gcode);
  std::string line;
  while (std::getline(in, line)) {
    const auto semi = line.find(';');
    if (semi != std::string::npos) line.resize(semi);
    std::size_t b = 0;
    while (b < line.size() && std::isspace(static_cast<unsigned char>(line[b]))) ++b;
    std::size_t e = b;
    while (e < line.size() && !std::isspace(static_cast<unsigned char>(line[e]))) ++e;
    std::string word = line.substr(b, e - b);
    for (char& c : word) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (word == cmd) return true;
  }
  return false;
}

}  // namespace

const PrinterMaterial& printer_material(const PrinterProfile& printer, std::string_view name) {
  if (const PrinterMaterial* m = printer.find_material(name)) return *m;
  std::string known;
  for (const PrinterMaterial& m : printer.materials) known += (known.empty() ? "" : ", ") + m.name;
  throw UserError(printer.file, 0,
                  "printer '" + printer.id + "' has no material '" + std::string(name) + "' (it has: " + known + ")");
}

SlicerSettings slicer_settings(const PrinterProfile& p, const PrinterMaterial& m) {
  SlicerSettings s;
  s.bed_shape = p.bed.shape == BedShape::Circular ? coverit::BedShape::Circle : coverit::BedShape::Rectangle;
  s.bed_x_mm = p.bed.width_mm;
  s.bed_y_mm = p.bed.depth_mm;
  s.max_height_mm = p.bed.height_mm;
  s.nozzle_diameter_mm = p.extruder.nozzle_mm;
  s.filament_diameter_mm = p.extruder.filament_mm;
  const auto flavour = parse_firmware_flavour(p.firmware.flavour);
  if (!flavour) throw UserError(p.file, 0, "firmware flavour '" + p.firmware.flavour + "' is not one the slicer knows (marlin2, marlin, reprap)");
  s.flavour = *flavour;
  s.relative_e = has_command(p.start_gcode, "M83");
  s.start_gcode = p.start_gcode;
  s.end_gcode = p.end_gcode;

  s.layer_height_mm = m.layer_height_mm;
  s.first_layer_height_mm = m.first_layer_height_mm;
  s.perimeters = m.perimeters;
  s.top_layers = m.top_layers;
  s.bottom_layers = m.bottom_layers;
  s.infill_percent = m.infill_percent;
  const auto pattern = parse_infill_pattern(m.infill_pattern);
  if (!pattern) throw UserError(p.file, 0, "material '" + m.name + "': infill pattern '" + m.infill_pattern + "' is not one the slicer knows");
  s.infill_pattern = *pattern;
  std::string type = m.name;
  for (char& c : type) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  s.filament_type = type;
  // Typical densities (g/cm³) so that the engine reports grams; others keep PLA's.
  if (type == "PETG") s.filament_density_g_cm3 = 1.27;
  else if (type == "ABS" || type == "ASA") s.filament_density_g_cm3 = 1.05;
  else if (type == "TPU" || type == "FLEX") s.filament_density_g_cm3 = 1.21;
  s.nozzle_temp_c = m.nozzle_c;
  s.first_layer_nozzle_temp_c = m.first_layer_nozzle_c;
  s.bed_temp_c = m.bed_c;
  s.first_layer_bed_temp_c = m.first_layer_bed_c;
  s.fan_min_percent = s.fan_max_percent = static_cast<int>(m.fan_percent + 0.5);
  // The material's print speed drives walls and infill; the outer wall, top surfaces
  // and the first layer keep the engine's usual proportions of it.
  const double v = std::min(m.print_speed_mm_s, p.max_feed_mm_s);
  s.perimeter_speed_mm_s = v;
  s.infill_speed_mm_s = v;
  s.solid_infill_speed_mm_s = v;
  s.external_perimeter_speed_mm_s = 0.5 * v;
  s.top_solid_infill_speed_mm_s = 0.6 * v;
  s.first_layer_speed_mm_s = std::min(20.0, v);
  s.travel_speed_mm_s = std::min(150.0, p.max_feed_mm_s);
  return s;
}

}  // namespace coverit::devices
