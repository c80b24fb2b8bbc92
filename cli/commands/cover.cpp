// coverit cover MESH|project.json --material NAME --out DIR: the whole job for one
// material — charts, flattened patches on the roll (SVG, PDF, DXF), the print offset
// inward by the material thickness (3MF, STL), the guides (guide.glb, assembly.pdf),
// project.json and report.json.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands/commands.hpp"
#include "cli/project_input.hpp"
#include "core/common/error.hpp"
#include "core/print/stand_up.hpp"
#include "core/export/drawing.hpp"
#include "core/project/pipeline.hpp"
#include "core/segment/preview.hpp"

namespace coverit::cli {
namespace {

namespace fs = std::filesystem;

struct CoverArgs {
  std::string input;
  std::string out;
  std::string material;
  std::string up;  // --up AXIS
  double allowance_mm = 0;
  double sheet_width_mm = 500;
  double nest_seconds = 5;
  double spacing_mm = 2;
  double glue_mm = 0;
  double voxel_mm = 0;
  double groove_width_mm = 0.8;
  double groove_depth_mm = 0.6;
  int resegment_rounds = 3;
  bool no_print = false;
  bool no_guide = false;
  std::string page = "a4";
  bool json = false;
  MeshInputOptions mesh;
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json report_json(const CoverResult& r, const LoadResult& loaded, const std::string& file,
                           const CoverArgs& a, double total_ms) {
  using nlohmann::json;
  const Mesh& mesh = loaded.mesh;
  const Vec3 size = bounding_box(mesh).size();
  json j;
  j["input"] = {{"file", file},
                {"faces", mesh.num_faces()},
                {"vertices", mesh.num_vertices()},
                {"size_mm", {size.x, size.y, size.z}}};
  j["material"] = {{"name", r.material.name},
                   {"dev_tolerance", r.material.dev_tolerance},
                   {"stretch_limit", r.material.stretch_limit},
                   {"thickness_mm", r.material.thickness_mm},
                   {"grain", to_string(r.material.grain)},
                   {"one_sided", r.material.one_sided}};
  j["segmentation"] = {{"charts", r.segmentation.charts.size()},
                       {"area_weighted_dev_error", r.segmentation.area_weighted_dev_error}};
  json charts = json::array();
  for (const Patch& p : r.flattening.patches)
    charts.push_back({{"id", p.id},
                      {"source_chart", p.source_chart},
                      {"faces", p.faces.size()},
                      {"area_mm2", p.distortion.area_3d},
                      {"flat_area_mm2", p.distortion.area_2d},
                      {"l2_stretch", p.distortion.l2_stretch},
                      {"linf_stretch", p.distortion.linf_stretch},
                      {"flipped_triangles", p.distortion.flipped},
                      {"self_overlap", p.self_overlap},
                      {"boundary_loops", p.boundary_loops}});
  j["charts"] = charts;
  const Resegmentation& rs = r.resegmentation;
  j["resegmentation"] = {{"rounds", rs.rounds},
                         {"seam_edges", rs.seam_edges},
                         {"patches_before", rs.patches_before},
                         {"splits_before", rs.splits_before},
                         {"patches", rs.patches_after},
                         {"splits", rs.splits_after},
                         {"accepted", rs.accepted}};
  j["seams"] = {{"count", r.flattening.seams.size()}, {"max_length_mismatch", r.flattening.max_length_mismatch}};
  // Nested layouts run along x (the roll's length); the shelf layout along y.
  const double roll_width = r.nesting ? r.layout.drawing.height_mm : r.layout.drawing.width_mm;
  const double roll_length = r.nesting ? r.layout.drawing.width_mm : r.layout.drawing.height_mm;
  j["layout"] = {{"sheets",
                  json::array({{{"width_mm", roll_width},
                                {"length_mm", roll_length},
                                {"utilization", r.layout_utilization}}})},
                 {"overlaps", r.nesting ? r.nesting->overlaps : 0},
                 {"valid", r.nesting ? r.nesting->valid : true},
                 {"method", r.nesting ? "nest" : "shelf"},
                 {"allowance_mm", a.allowance_mm}};
  if (r.nesting) {
    // Grain: the rotations the patches were laid at, and whether each is one the material
    // allows (checked here against the material, not taken from the nester).
    std::vector<double> used;
    bool honoured = true;
    for (const nest::Placement& p : r.nesting->layout.placements) {
      if (p.item >= r.outlines.size()) continue;  // the calibration square
      double rot = std::fmod(p.rotation_deg, 360.0);
      if (rot < 0) rot += 360;
      if (std::abs(rot - 360) < 1e-9) rot = 0;
      if (std::none_of(used.begin(), used.end(), [&](double u) { return std::abs(u - rot) < 1e-9; })) used.push_back(rot);
      if (!r.material.any_rotation() &&
          std::none_of(r.material.grain_rotations_deg.begin(), r.material.grain_rotations_deg.end(), [&](double g) {
            double d = std::fmod(std::abs(g - rot), 360.0);
            return std::min(d, 360 - d) < 1e-6;
          }))
        honoured = false;
      if (p.mirrored && !r.material.mirror_allowed()) honoured = false;
    }
    std::sort(used.begin(), used.end());
    j["layout"]["grain"] = to_string(r.material.grain);
    j["layout"]["allowed_rotations_deg"] =
        r.material.any_rotation() ? json("any") : json(r.material.grain_rotations_deg);
    j["layout"]["rotations_deg"] = used;
    j["layout"]["grain_honoured"] = honoured;
  }
  if (r.print) {
    const OffsetResult& p = *r.print;
    const EtchResult* g = r.grooves ? &*r.grooves : nullptr;
    const MeshReport& rep = g ? g->report : p.report;
    auto measured = [&](double v) { return g && g->measured.measured > 0 ? json(v) : json(nullptr); };
    j["print"] = {{"faces", r.print_mesh()->num_faces()},
                  {"closed", rep.closed},
                  {"manifold", rep.manifold},
                  {"consistently_oriented", rep.consistently_oriented},
                  {"self_intersections", rep.self_intersections.value_or(0)},
                  {"groove_width_mm", measured(g ? g->measured.width_median_mm : 0)},
                  {"groove_depth_mm", measured(g ? g->measured.depth_median_mm : 0)},
                  {"offset_mm", p.thickness_mm},
                  {"offset_deviation_max_mm", p.deviation.max_abs_mm},
                  {"offset_deviation_p99_mm", p.deviation.p99_abs_mm},
                  {"thin_regions", p.thin_regions.size()}};
    if (g) {
      j["print"]["grooves"] = {{"requested_width_mm", g->width_mm},
                               {"requested_depth_mm", g->depth_mm},
                               {"seam_length_mm", g->seam_length_mm},
                               {"sections", g->measured.sections},
                               {"measured_sections", g->measured.measured},
                               {"width_p05_mm", g->measured.width_p05_mm},
                               {"width_p95_mm", g->measured.width_p95_mm},
                               {"depth_p05_mm", g->measured.depth_p05_mm},
                               {"depth_p95_mm", g->measured.depth_p95_mm},
                               {"within_10pct", g->measured.within_10pct},
                               {"reduced_vertices", g->reduced_vertices},
                               {"groove_vertices", g->groove_vertices}};
    } else {
      j["print"]["grooves"] = nullptr;
    }
  } else {
    j["print"] = nullptr;
  }
  if (r.guide) {
    j["guide"] = {{"patches", r.guide->colour.size()},
                  {"min_adjacent_delta_e", r.guide->min_adjacent_delta_e},
                  {"assembly_steps", r.guide->steps.size()}};
  } else {
    j["guide"] = nullptr;
  }
  j["diagnostics"] = r.diagnostics;
  j["timings_ms"] = {{"load", loaded.read_ms},
                     {"segment", r.timings.segment_ms},
                     {"flatten", r.timings.flatten_ms},
                     {"nest", r.timings.layout_ms},
                     {"print", r.timings.print_ms},
                     {"grooves", r.timings.groove_ms},
                     {"guide", r.timings.guide_ms},
                     {"total", total_ms}};
  return j;
}

void run_cover_command(const CoverArgs& a, const GlobalOptions& g) {
  const auto t0 = std::chrono::steady_clock::now();
  ProjectInput in = project_for_input(a.input, a.mesh);
  Project& project = in.project;
  const fs::path& mesh_path = in.mesh_path;
  const MeshInputOptions& mesh_opts = in.mesh;
  if (!a.material.empty()) project.material = a.material;
  if (!a.up.empty()) {
    if (!parse_up_direction(a.up)) throw UserError("--up", 0, "'" + a.up + "' is not +x, -x, +y, -y, +z or -z");
    project.up = to_string(*parse_up_direction(a.up));
  }
  const PdfOptions pdf = pdf_page(a.page);  // checks --page before the long stages

  const LoadResult loaded = load_for_cli(mesh_path.string(), mesh_opts, g);
  CoverOptions co;
  co.allowance_mm = a.allowance_mm;
  co.sheet_width_mm = a.sheet_width_mm;
  co.nest_seconds = a.nest_seconds;
  co.spacing_mm = a.spacing_mm;
  co.glue_mm = a.glue_mm;
  co.offset_voxel_mm = a.voxel_mm;
  if (!(a.groove_width_mm > 0) || !std::isfinite(a.groove_width_mm))
    throw UserError("--groove-width-mm", 0, "must be a positive number of millimetres");
  if (!(a.groove_depth_mm >= 0) || !std::isfinite(a.groove_depth_mm))
    throw UserError("--groove-depth-mm", 0, "must be ≥ 0 mm (0 = no grooves)");
  co.groove_width_mm = a.groove_width_mm;
  co.groove_depth_mm = a.groove_depth_mm;
  co.resegment_rounds = a.resegment_rounds;
  co.make_print = !a.no_print;
  co.make_guide = !a.no_guide;
  if (g.verbose)
    co.progress = [](std::string_view stage, double f) {
      if (f == 0) std::cerr << "cover: " << stage << "\n";
      return true;
    };
  const CoverResult r = run_cover(loaded.mesh, project, co);

  const fs::path out(a.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw UserError(a.out, 0, "cannot create the folder: " + ec.message());
  save_project(project, out / "project.json");
  write_file_atomically(out / "face_charts.txt", write_face_charts(r.segmentation.chart_of_face));
  write_file_atomically(out / "segments.ply", write_chart_preview_ply(loaded.mesh, r.segmentation.chart_of_face));
  write_file_atomically(out / "layout.svg", write_svg(r.layout.drawing));
  write_file_atomically(out / "layout.dxf", write_dxf(r.layout.drawing));
  write_file_atomically(out / "layout.pdf", write_pdf(r.layout.drawing, pdf));
  if (const Mesh* print = r.print_mesh(); print && !print->faces.empty()) {
    // Standing on the bed: the project's up axis as +Z, lowest point at z = 0.
    const Mesh standing = stand_up(*print, parse_up_direction(project.up.empty() ? "+z" : project.up).value());
    save_mesh(standing, out / "print.3mf");
    save_mesh(standing, out / "print.stl");
  }
  if (r.guide) {
    GuideFileOptions gfo;
    gfo.page = a.page;
    write_guide_files(loaded.mesh, r.flattening, *r.guide, out, gfo);
  }
  const nlohmann::json report = report_json(r, loaded, mesh_path.string(), a, ms_since(t0));
  write_file_atomically(out / "report.json", report.dump(2) + "\n");
  for (const std::string& d : r.diagnostics) std::cerr << "cover: " << d << "\n";
  if (a.json) {
    std::cout << report.dump(2) << "\n";
  } else {
    std::cout << "wrote " << out.string() << ": " << r.flattening.patches.size() << " patches from "
              << r.segmentation.charts.size() << " charts, worst seam mismatch "
              << r.flattening.max_length_mismatch * 100 << " %, roll " << (r.nesting ? r.layout.drawing.height_mm : r.layout.drawing.width_mm) << " mm wide, "
              << (r.nesting ? r.layout.drawing.width_mm : r.layout.drawing.height_mm) << " mm used (" << r.layout_utilization * 100 << " % used)"
              << (r.print ? ", print offset " + std::to_string(r.print->thickness_mm) + " mm" : std::string(", no print"))
              << (r.grooves && r.grooves->measured.measured > 0
                      ? ", grooves " + std::to_string(r.grooves->measured.width_median_mm) + " x " +
                            std::to_string(r.grooves->measured.depth_median_mm) + " mm"
                      : std::string())
              << "\n";
  }
}

}  // namespace

void register_cover(CLI::App& app, GlobalOptions& g) {
  auto args = std::make_shared<CoverArgs>();
  CLI::App* sub = app.add_subcommand("cover", "The whole job: patches, layout, print and report for one material");
  sub->add_option("INPUT", args->input, "Mesh file or project.json")->required();
  sub->add_option("--out", args->out, "Output folder")->required();
  sub->add_option("--material", args->material, "Material preset name or .xml file (default: the project's, felt)");
  sub->add_option("--up", args->up, "The model's up axis (+x -x +y -y +z -z; default the project's, else +z): the print is written standing on it")
      ->type_name("AXIS");
  sub->add_option("--allowance-mm", args->allowance_mm, "Seam allowance around each patch, mm")->capture_default_str();
  sub->add_option("--sheet-width-mm", args->sheet_width_mm, "Roll width, mm")->capture_default_str();
  sub->add_option("--nest-seconds", args->nest_seconds, "Nesting time budget on 2 threads, s (default 5; 0 = shelf layout, no nesting)")
      ->capture_default_str();
  sub->add_option("--spacing-mm", args->spacing_mm, "Gap between nested patches, mm")->capture_default_str();
  sub->add_option("--glue-mm", args->glue_mm, "Glue thickness added to the material's for the print offset, mm")
      ->capture_default_str();
  sub->add_option("--voxel-mm", args->voxel_mm, "Offset grid spacing, mm (0 = automatic)")->capture_default_str();
  sub->add_option("--groove-width-mm", args->groove_width_mm, "Width of the grooves etched along the seams on the print, mm")
      ->capture_default_str();
  sub->add_option("--groove-depth-mm", args->groove_depth_mm, "Depth of those grooves, mm (0 = no grooves)")
      ->capture_default_str();
  sub->add_option("--resegment-rounds", args->resegment_rounds,
                  "Rounds of re-segmenting with flattening's splits as hard seams (0 = never)")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
  sub->add_flag("--no-print", args->no_print, "Skip the print (inward offset)");
  sub->add_flag("--no-guide", args->no_guide, "Skip the guides (guide.glb, assembly.pdf)");
  sub->add_option("--page", args->page, "PDF page: a4 or letter")->capture_default_str();
  sub->add_flag("--json", args->json, "Print report.json to stdout");
  args->mesh.add_to(*sub);
  sub->callback([args, &g] { run_cover_command(*args, g); });
}

}  // namespace coverit::cli
