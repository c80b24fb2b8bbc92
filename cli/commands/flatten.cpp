// coverit flatten MESH [--charts FILE] --out DIR: charts → true-scale patches (SVG, DXF,
// PDF) and report.json. Without --charts the mesh is segmented first (core/segment, with
// the material's developability tolerance). The charts file format is in
// core/flatten/charts_io.hpp and docs/cli.md.
#include <chrono>
#include <filesystem>
#include <optional>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands/commands.hpp"
#include "core/common/error.hpp"
#include "core/export/patch_layout.hpp"
#include "core/flatten/charts_io.hpp"
#include "core/flatten/flatten.hpp"
#include "core/flatten/outline.hpp"
#include "core/material/material.hpp"
#include "core/project/project.hpp"
#include "core/segment/segment.hpp"

namespace coverit::cli {
namespace {

struct FlattenArgs {
  std::string file;
  std::string charts;
  std::string out;
  std::string material = "felt";
  std::string page = "a4";
  std::optional<double> allowance_mm;  ///< default: the material's seam_allowance_mm
  double sheet_width_mm = 500;
  MeshInputOptions mesh;
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void write_text(const std::filesystem::path& p, const std::string& s) { write_file_atomically(p, s); }

void run_flatten(const FlattenArgs& a, const GlobalOptions& g) {
  const auto t_start = std::chrono::steady_clock::now();
  if (a.allowance_mm && !(*a.allowance_mm >= 0)) throw UserError("--allowance-mm", 0, "must be ≥ 0");
  FlattenOptions fo;
  fo.material = find_material(a.material);
  const double allowance_mm = a.allowance_mm ? *a.allowance_mm : fo.material.seam_allowance_mm;
  const PdfOptions pdf = pdf_page(a.page);
  LoadResult loaded = load_for_cli(a.file, a.mesh, g);
  nlohmann::json seg_report = nullptr;
  double segment_ms = 0;
  std::vector<int> ids;
  if (!a.charts.empty()) {
    ids = read_chart_ids(read_file_bytes(a.charts), a.charts);
  } else {
    const auto ts = std::chrono::steady_clock::now();
    const SegmentContext ctx = prepare_segmentation(loaded.mesh);
    const SegmentOptions so = segment_options_for(fo.material);
    const SegmentResult sr = segment(ctx, {}, so);
    segment_ms = ms_since(ts);
    ids.assign(sr.chart_of_face.begin(), sr.chart_of_face.end());
    seg_report = {{"charts", sr.charts.size()},
                  {"dev_tolerance", so.dev_tolerance},
                  {"area_weighted_dev_error", sr.area_weighted_dev_error},
                  {"diagnostics", sr.diagnostics}};
    if (g.verbose) std::cerr << "segmented into " << sr.charts.size() << " charts in " << segment_ms << " ms\n";
  }
  const Charts charts{loaded.mesh, std::move(ids)};
  check_charts(charts, a.charts.empty() ? std::string("segmentation") : a.charts);
  const auto t0 = std::chrono::steady_clock::now();
  const FlattenResult r = flatten(charts, fo);
  const double flatten_ms = ms_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  OutlineOptions oo;
  oo.seam_allowance_mm = allowance_mm;
  const std::vector<PatchOutline> outlines = patch_outlines(r, oo);
  GridLayoutOptions go;
  go.sheet_width_mm = a.sheet_width_mm;
  const GridLayout layout = grid_layout(outlines, go);
  std::filesystem::create_directories(a.out);
  const std::filesystem::path dir(a.out);
  write_text(dir / "patches.svg", write_svg(layout.drawing));
  write_text(dir / "patches.dxf", write_dxf(layout.drawing));
  write_text(dir / "patches.pdf", write_pdf(layout.drawing, pdf));
  const double export_ms = ms_since(t1);

  nlohmann::json j;
  const Vec3 size = bounding_box(loaded.mesh).size();
  j["input"] = {{"file", a.file},
                {"faces", loaded.mesh.num_faces()},
                {"vertices", loaded.mesh.num_vertices()},
                {"size_mm", {size.x, size.y, size.z}}};
  j["material"] = {{"name", fo.material.name},
                   {"file", fo.material.file},
                   {"max_l2_stretch", fo.material.max_l2_stretch()},
                   {"max_linf_stretch", fo.material.max_linf_stretch},
                   {"seam_allowance_mm", allowance_mm},
                   {"mirror_allowed", fo.material.mirror_allowed()},
                   {"grain", to_string(fo.material.grain)},
                   {"grain_rotations_deg", rotations_to_string(fo.material.grain_rotations_deg)}};
  j["charts_source"] = a.charts.empty() ? std::string("segmentation") : a.charts;
  j["segmentation"] = seg_report;
  nlohmann::json cj = nlohmann::json::array();
  for (const Patch& p : r.patches) {
    cj.push_back({{"id", p.id},
                  {"source_chart", p.source_chart},
                  {"faces", p.faces.size()},
                  {"area_mm2", p.distortion.area_3d},
                  {"flat_area_mm2", p.distortion.area_2d},
                  {"l2_stretch", p.distortion.l2_stretch},
                  {"linf_stretch", p.distortion.linf_stretch},
                  {"flipped_triangles", p.distortion.flipped},
                  {"self_overlap", p.self_overlap},
                  {"boundary_loops", p.boundary_loops},
                  {"valid", p.valid}});
  }
  j["charts"] = cj;
  nlohmann::json sj = nlohmann::json::array();
  for (const Seam& s : r.seams)
    sj.push_back({{"id", s.id},
                  {"patches", {s.patch_a, s.patch_b}},
                  {"edges", s.edges.size()},
                  {"length_3d_mm", s.length_3d},
                  {"length_a_mm", s.length_a},
                  {"length_b_mm", s.length_b},
                  {"mismatch", s.mismatch}});
  j["seams"] = {{"count", r.seams.size()}, {"max_length_mismatch", r.max_length_mismatch}, {"list", sj}};
  nlohmann::json spl = nlohmann::json::array();
  for (const ChartSplit& s : r.splits) {
    nlohmann::json edges = nlohmann::json::array();
    for (const auto& e : s.proposed_seam) edges.push_back({e[0], e[1]});
    spl.push_back({{"source_chart", s.source_chart},
                   {"faces", s.faces},
                   {"reason", s.reason},
                   {"worst_face", s.worst_face},
                   {"proposed_seam", edges}});
  }
  j["splits"] = spl;
  j["flatten"] = {{"patches", r.patches.size()},
                  {"flipped_triangles", r.flipped_triangles},
                  {"self_overlapping", r.self_overlapping},
                  {"invalid_patches", r.invalid_patches},
                  {"seam_rounds", r.seam_rounds},
                  {"revalidation_splits", r.revalidation_splits},
                  {"max_length_mismatch", r.max_length_mismatch}};
  j["layout"] = {{"width_mm", layout.drawing.width_mm}, {"height_mm", layout.drawing.height_mm}};
  j["warnings"] = r.warnings;
  j["timings_ms"] = {{"load", loaded.read_ms}, {"segment", segment_ms}, {"flatten", flatten_ms}, {"export", export_ms}, {"total", ms_since(t_start)}};
  write_text(dir / "report.json", j.dump(2) + "\n");
  for (const std::string& w : r.warnings) std::cerr << a.file << ": " << w << "\n";
  if (g.verbose)
    std::cerr << "flattened " << r.patches.size() << " patches (" << r.splits.size() << " splits) in " << flatten_ms
              << " ms; worst seam mismatch " << r.max_length_mismatch << "\n";
}

}  // namespace

void register_flatten(CLI::App& app, GlobalOptions& g) {
  auto args = std::make_shared<FlattenArgs>();
  CLI::App* sub = app.add_subcommand("flatten", "Flatten charts into true-scale patches (SVG, DXF, PDF, report.json)");
  sub->add_option("MESH", args->file, "Mesh file (STL, OBJ, OFF, PLY, 3MF)")->required();
  sub->add_option("--charts", args->charts,
                  "Chart id per face: text (one per line) or JSON array; default: segment the mesh with the material");
  sub->add_option("--out", args->out, "Output folder")->required();
  sub->add_option("--material", args->material, "Material preset (firmware_profiles/materials) or .xml file")->capture_default_str();
  sub->add_option("--allowance-mm", args->allowance_mm, "Seam allowance (glue or sewing flap), mm; default: the material's");
  sub->add_option("--page", args->page, "PDF page: a4 or letter")->capture_default_str();
  sub->add_option("--sheet-width-mm", args->sheet_width_mm, "Width of the grid layout, mm")->capture_default_str();
  args->mesh.add_to(*sub);
  sub->callback([args, &g] { run_flatten(*args, g); });
}

}  // namespace coverit::cli
