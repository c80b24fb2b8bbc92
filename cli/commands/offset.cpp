// coverit offset MESH --mm T --out FILE: the print surface at distance T inside the model.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands/commands.hpp"
#include "core/common/error.hpp"
#include "core/print/offset.hpp"

namespace coverit::cli {
namespace {

struct OffsetArgs {
  std::string file, out;
  double mm = 0;
  double voxel_mm = 0;
  bool json = false;
  bool no_self_intersections = false;
  bool no_projection = false;
  MeshInputOptions mesh;
};

nlohmann::json vec(const Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }
nlohmann::json box(const BoundingBox& b) { return {{"min", vec(b.min)}, {"max", vec(b.max)}}; }

void run_offset(const OffsetArgs& a, const GlobalOptions& g) {
  if (!(a.mm > 0) || !std::isfinite(a.mm)) throw UserError("--mm", 0, "must be a positive number of millimetres");
  if (!(a.voxel_mm >= 0) || !std::isfinite(a.voxel_mm))
    throw UserError("--voxel-mm", 0, "must be 0 (automatic) or a positive number of millimetres");
  const LoadResult loaded = load_for_cli(a.file, a.mesh, g);
  OffsetOptions o;
  o.thickness_mm = a.mm;
  o.voxel_mm = a.voxel_mm;
  o.check_self_intersections = !a.no_self_intersections;
  o.project_vertices = !a.no_projection;
  if (g.verbose) {
    o.progress = [](std::string_view stage, double f) {
      std::fprintf(stderr, "\r%-28s %3.0f%%", std::string(stage).c_str(), 100 * f);
      return true;
    };
  }
  OffsetResult r;
  try {
    r = inward_offset(loaded.mesh, o);
  } catch (const UserError& e) {
    throw UserError(a.file, 0, e.what());
  }
  if (g.verbose) std::fprintf(stderr, "\n");
  if (r.mesh.faces.empty())
    throw UserError(a.file, 0, "nothing is left after an inward offset of " + std::to_string(a.mm) +
                                   " mm: the model is thinner than twice that everywhere");
  save_mesh(r.mesh, a.out);

  nlohmann::json j;
  j["file"] = a.file;
  j["out"] = a.out;
  j["offset_mm"] = r.thickness_mm;
  j["voxel_mm"] = r.voxel_mm;
  j["faces"] = r.mesh.faces.size();
  j["vertices"] = r.mesh.vertices.size();
  j["closed"] = r.report.closed;
  j["manifold"] = r.report.manifold;
  j["self_intersections"] = r.report.self_intersections ? nlohmann::json(*r.report.self_intersections) : nlohmann::json(nullptr);
  j["components"] = r.output_components;
  j["input_components"] = r.input_components;
  j["deviation"] = {{"samples", r.deviation.samples},
                    {"max_mm", r.deviation.max_abs_mm},
                    {"mean_mm", r.deviation.mean_abs_mm},
                    {"p99_mm", r.deviation.p99_abs_mm},
                    {"within_5pct", r.deviation.fraction_within_5pct}};
  j["vanished_or_split"] = nlohmann::json::array();
  for (const ComponentChange& c : r.vanished_or_split)
    j["vanished_or_split"].push_back({{"component", c.component}, {"faces", c.faces}, {"pieces", c.pieces}, {"bbox_mm", box(c.bbox)}});
  j["thin_regions"] = nlohmann::json::array();
  for (const ThinRegion& t : r.thin_regions)
    j["thin_regions"].push_back({{"centroid_mm", vec(t.centroid)},
                                 {"bbox_mm", box(t.bbox)},
                                 {"area_mm2", t.area_mm2},
                                 {"max_gap_mm", t.max_gap_mm}});
  j["diagnostics"] = r.diagnostics;
  j["timings_ms"] = {{"load", loaded.read_ms}, {"offset", r.time_ms}};
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    char line[256];
    std::cout << a.out << ": inward offset of " << a.file << " by " << a.mm << " mm\n";
    std::snprintf(line, sizeof line, "  faces                 %zu (grid %.3f mm)\n", r.mesh.faces.size(), r.voxel_mm);
    std::cout << line;
    std::cout << "  closed, manifold      " << (r.report.closed ? "yes" : "no") << ", " << (r.report.manifold ? "yes" : "no") << "\n";
    std::cout << "  self-intersections    "
              << (r.report.self_intersections ? std::to_string(*r.report.self_intersections) : std::string("not checked")) << "\n";
    std::snprintf(line, sizeof line, "  deviation from %.3g mm  max %.4f mm, 99%% within %.4f mm, %.1f%% within 5%%\n", a.mm,
                  r.deviation.max_abs_mm, r.deviation.p99_abs_mm, 100 * r.deviation.fraction_within_5pct);
    std::cout << line;
    std::cout << "  components            " << r.output_components << " (model: " << r.input_components << ")\n";
    std::snprintf(line, sizeof line, "  time                  %.0f ms\n", r.time_ms);
    std::cout << line;
    for (const std::string& d : r.diagnostics) std::cout << "  note: " << d << "\n";
  }
  if (!r.ok()) throw InternalError("the offset surface of " + a.file + " failed its check (written anyway to " + a.out + ")");
}

}  // namespace

void register_offset(CLI::App& app, GlobalOptions& g) {
  auto args = std::make_shared<OffsetArgs>();
  CLI::App* sub = app.add_subcommand("offset", "Offset a closed mesh inward by the material thickness (the print surface)");
  sub->add_option("MESH", args->file, "Closed mesh file (STL, OBJ, OFF, PLY, 3MF)")->required();
  sub->add_option("--mm", args->mm, "Offset distance T: material thickness plus glue, mm")->required()->type_name("T");
  sub->add_option("--out", args->out, "Output mesh; the format follows the extension (.stl, .3mf, ...)")->required();
  sub->add_option("--voxel-mm", args->voxel_mm, "Grid spacing, mm (default 0: automatic, T/2 bounded by the model size)");
  sub->add_flag("--json", args->json, "Print one JSON object");
  sub->add_flag("--no-self-intersections", args->no_self_intersections, "Skip the self-intersection check of the result");
  sub->add_flag("--no-projection", args->no_projection, "Keep the grid positions (no projection onto the exact distance)");
  args->mesh.add_to(*sub);
  sub->callback([args, &g] { run_offset(*args, g); });
}

}  // namespace coverit::cli
