// coverit segment MESH|project.json --out DIR: charts (per-face ids), report.json and a
// coloured PLY preview. Material presets give the developability tolerance; every field
// can be overridden on the command line.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "cli/commands/commands.hpp"
#include "cli/project_input.hpp"
#include "core/common/error.hpp"
#include "core/project/project.hpp"
#include "core/segment/chart_lscm.hpp"
#include "core/segment/preview.hpp"

namespace coverit::cli {
namespace {

namespace fs = std::filesystem;

struct SegmentArgs {
  std::string input;
  std::string out;
  std::string material;
  std::optional<double> dev_tolerance, stretch_limit, thickness_mm;
  std::string grain;
  std::string one_sided;
  std::vector<std::string> seeds;  // "x,y,z"
  bool ground_plane = false;
  std::string visibility;
  std::optional<double> feature_angle_deg;
  bool evaluate = false;
  bool json = false;
  MeshInputOptions mesh;
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

Vec3 parse_point(const std::string& s, const std::string& option) {
  Vec3 p;
  double* out[3] = {&p.x, &p.y, &p.z};
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = s.find(',', pos);
    const std::string part = s.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    try {
      std::size_t used = 0;
      *out[i] = std::stod(part, &used);
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw UserError(option, 0, "'" + s + "' is not x,y,z in mm");
    }
    if ((i < 2) != (end != std::string::npos)) throw UserError(option, 0, "'" + s + "' is not x,y,z in mm");
    pos = end + 1;
  }
  return p;
}

void run_segment(const SegmentArgs& a, const GlobalOptions& g) {
  const auto t_total = std::chrono::steady_clock::now();
  ProjectInput in = project_for_input(a.input, a.mesh);
  Project& project = in.project;
  const fs::path& mesh_path = in.mesh_path;
  const MeshInputOptions& mesh_opts = in.mesh;
  if (!a.material.empty()) project.material = a.material;
  MaterialOverrides& ov = project.material_overrides;
  if (a.dev_tolerance) ov.dev_tolerance = a.dev_tolerance;
  if (a.stretch_limit) ov.stretch_limit = a.stretch_limit;
  if (a.thickness_mm) ov.thickness_mm = a.thickness_mm;
  if (!a.grain.empty()) {
    ov.grain = parse_grain(a.grain);
    if (!ov.grain) throw UserError("--grain", 0, "'" + a.grain + "' is not none, lengthwise or nap");
  }
  if (!a.one_sided.empty()) {
    if (a.one_sided != "true" && a.one_sided != "false") throw UserError("--one-sided", 0, "must be true or false");
    ov.one_sided = a.one_sided == "true";
  }
  for (const std::string& s : a.seeds) project.constraints.seeds.push_back({parse_point(s, "--seed")});
  if (a.ground_plane) project.constraints.planes.push_back({{0, 0, -1}});
  if (!a.visibility.empty()) {
    if (a.visibility == "off") project.segment.visibility = VisibilityMode::Off;
    else if (a.visibility == "planes") project.segment.visibility = VisibilityMode::Planes;
    else if (a.visibility == "ambient_occlusion") project.segment.visibility = VisibilityMode::AmbientOcclusion;
    else throw UserError("--visibility", 0, "'" + a.visibility + "' is not off, planes or ambient_occlusion");
  }
  if (a.feature_angle_deg) project.segment.feature_angle_deg = *a.feature_angle_deg;
  const Material material = apply_overrides(find_material(project.material), ov, "--material");

  const LoadResult loaded = load_for_cli(mesh_path.string(), mesh_opts, g);
  const Mesh& mesh = loaded.mesh;
  const auto t_seg = std::chrono::steady_clock::now();
  PrepareOptions po;
  po.ambient_occlusion = project.segment.visibility == VisibilityMode::AmbientOcclusion;
  const SegmentContext ctx = prepare_segmentation(mesh, po);
  const SegmentOptions so = segment_options_for(material, project.segment);
  const SegmentResult r = segment(ctx, project.constraints, so);
  const double seg_ms = ms_since(t_seg);
  for (const std::string& d : r.diagnostics)
    if (g.verbose) std::cerr << "segment: " << d << "\n";

  LscmEvaluation ev;
  if (a.evaluate) ev = evaluate_lscm(mesh, r.chart_of_face, r.charts.size());

  const fs::path out(a.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw UserError(a.out, 0, "cannot create the folder: " + ec.message());
  write_file_atomically(out / "face_charts.txt", write_face_charts(r.chart_of_face));
  write_file_atomically(out / "segments.ply", write_chart_preview_ply(mesh, r.chart_of_face));
  save_project(project, out / "project.json");

  using nlohmann::json;
  const Vec3 size = bounding_box(mesh).size();
  json charts = json::array();
  for (const ChartInfo& c : r.charts) {
    json j{{"id", c.id},
           {"faces", c.faces},
           {"area_mm2", c.area_mm2},
           {"boundary_loops", c.boundary_loops},
           {"disk", c.disk},
           {"user_seeded", c.user_seeded},
           {"dev_error", c.dev_error},
           {"cone_angle_deg", std::acos(std::clamp(c.cone.cos_angle, -1.0, 1.0)) * 180 / std::numbers::pi}};
    if (a.evaluate && c.id < ev.charts.size() && ev.charts[c.id].ok) {
      const StretchStats& s = ev.charts[c.id].stats;
      j["flat_area_mm2"] = s.area_3d_mm2;  // LSCM scaled to the 3D area (evaluation only)
      j["l2_stretch"] = s.l2;
      j["linf_stretch"] = s.linf;
      j["flipped_triangles"] = s.flipped;
    }
    charts.push_back(j);
  }
  json report;
  report["input"] = {{"file", mesh_path.string()},
                     {"faces", mesh.num_faces()},
                     {"vertices", mesh.num_vertices()},
                     {"size_mm", {size.x, size.y, size.z}}};
  report["charts"] = charts;
  report["segment"] = {{"material", material.name},
                       {"dev_tolerance", so.dev_tolerance},
                       {"charts", r.charts.size()},
                       {"area_weighted_dev_error", r.area_weighted_dev_error},
                       {"lloyd_iterations", r.stats.lloyd_iterations},
                       {"seeds_added", r.stats.seeds_added},
                       {"merges", r.stats.merges},
                       {"disk_splits", r.stats.disk_splits},
                       {"small_absorbed", r.stats.small_absorbed},
                       {"hard_edges", r.stats.hard_edges / 2},
                       {"user_seed_faces", r.user_seed_faces},
                       {"diagnostics", r.diagnostics}};
  if (a.evaluate)
    report["segment"]["lscm"] = {{"l2_stretch", ev.l2}, {"linf_stretch", ev.linf}, {"flipped_triangles", ev.flipped},
                                 {"failed_charts", ev.failed}};
  report["timings_ms"] = {{"load", loaded.read_ms}, {"segment", seg_ms}, {"total", ms_since(t_total)}};
  write_file_atomically(out / "report.json", report.dump(2) + "\n");
  if (a.json) {
    std::cout << report.dump(2) << "\n";
  } else {
    std::cout << a.input << ": " << r.charts.size() << " charts (" << material.name << ", tolerance "
              << so.dev_tolerance << ") in " << static_cast<long>(seg_ms) << " ms -> " << a.out << "\n";
  }
}

}  // namespace

void register_segment(CLI::App& app, GlobalOptions& g) {
  auto args = std::make_shared<SegmentArgs>();
  CLI::App* sub = app.add_subcommand("segment", "Cut a mesh into few nearly developable charts (D-Charts)");
  sub->add_option("INPUT", args->input, "Mesh file or project.json")->required();
  sub->add_option("--out", args->out, "Output folder (face_charts.txt, report.json, segments.ply, project.json)")
      ->required();
  sub->add_option("--material", args->material, "Material preset (paper, vinyl, felt, fabric, leather, fur) or .xml");
  sub->add_option("--dev-tolerance", args->dev_tolerance, "Override: largest (N.n - cos t)^2 per face, unitless");
  sub->add_option("--stretch-limit", args->stretch_limit, "Override: stretch the material forgives (L2, >= 1)");
  sub->add_option("--thickness-mm", args->thickness_mm, "Override: material thickness, mm");
  sub->add_option("--grain", args->grain, "Override: none, lengthwise or nap");
  sub->add_option("--one-sided", args->one_sided, "Override: true or false");
  sub->add_option("--seed", args->seeds, "A seed point x,y,z in mm (repeatable); it owns its chart");
  sub->add_flag("--ground-plane", args->ground_plane, "Hide seams towards a ground plane below the model (-z)");
  sub->add_option("--visibility", args->visibility, "Seam visibility: off, planes, ambient_occlusion");
  sub->add_option("--feature-angle-deg", args->feature_angle_deg, "Edges sharper than this are seams (0 = off)");
  sub->add_flag("--evaluate", args->evaluate, "Flatten each chart with plain LSCM and report its stretch");
  sub->add_flag("--json", args->json, "Print the report");
  args->mesh.add_to(*sub);
  sub->callback([args, &g] { run_segment(*args, g); });
}

}  // namespace coverit::cli
