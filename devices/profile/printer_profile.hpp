#pragma once
// 3D printer profiles: firmware_profiles/printers/*.xml read once into plain structs
// (schema: firmware_profiles/printers/README.md). Loading is as strict as the cutters'
// (devices/profile/cutter_profile.hpp): an unknown element or attribute, a missing
// required one, or a value out of range is a UserError "FILE:LINE:".
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace coverit::devices {

enum class BedShape { Rectangular, Circular };

struct PrinterBed {
  BedShape shape = BedShape::Rectangular;
  double width_mm = 0;   ///< X travel of the print area (circular: the diameter)
  double depth_mm = 0;   ///< Y travel (circular: the diameter)
  double height_mm = 0;  ///< Z travel
  double max_temp_c = 0; ///< highest bed target the firmware accepts (°C); 0: no heated bed
};

struct PrinterExtruder {
  double nozzle_mm = 0.4;      ///< nozzle diameter (mm)
  double filament_mm = 1.75;   ///< filament diameter (mm)
  double max_temp_c = 275;     ///< highest nozzle target (°C)
};

/// The serial line to the printer's USB-serial chip (8N1, no flow control).
struct PrinterSerial {
  int baud = 115200;       ///< 115200 or 250000 on the listed printers
  bool dtr_reset = true;   ///< opening the port resets the controller (Arduino-style DTR)
  double boot_s = 2;       ///< after a reset, seconds until the firmware answers (s)
};

/// A USB id the printer's USB-serial chip or board answers with (for detection and the
/// udev rules); a profile may list several (boards differ between batches).
struct PrinterUsbId {
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
};

/// What the firmware is built with (Configuration.h / Configuration_adv.h).
struct PrinterFirmware {
  std::string flavour = "marlin";    ///< G-code flavour (PrusaSlicer gcode_flavor: "marlin", "marlin2")
  int command_buffer = 4;            ///< BUFSIZE: commands parsed and waiting
  int rx_buffer_bytes = 128;         ///< RX_BUFFER_SIZE: bytes of the serial input ring
  int planner_blocks = 16;           ///< BLOCK_BUFFER_SIZE: moves planned ahead
  bool advanced_ok = false;          ///< ADVANCED_OK: "ok N P B" replies
  bool emergency_parser = false;     ///< EMERGENCY_PARSER: M112/M108/M410 act on arrival
  bool ok_after_resend = true;       ///< an "ok" follows every "Resend:" (Marlin 1.x, Prusa); Marlin 2.1 sends none
  double keepalive_s = 2;            ///< HOST_KEEPALIVE interval: "busy:" while a command runs long (s)
  std::vector<std::string> capabilities;  ///< M115 "Cap:" names the host expects (reported as missing otherwise)
};

/// Slicer settings of one material on this printer (PrusaSlicer terms; mm, °C, %).
struct PrinterMaterial {
  std::string name;                  ///< "pla", "petg", ...
  double layer_height_mm = 0.2;      ///< layer_height
  double first_layer_height_mm = 0.2;///< first_layer_height
  int perimeters = 2;                ///< perimeters (walls)
  int top_layers = 5;                ///< top_solid_layers
  int bottom_layers = 4;             ///< bottom_solid_layers
  double infill_percent = 15;        ///< fill_density (%)
  std::string infill_pattern = "gyroid";  ///< fill_pattern
  double nozzle_c = 215;             ///< temperature (°C)
  double first_layer_nozzle_c = 215; ///< first_layer_temperature (°C)
  double bed_c = 60;                 ///< bed_temperature (°C)
  double first_layer_bed_c = 60;     ///< first_layer_bed_temperature (°C)
  double fan_percent = 100;          ///< max_fan_speed (%)
  double print_speed_mm_s = 60;      ///< perimeter/infill speed (mm/s)
};

struct PrinterProfile {
  std::string id;      ///< file stem, the name users give (--printer ID)
  std::string file;    ///< where it was loaded from
  std::string vendor;
  std::string model;
  PrinterBed bed;
  PrinterExtruder extruder;
  PrinterSerial serial;
  std::vector<PrinterUsbId> usb;  ///< <usb vendor-id product-id/> elements (may be empty)
  PrinterFirmware firmware;
  double max_feed_mm_s = 200;  ///< fastest XY move the firmware allows (mm/s)
  std::string start_gcode;     ///< before the sliced print (PrusaSlicer placeholders kept as written)
  std::string end_gcode;       ///< after it
  std::vector<PrinterMaterial> materials;

  const PrinterMaterial* find_material(std::string_view name) const;
};

/// Reads one profile; throws UserError("FILE:LINE: what") on anything it does not accept.
PrinterProfile load_printer_profile(const std::filesystem::path& file);
/// Parses profile text (file names the source in errors).
PrinterProfile parse_printer_profile(std::string_view xml, const std::string& file);
/// Every *.xml in dir, sorted by id; throws on the first bad one.
std::vector<PrinterProfile> load_printer_profiles(const std::filesystem::path& dir);
/// The shipped folder: $COVERIT_PROFILES/printers if set, else the source tree's.
std::filesystem::path default_printer_profile_dir();
/// The profile with this id in dir (UserError listing the known ids if none).
PrinterProfile find_printer_profile(const std::filesystem::path& dir, std::string_view id);

}  // namespace coverit::devices
