#include "cli/cli_common.hpp"

#include <cstdio>
#include <iostream>

#include "core/common/error.hpp"

namespace coverit::cli {

void MeshInputOptions::add_to(CLI::App& app) {
  app.add_option("--unit", unit, "Unit of the file's numbers: mm, cm, m, inch (default: the file's own, else mm)");
  app.add_option("--size-mm", size_mm, "Scale uniformly so that the largest extent is H mm")->type_name("H");
  app.add_option("--format", format, "Mesh format: auto, stl, obj, off, ply, 3mf (default: from the extension)");
  app.add_option("--weld-mm", weld_mm, "STL: corners closer than this are one vertex, mm (default 1e-6)");
}

LoadOptions MeshInputOptions::to_load_options() const {
  LoadOptions o;
  if (!unit.empty()) {
    const auto u = parse_length_unit(unit);
    if (!u) throw UserError("--unit", 0, "unknown unit '" + unit + "' (use mm, cm, m or inch)");
    o.unit = u;
  }
  if (size_mm) {
    if (!(*size_mm > 0) || !std::isfinite(*size_mm))
      throw UserError("--size-mm", 0, "must be a positive number of millimetres");
    o.size_mm = size_mm;
  }
  const auto f = parse_mesh_format(format);
  if (!f) throw UserError("--format", 0, "unknown format '" + format + "' (use auto, stl, obj, off, ply or 3mf)");
  o.format = *f;
  if (!(weld_mm >= 0) || !std::isfinite(weld_mm)) throw UserError("--weld-mm", 0, "must be 0 or a positive number");
  o.stl_weld_tolerance_mm = weld_mm;
  return o;
}

LoadResult load_for_cli(const std::string& file, const MeshInputOptions& in, const GlobalOptions& g) {
  LoadResult r = load_mesh(file, in.to_load_options());
  for (const std::string& w : r.warnings) std::cerr << file << ": warning: " << w << "\n";
  if (g.verbose) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f", r.read_ms);  // C locale is never changed in coverit
    std::cerr << "loaded " << file << " (" << to_string(r.format) << "): " << r.mesh.num_faces() << " faces, "
              << r.mesh.num_vertices() << " vertices in " << buf << " ms\n";
  }
  return r;
}

}  // namespace coverit::cli
