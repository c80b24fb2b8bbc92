// coverit etch MESH --charts FILE --out PRINT: the print with grooves along the chart
// boundaries. The print is the inward offset of MESH by --offset-mm (computed here), or
// an existing print given with --print (then --offset-mm says how far inside MESH it lies).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli/commands/commands.hpp"
#include "core/common/error.hpp"
#include "core/flatten/charts_io.hpp"
#include "core/print/groove.hpp"
#include "core/print/offset.hpp"
#include "core/print/seams.hpp"

namespace coverit::cli {
namespace {

struct EtchArgs {
  std::string file, charts, out, print;
  double offset_mm = 1.5;
  double width_mm = 0.8;
  double depth_mm = 0.6;
  bool json = false;
  MeshInputOptions mesh;
};

void run_etch(const EtchArgs& a, const GlobalOptions& g) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(a.width_mm > 0) || !std::isfinite(a.width_mm)) throw UserError("--groove-width-mm", 0, "must be a positive number of millimetres");
  if (!(a.depth_mm > 0) || !std::isfinite(a.depth_mm)) throw UserError("--groove-depth-mm", 0, "must be a positive number of millimetres");
  if (!(a.offset_mm >= 0) || !std::isfinite(a.offset_mm)) throw UserError("--offset-mm", 0, "must be a number of millimetres ≥ 0");
  if (a.print.empty() && !(a.offset_mm > 0))
    throw UserError("--offset-mm", 0, "must be > 0 when the print is computed here (without --print)");
  const LoadResult loaded = load_for_cli(a.file, a.mesh, g);
  const std::vector<int> ids = read_chart_ids(read_file_bytes(a.charts), a.charts);
  if (ids.size() != loaded.mesh.faces.size())
    throw UserError(a.charts, 0, std::to_string(ids.size()) + " chart ids for the " + std::to_string(loaded.mesh.faces.size()) +
                                     " faces of " + a.file + ": there must be one id per face");
  std::vector<std::uint32_t> charts(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] < 0) throw UserError(a.charts, 0, "chart id of face " + std::to_string(i) + " is negative");
    charts[i] = static_cast<std::uint32_t>(ids[i]);
  }
  ProgressFn progress;
  if (g.verbose)
    progress = [](std::string_view stage, double f) {
      std::fprintf(stderr, "\r%-28s %3.0f%%", std::string(stage).c_str(), 100 * f);
      return true;
    };

  Mesh print;
  std::optional<OffsetResult> offset;
  if (!a.print.empty()) {
    LoadOptions lo;  // the print is in mm, as written
    print = load_mesh(a.print, lo).mesh;
  } else {
    OffsetOptions oo;
    oo.thickness_mm = a.offset_mm;
    oo.progress = progress;
    try {
      offset = inward_offset(loaded.mesh, oo);
    } catch (const UserError& e) {
      throw UserError(a.file, 0, e.what());
    }
    if (!offset->ok()) throw InternalError("the offset surface of " + a.file + " failed its check: no grooves etched");
    print = offset->mesh;
  }
  SeamTransferOptions so;
  so.offset_mm = a.offset_mm;
  so.progress = progress;
  const SeamTransferResult seams = transfer_seams(loaded.mesh, chart_seams(loaded.mesh, charts), print, so);
  EtchOptions eo;
  eo.width_mm = a.width_mm;
  eo.depth_mm = a.depth_mm;
  eo.progress = progress;
  EtchResult r;
  try {
    r = etch_grooves(print, seams.seams, eo);
  } catch (const UserError& e) {
    throw UserError(a.print.empty() ? a.file : a.print, 0, e.what());
  }
  if (g.verbose) std::fprintf(stderr, "\n");
  if (!r.ok()) throw InternalError("the etched print of " + a.file + " failed its check (closed, manifold, no self-intersections): not written");
  save_mesh(r.mesh, a.out);

  const double total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json j;
  j["file"] = a.file;
  j["out"] = a.out;
  j["faces"] = r.mesh.faces.size();
  j["closed"] = r.report.closed;
  j["manifold"] = r.report.manifold;
  j["consistently_oriented"] = r.report.consistently_oriented;
  j["self_intersections"] = r.report.self_intersections ? nlohmann::json(*r.report.self_intersections) : nlohmann::json(nullptr);
  j["offset_mm"] = a.offset_mm;
  j["seams"] = seams.seams.size();
  j["seam_length_mm"] = r.seam_length_mm;
  j["groove_width_mm"] = r.measured.measured > 0 ? nlohmann::json(r.measured.width_median_mm) : nlohmann::json(nullptr);
  j["groove_depth_mm"] = r.measured.measured > 0 ? nlohmann::json(r.measured.depth_median_mm) : nlohmann::json(nullptr);
  j["requested"] = {{"width_mm", r.width_mm}, {"depth_mm", r.depth_mm}};
  j["measured"] = {{"sections", r.measured.sections},
                   {"measured", r.measured.measured},
                   {"width_p05_mm", r.measured.width_p05_mm},
                   {"width_p95_mm", r.measured.width_p95_mm},
                   {"depth_p05_mm", r.measured.depth_p05_mm},
                   {"depth_p95_mm", r.measured.depth_p95_mm},
                   {"within_10pct", r.measured.within_10pct}};
  j["groove_vertices"] = r.groove_vertices;
  j["reduced_vertices"] = r.reduced_vertices;
  j["diagnostics"] = r.diagnostics;
  j["timings_ms"] = {{"load", loaded.read_ms},
                     {"offset", offset ? offset->time_ms : 0.0},
                     {"etch", r.time_ms},
                     {"total", total_ms}};
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    char line[256];
    std::cout << a.out << ": grooves along " << seams.seams.size() << " seams of " << a.file << "\n";
    std::snprintf(line, sizeof line, "  faces                 %zu\n", r.mesh.faces.size());
    std::cout << line;
    std::cout << "  closed, manifold      " << (r.report.closed ? "yes" : "no") << ", " << (r.report.manifold ? "yes" : "no") << "\n";
    std::cout << "  self-intersections    "
              << (r.report.self_intersections ? std::to_string(*r.report.self_intersections) : std::string("not checked")) << "\n";
    std::snprintf(line, sizeof line, "  groove (median)       %.3f mm wide, %.3f mm deep (requested %.3g x %.3g) at %zu sections\n",
                  r.measured.width_median_mm, r.measured.depth_median_mm, a.width_mm, a.depth_mm, r.measured.measured);
    std::cout << line;
    std::snprintf(line, sizeof line, "  time                  %.0f ms\n", total_ms);
    std::cout << line;
    for (const std::string& d : r.diagnostics) std::cout << "  note: " << d << "\n";
  }
}

}  // namespace

void register_etch(CLI::App& app, GlobalOptions& g) {
  auto args = std::make_shared<EtchArgs>();
  CLI::App* sub = app.add_subcommand("etch", "Etch grooves along the chart boundaries into the print");
  sub->add_option("MESH", args->file, "The segmented (original) mesh")->required();
  sub->add_option("--charts", args->charts, "Chart id per face of MESH (face_charts.txt of segment/cover)")->required();
  sub->add_option("--out", args->out, "Etched print; the format follows the extension (.3mf, .stl, ...)")->required();
  sub->add_option("--print", args->print, "An existing print (mm) instead of offsetting MESH here");
  sub->add_option("--offset-mm", args->offset_mm, "How far the print lies inside MESH (material + glue), mm")
      ->capture_default_str();
  sub->add_option("--groove-width-mm", args->width_mm, "Groove width, mm")->capture_default_str();
  sub->add_option("--groove-depth-mm", args->depth_mm, "Groove depth, mm")->capture_default_str();
  sub->add_flag("--json", args->json, "Print one JSON object");
  args->mesh.add_to(*sub);
  sub->callback([args, &g] { run_etch(*args, g); });
}

}  // namespace coverit::cli
