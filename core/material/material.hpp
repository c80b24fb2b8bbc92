#pragma once
// Cover materials (paper, vinyl, felt, fabric, leather, fur): what segmentation and
// flattening may ask of them. Presets live in firmware_profiles/materials/NAME.xml and are
// read strictly: an unknown or repeated element, a missing field or a bad value is a
// UserError naming the file and line.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace coverit {

enum class Grain {
  None,        ///< same in every direction (felt, paper, vinyl)
  Lengthwise,  ///< woven or leather grain: patches keep a direction
  Nap,         ///< fur pile: patches keep a direction and the pile runs one way
};
std::optional<Grain> parse_grain(std::string_view s);
std::string to_string(Grain g);

/// How a material is cut on one cutter family: `<cut family="..."/>` in the preset.
struct CutSettings {
  std::string family = "any";        ///< cutter protocol ("hpgl", "gpgl", "grbl") or "any"
  std::optional<double> speed;       ///< in that family's profile speed unit (clamped to the profile's range)
  std::optional<double> force;       ///< in the profile's force unit (clamped to the profile's range)
  int passes = 1;                    ///< times round each outline, [1, 20]
  double overcut_mm = 1.0;           ///< cut past the start of each closed outline, mm, [0, 20]
  std::string marking_tool = "pen";  ///< profile tool for markings and labels ("pen", "emboss", ...; "none": skip them)
  bool from_back = false;            ///< cut from the back: the layout is mirrored (fur)
};

struct Material {
  std::string name;
  std::string description;
  /// Largest F_dev = (N·n_f − cos θ)² a face may have against its chart's cone, unitless.
  double dev_tolerance = 0.01;
  /// Largest area-weighted Sander L2 stretch of a flattened patch the material forgives
  /// (1 = none): THE L2 limit of flattening (a patch above it is split). Unitless, [1, 2].
  double stretch_limit = 1.05;
  /// Largest Sander L∞ stretch anywhere on a flattened patch (1/σmin of 3D→2D), unitless,
  /// [1, 3]; ≥ stretch_limit.
  double max_linf_stretch = 1.25;
  double thickness_mm = 1.0;  ///< mm
  Grain grain = Grain::None;
  bool one_sided = false;     ///< has a right side (printed paper, vinyl, fur): patches may not be mirrored
  /// Default seam allowance (glue or sewing flap) added around each patch, mm, [0, 50].
  double seam_allowance_mm = 0.0;
  /// Rotations nesting may give a patch, degrees in [0, 360), relative to its grain
  /// direction; empty = any rotation (no grain). E.g. {0, 180} for woven grain, {0} for nap.
  std::vector<double> grain_rotations_deg;
  std::string file;           ///< where it was read from ("" when built in code)
  /// Cut settings per cutter family (optional `<cut>` elements, one per family).
  std::vector<CutSettings> cut;

  /// The settings for a cutter family: its own, else "any", else the defaults.
  CutSettings cut_settings(std::string_view family) const {
    for (const CutSettings& c : cut)
      if (c.family == family) return c;
    for (const CutSettings& c : cut)
      if (c.family == "any") return c;
    return {};
  }

  /// Same as stretch_limit (the name flattening uses).
  double max_l2_stretch() const { return stretch_limit; }
  /// Mirror images (cutting a patch from the back of the material) are allowed.
  bool mirror_allowed() const { return !one_sided; }
  /// Any rotation is allowed when nesting.
  bool any_rotation() const { return grain_rotations_deg.empty(); }
};
/// "any" → {}; "0,180" → {0, 180}. nullopt when malformed or out of [0, 360).
std::optional<std::vector<double>> parse_rotations(std::string_view s);
/// {} → "any"; {0, 180} → "0,180".
std::string rotations_to_string(const std::vector<double>& r);

/// Parses the XML of one preset; `file` names it in errors.
Material parse_material_xml(std::string_view xml, const std::string& file);
/// Reads and parses a preset file.
Material load_material(const std::filesystem::path& file);

/// Where presets are looked for: $COVERIT_MATERIALS_DIR if set, then the source tree's
/// firmware_profiles/materials.
std::vector<std::filesystem::path> material_dirs();
/// Names of the presets found (sorted).
std::vector<std::string> material_names();
/// The preset NAME (or a path to an .xml file). UserError listing the known names if none.
Material find_material(const std::string& name_or_path);

/// Per-field overrides (the CLI's --dev-tolerance etc., a project's material_overrides).
struct MaterialOverrides {
  std::optional<double> dev_tolerance;
  std::optional<double> stretch_limit;
  std::optional<double> thickness_mm;
  std::optional<Grain> grain;
  std::optional<bool> one_sided;
  std::optional<double> max_linf_stretch;
  std::optional<double> seam_allowance_mm;
  bool empty() const {
    return !dev_tolerance && !stretch_limit && !thickness_mm && !grain && !one_sided && !max_linf_stretch &&
           !seam_allowance_mm;
  }
};
/// Applies and checks the overrides (UserError naming `source` and the field).
Material apply_overrides(Material m, const MaterialOverrides& o, const std::string& source);

}  // namespace coverit
