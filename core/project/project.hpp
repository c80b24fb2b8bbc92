#pragma once
// The project file (project.json): which mesh, which material, and everything the user
// placed for segmentation (seeds, seams, smoothing regions, planes) with the weights and
// options. Saved and loaded losslessly; loading is strict: an unknown field, a wrong
// type or a bad value is a UserError naming the file and the field ("segment.seeds[2]").
#include <filesystem>
#include <optional>
#include <string>

#include "core/material/material.hpp"
#include "core/segment/segment.hpp"

namespace coverit {

struct Project {
  /// The mesh, as written in the file (relative paths are relative to the project file).
  std::string mesh_file;
  std::optional<double> size_mm;   ///< scale so that the largest extent is this, mm
  std::string unit;                ///< "" = the file's own, else mm|cm|m|inch
  /// The model's up axis (+x, -x, +y, -y, +z, -z); the print is written standing on the
  /// bed with this axis as +Z (core/print/stand_up.hpp). "" = +z.
  std::string up;
  std::string material = "felt";   ///< preset name or .xml path
  MaterialOverrides material_overrides;
  SegmentConstraints constraints;
  /// Weights and options; dev_tolerance is taken from the material (and its overrides).
  SegmentOptions segment;
};

std::string project_to_json(const Project& p);
/// `file` names the source in errors.
Project project_from_json(std::string_view json, const std::string& file);

void save_project(const Project& p, const std::filesystem::path& file);
Project load_project(const std::filesystem::path& file);

/// The mesh path resolved against the project file's folder.
std::filesystem::path resolve_mesh_path(const Project& p, const std::filesystem::path& project_file);

/// Segmentation options for a material: its tolerance, the rest at their defaults.
SegmentOptions segment_options_for(const Material& m, SegmentOptions base = {});

}  // namespace coverit
