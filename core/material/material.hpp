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

struct Material {
  std::string name;
  std::string description;
  /// Largest F_dev = (N·n_f − cos θ)² a face may have against its chart's cone, unitless.
  double dev_tolerance = 0.01;
  /// Largest area-weighted L2 stretch of a flattened patch the material forgives (1 = none).
  double stretch_limit = 1.05;
  double thickness_mm = 1.0;  ///< mm
  Grain grain = Grain::None;
  bool one_sided = false;     ///< has a right side (printed paper, vinyl, fur)
  std::string file;           ///< where it was read from ("" when built in code)
};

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
  bool empty() const { return !dev_tolerance && !stretch_limit && !thickness_mm && !grain && !one_sided; }
};
/// Applies and checks the overrides (UserError naming `source` and the field).
Material apply_overrides(Material m, const MaterialOverrides& o, const std::string& source);

}  // namespace coverit
