#pragma once
// Reading and writing meshes: STL (ASCII and binary), OBJ, OFF, PLY (ASCII and binary),
// 3MF. Readers are pure functions of the file's bytes, so they are tested and fuzzed
// without files; load_mesh() adds the file, the format guess, units and scaling.
//
// Readers keep what the file says (faces may be degenerate, duplicated, non-manifold:
// validate() reports that). They refuse with a UserError naming the file, the line (text
// formats) or byte offset (binary formats), and the fault: truncated data, counts that
// disagree with the data, NaN/Inf coordinates, indices out of range, no faces at all.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/units.hpp"
#include "core/mesh/mesh.hpp"

namespace coverit {

enum class MeshFormat { Auto, Stl, Obj, Off, Ply, ThreeMf };

/// "stl", "obj", "off", "ply", "3mf"; nullopt otherwise.
std::optional<MeshFormat> parse_mesh_format(std::string_view s);
std::string to_string(MeshFormat f);
/// From the file name's extension (case-insensitive); Auto when unknown.
MeshFormat format_from_extension(const std::filesystem::path& p);

/// What a reader hands back: the mesh in file units and what it noticed.
struct MeshReadResult {
  Mesh mesh;
  std::vector<std::string> warnings;  ///< e.g. "OBJ groups ignored", "polygons triangulated"
  /// The unit the file itself declares (3MF does); nullopt when the format has none.
  std::optional<LengthUnit> declared_unit;
  std::size_t welded_vertices = 0;  ///< STL: corners merged into shared vertices
};

struct StlReadOptions {
  /// Corners of STL facets closer than this are the same vertex, in file units.
  /// 0 welds only bit-identical corners.
  double weld_tolerance = 1e-6;
};

// Format readers: `bytes` is the whole file, `name` is used in error messages.
MeshReadResult read_stl(std::string_view bytes, const std::string& name, const StlReadOptions& = {});
MeshReadResult read_obj(std::string_view bytes, const std::string& name);
MeshReadResult read_off(std::string_view bytes, const std::string& name);
MeshReadResult read_ply(std::string_view bytes, const std::string& name);
MeshReadResult read_3mf(std::string_view bytes, const std::string& name);

// Format writers: return the file's bytes. Numbers are written locale-independently,
// with enough digits to read back the same double.
std::string write_stl_binary(const Mesh& m, std::string_view header = "Cover-it");
std::string write_stl_ascii(const Mesh& m, std::string_view solid_name = "coverit");
std::string write_obj(const Mesh& m);
std::string write_off(const Mesh& m);
std::string write_ply_ascii(const Mesh& m);
std::string write_ply_binary(const Mesh& m);  ///< binary_little_endian, float32 coords
/// A 3MF package (zip) with one object, unit millimetre.
std::string write_3mf(const Mesh& m);

struct LoadOptions {
  /// Unit of the file's numbers; nullopt = what the file declares (3MF), else mm.
  std::optional<LengthUnit> unit;
  /// If set, scale uniformly so that the largest bounding-box extent is this, mm.
  std::optional<double> size_mm;
  /// Force a format instead of guessing from the extension and contents.
  MeshFormat format = MeshFormat::Auto;
  /// STL weld tolerance, mm (after unit conversion it is applied in file units).
  double stl_weld_tolerance_mm = 1e-6;
};

struct LoadResult {
  Mesh mesh;                          ///< mm
  MeshFormat format = MeshFormat::Auto;
  LengthUnit unit = LengthUnit::Millimetre;  ///< unit the numbers were read in
  double scale_applied = 1.0;         ///< file units → mm, including size_mm
  std::vector<std::string> warnings;
  std::size_t welded_vertices = 0;
  double read_ms = 0;                 ///< time to read the file and parse it
};

/// Reads a mesh file into millimetres. Throws UserError (naming the file) on any fault.
LoadResult load_mesh(const std::filesystem::path& path, const LoadOptions& = {});

struct SaveOptions {
  MeshFormat format = MeshFormat::Auto;  ///< Auto: from the extension
  bool binary = true;                    ///< STL and PLY: binary or ASCII
};

/// Writes atomically (temporary file, then rename). Throws UserError on I/O failure.
void save_mesh(const Mesh& m, const std::filesystem::path& path, const SaveOptions& = {});

/// Reads a whole file. Throws UserError naming the file when it cannot.
std::string read_file_bytes(const std::filesystem::path& path);
/// Writes a whole file atomically (temporary + rename).
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace coverit
