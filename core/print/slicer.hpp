#pragma once
// Slicing a model into G-code with a real engine: PrusaSlicer's command line
// (`prusa-slicer --export-gcode --load config.ini -o out.gcode model`), run headless as a
// subprocess. Cover-it writes the engine's config from SlicerSettings, checks the model
// against the bed first, reads the engine's progress from its output, and maps its
// failures to SliceError kinds; the estimated time, filament and layers are read back
// from the comments PrusaSlicer writes into the G-code. No home-made slicing.
// docs/print.md, "Slicing".
#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/common/error.hpp"
#include "core/common/progress.hpp"
#include "core/mesh/mesh.hpp"

namespace coverit {

enum class BedShape {
  Rectangle,  ///< bed_x_mm × bed_y_mm
  Circle,     ///< diameter bed_x_mm (deltas); origin is the centre unless set
};

/// G-code dialect the engine writes (PrusaSlicer's gcode_flavor).
enum class FirmwareFlavour {
  Marlin2,  ///< Marlin 2.x ("marlin2")
  Marlin,   ///< Marlin 1.x legacy ("marlin")
  RepRap,   ///< RepRap / Sprinter ("reprap")
};

/// PrusaSlicer's fill_pattern values used for sparse infill.
enum class InfillPattern {
  Rectilinear, Grid, Triangles, Stars, Cubic, Line, Concentric, Honeycomb, Gyroid,
  AdaptiveCubic, Lightning,
};

/// What the printer and the material ask of the slice. Plain values; every field has a
/// default (a generic 0.4 mm Marlin 2 printer with PLA on a 220 × 220 × 250 mm bed).
struct SlicerSettings {
  // Printer ----------------------------------------------------------------------------
  double bed_x_mm = 220;                 ///< bed width (X), mm; the diameter for a Circle bed
  double bed_y_mm = 220;                 ///< bed depth (Y), mm (ignored for a Circle bed)
  double max_height_mm = 250;            ///< printable height (Z), mm
  BedShape bed_shape = BedShape::Rectangle;
  /// Where G-code X0 Y0 is, measured from the bed's front-left corner, mm. nullopt: the
  /// corner itself for a rectangle, the centre for a circle.
  std::optional<std::pair<double, double>> origin_mm;
  double nozzle_diameter_mm = 0.4;       ///< mm
  double filament_diameter_mm = 1.75;    ///< mm
  FirmwareFlavour flavour = FirmwareFlavour::Marlin2;
  bool relative_e = false;               ///< M83 relative extrusion instead of absolute E
  double z_offset_mm = 0;                ///< added to every Z the engine writes, mm
  // Layers and shells ------------------------------------------------------------------
  double layer_height_mm = 0.2;          ///< mm, > 0 and ≤ nozzle_diameter_mm
  double first_layer_height_mm = 0.2;    ///< mm, > 0 and ≤ nozzle_diameter_mm
  int perimeters = 2;                    ///< wall loops, count
  int top_layers = 5;                    ///< solid top layers, count
  int bottom_layers = 4;                 ///< solid bottom layers, count
  double infill_percent = 15;            ///< sparse infill density, % (0–100)
  InfillPattern infill_pattern = InfillPattern::Gyroid;
  int skirts = 1;                        ///< skirt loops around the first layer, count
  double brim_width_mm = 0;              ///< mm; 0 = no brim
  bool supports = false;                 ///< generate support material
  // Material ---------------------------------------------------------------------------
  std::string filament_type = "PLA";     ///< PrusaSlicer filament_type (PLA, PETG, ABS, ...)
  double filament_density_g_cm3 = 1.24;  ///< g/cm³; lets the engine report grams
  double nozzle_temp_c = 210;            ///< °C after the first layer; 0 = no command
  double first_layer_nozzle_temp_c = 215;///< °C, first layer
  double bed_temp_c = 60;                ///< °C after the first layer; 0 = no command
  double first_layer_bed_temp_c = 60;    ///< °C, first layer
  double extrusion_multiplier = 1.0;     ///< flow factor, ratio (0.5–2)
  bool cooling = true;                   ///< engine's fan and slow-down logic
  int fan_min_percent = 100;             ///< %, part fan
  int fan_max_percent = 100;             ///< %, part fan
  int fan_off_first_layers = 1;          ///< layers without the fan, count
  // Retraction -------------------------------------------------------------------------
  double retract_length_mm = 0.8;        ///< filament pulled back on travel, mm
  double retract_speed_mm_s = 35;        ///< mm/s
  double retract_lift_mm = 0.2;          ///< Z hop on retraction, mm; 0 = none
  double retract_min_travel_mm = 1;      ///< shorter travels do not retract, mm
  // Speeds (mm/s) ----------------------------------------------------------------------
  double perimeter_speed_mm_s = 45;      ///< inner walls, mm/s
  double external_perimeter_speed_mm_s = 25;  ///< outer wall, mm/s
  double infill_speed_mm_s = 80;         ///< sparse infill, mm/s
  double solid_infill_speed_mm_s = 60;   ///< solid infill, mm/s
  double top_solid_infill_speed_mm_s = 40;  ///< top surfaces, mm/s
  double travel_speed_mm_s = 150;        ///< travel moves, mm/s
  double first_layer_speed_mm_s = 20;    ///< every move of the first layer, mm/s
  // Custom G-code (PrusaSlicer placeholders such as [first_layer_temperature] work) ----
  /// Inserted after the bed starts heating. Without M104/M109/M140/M190 in it the engine
  /// adds its own heat-up commands around it.
  std::string start_gcode = "G28 ; home all axes\nG1 Z5 F5000 ; lift nozzle\n";
  std::string end_gcode = "M104 S0 ; nozzle off\nM140 S0 ; bed off\nM107 ; fan off\nG1 X0 F3000\nM84 ; motors off\n";
  /// Raw engine options written after the ones above (key: PrusaSlicer's config key,
  /// [a-z0-9_]+; value: one line). For what this struct does not cover yet.
  std::vector<std::pair<std::string, std::string>> extra_engine_options;
};

/// Throws UserError naming the field ("SlicerSettings.layer_height_mm: ...") on a value
/// out of range; returns normally when the settings are usable.
void validate(const SlicerSettings& s);

/// The engine's config file for the settings (PrusaSlicer .ini: `key = value` lines,
/// G-code with "\n" escapes), numbers written locale-independently. Validates first.
std::string prusa_slicer_config(const SlicerSettings& s);

std::string to_string(FirmwareFlavour f);   ///< "marlin2", "marlin", "reprap"
std::string to_string(InfillPattern p);     ///< PrusaSlicer's names: "gyroid", ...
std::optional<FirmwareFlavour> parse_firmware_flavour(std::string_view s);
std::optional<InfillPattern> parse_infill_pattern(std::string_view s);

/// Which axis of the model file points up on the printer.
enum class UpAxis {
  Z,  ///< as written (STL/3MF convention)
  Y,  ///< +Y is up (OBJ/glTF convention, e.g. the Stanford bunny): turned +90° about X
};

struct SliceOptions {
  /// The engine's executable. Empty: $COVERIT_PRUSA_SLICER if set, else `prusa-slicer`
  /// on $PATH.
  std::filesystem::path engine;
  /// Wall-clock limit for the engine, seconds; on expiry its process group is killed.
  double timeout_s = 300;
  /// Where the G-code goes; empty = the model's path with the extension ".gcode". It is
  /// written only when slicing succeeded (never a partial file).
  std::filesystem::path output;
  /// Engine progress (its "NN => stage" lines) as fractions in [0,1]; returning false
  /// cancels (the engine is killed, Cancelled is thrown).
  ProgressFn progress;
  /// Set from another thread to cancel; checked every 20 ms.
  const std::atomic<bool>* cancel = nullptr;
  /// Check the model's size against the bed before running the engine.
  bool check_fit = true;
  /// The model's up axis; a Y-up model is rotated so that it stands on the bed.
  UpAxis up = UpAxis::Z;
};

struct SliceResult {
  std::filesystem::path gcode;        ///< the written G-code file
  std::filesystem::path engine;       ///< the executable that sliced
  std::string engine_version;         ///< from the G-code header, e.g. "PrusaSlicer 2.5.0"
  double estimated_time_s = 0;        ///< the engine's estimate (normal mode), s
  std::optional<double> estimated_time_silent_s;  ///< stealth-mode estimate when written, s
  double filament_mm = 0;             ///< filament length used, mm
  double filament_cm3 = 0;            ///< filament volume used, cm³
  double filament_g = 0;              ///< filament mass used, g (0 when density is 0)
  std::size_t layer_count = 0;        ///< ";LAYER_CHANGE" comments
  std::vector<double> layer_z_mm;     ///< Z of every layer (";Z:" comments), mm
  BoundingBox model_bbox;             ///< the model as loaded (and turned up), mm
  std::size_t gcode_lines = 0;        ///< lines in the G-code file
  std::vector<std::string> engine_warnings;  ///< the engine's "[warning]" lines
  std::vector<std::string> diagnostics;      ///< what we noticed
  double time_ms = 0;                 ///< whole call, ms
};

enum class SliceErrorKind {
  EngineMissing,  ///< no executable: says how to install PrusaSlicer
  BadModel,       ///< missing, unreadable or empty model, or nothing on the first layer
  TooLarge,       ///< the model does not fit on the bed or under the height
  Timeout,        ///< the engine ran past SliceOptions::timeout_s and was killed
  Crashed,        ///< the engine died by a signal
  EngineFailed,   ///< non-zero exit or no output; the message has its last stderr lines
};

std::string to_string(SliceErrorKind k);  ///< "engine-missing", "bad-model", ...

/// A slice that could not be made. what() is the whole story for a user: the model's
/// name, the cause, and for engine failures its last output lines.
class SliceError : public Error {
public:
  SliceError(SliceErrorKind kind, const std::string& message, std::vector<std::string> engine_tail = {})
      : Error(message), kind_(kind), engine_tail_(std::move(engine_tail)) {}
  SliceErrorKind kind() const noexcept { return kind_; }
  /// The engine's last output lines (stderr and stdout, noise removed).
  const std::vector<std::string>& engine_tail() const noexcept { return engine_tail_; }

private:
  SliceErrorKind kind_;
  std::vector<std::string> engine_tail_;
};

/// Slices `model` (3MF or STL; OBJ/OFF/PLY are converted to 3MF first) with PrusaSlicer.
/// Throws SliceError (see kinds), UserError for bad settings, Cancelled on cancel.
SliceResult slice(const std::filesystem::path& model, const SlicerSettings& s, const SliceOptions& o = {});

/// What a G-code file's PrusaSlicer comments say (estimates, filament, layers); the
/// fields of SliceResult it fills. Throws UserError if the file cannot be read.
struct GcodeStats {
  std::string engine_version;
  std::optional<double> estimated_time_s, estimated_time_silent_s;
  std::optional<double> filament_mm, filament_cm3, filament_g;
  std::size_t layer_count = 0;
  std::vector<double> layer_z_mm;
  std::size_t lines = 0;
};
GcodeStats read_gcode_stats(const std::filesystem::path& gcode);

/// "1d 2h 3m 4s", "13m 45s", "59s" → seconds; nullopt if it is not that form.
std::optional<double> parse_engine_duration(std::string_view s);

}  // namespace coverit
