// coverit segment MESH|project.json --out DIR: charts (per-face ids), report.json and a
// coloured PLY preview. Material presets give the developability tolerance; every field
// can be overridden on the command line. With --interactive, the charts are then edited
// from stdin (one command a line: seeds, seams, smoothing, planes) and re-segmented at
// once by a SegmentSession (warm start, core/segment/segment_session.hpp); each run
// answers one JSON line on stdout. The outputs are written after every run.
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
#include "core/segment/segment_session.hpp"
#include <fstream>
#include <sstream>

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
  bool interactive = false;
  std::string commands;  // --commands FILE: read the edits from this file instead of stdin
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

void write_segment_outputs(const SegmentArgs& a, const Project& project, const Material& material, const Mesh& mesh,
                           const fs::path& mesh_path, double read_ms, const SegmentOptions& so, const SegmentResult& r,
                           double seg_ms, std::chrono::steady_clock::time_point t_total, const GlobalOptions& g);
void interactive_loop(const SegmentArgs& a, Project& project, const Material& material, const Mesh& mesh,
                      const fs::path& mesh_path, SegmentSession& session, const SegmentOptions& so, const GlobalOptions& g);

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
  SegmentSession session(mesh, po);
  const SegmentOptions so = segment_options_for(material, project.segment);
  const SegmentResult r = session.segment(project.constraints, so);
  const double seg_ms = ms_since(t_seg);
  write_segment_outputs(a, project, material, mesh, mesh_path, loaded.read_ms, so, r, seg_ms, t_total, g);
  if (a.interactive || !a.commands.empty()) interactive_loop(a, project, material, mesh, mesh_path, session, so, g);
}

void write_segment_outputs(const SegmentArgs& a, const Project& project, const Material& material, const Mesh& mesh,
                           const fs::path& mesh_path, double read_ms, const SegmentOptions& so, const SegmentResult& r,
                           double seg_ms, std::chrono::steady_clock::time_point t_total, const GlobalOptions& g) {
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
                       {"stretch_splits", r.stats.stretch_splits},
                       {"stretch_merges", r.stats.stretch_merges},
                       {"dissolved", r.stats.dissolved},
                       {"hard_edges", r.stats.hard_edges / 2},
                       {"user_seed_faces", r.user_seed_faces},
                       {"diagnostics", r.diagnostics}};
  if (a.evaluate)
    report["segment"]["lscm"] = {{"l2_stretch", ev.l2}, {"linf_stretch", ev.linf}, {"flipped_triangles", ev.flipped},
                                 {"failed_charts", ev.failed}};
  report["timings_ms"] = {{"load", read_ms}, {"segment", seg_ms}, {"total", ms_since(t_total)}};
  write_file_atomically(out / "report.json", report.dump(2) + "\n");
  if (a.interactive || !a.commands.empty()) return;  // the loop answers in JSON lines
  if (a.json) {
    std::cout << report.dump(2) << "\n";
  } else {
    std::cout << a.input << ": " << r.charts.size() << " charts (" << material.name << ", tolerance "
              << so.dev_tolerance << ") in " << static_cast<long>(seg_ms) << " ms -> " << a.out << "\n";
  }
}

// One JSON line per run or error.
void answer_run(const SegmentResult& r, double ms, std::size_t line) {
  nlohmann::json j{{"line", line},
                   {"charts", r.charts.size()},
                   {"ms", ms},
                   {"warm", r.stats.warm_start},
                   {"user_seed_faces", r.user_seed_faces},
                   {"hard_edges", r.stats.hard_edges / 2}};
  std::cout << j.dump() << std::endl;
}
void answer_error(std::size_t line, const std::string& message) {
  std::cout << nlohmann::json{{"line", line}, {"error", message}}.dump() << std::endl;
}

std::vector<Vec3> parse_points(std::istringstream& in, const std::string& what, std::size_t min_count) {
  std::vector<Vec3> pts;
  std::string tok;
  while (in >> tok) pts.push_back(parse_point(tok, what));
  if (pts.size() < min_count) throw UserError(what, 0, "needs at least " + std::to_string(min_count) + " points x,y,z");
  return pts;
}

std::size_t parse_index(std::istringstream& in, std::size_t size, const std::string& what) {
  long long i = -1;
  if (!(in >> i) || i < 0 || static_cast<std::size_t>(i) >= size)
    throw UserError(what, 0, "needs an index from 0 to " + std::to_string(size == 0 ? 0 : size - 1) + " (there are " +
                                 std::to_string(size) + ")");
  return static_cast<std::size_t>(i);
}

// Commands (mm; points as x,y,z):
//   seed P | move-seed I P | remove-seed I | seam P P... | remove-seam I
//   smooth P RADIUS | remove-smooth I | plane NX,NY,NZ | remove-plane I
//   clear | run | quit
// Every edit re-segments at once; a bad command answers {"line","error"} and changes nothing.
void interactive_loop(const SegmentArgs& a, Project& project, const Material& material, const Mesh& mesh,
                      const fs::path& mesh_path, SegmentSession& session, const SegmentOptions& so, const GlobalOptions& g) {
  std::ifstream file;
  if (!a.commands.empty()) {
    file.open(a.commands);
    if (!file) throw UserError(a.commands, 0, "cannot open the commands file");
  }
  std::istream& input = a.commands.empty() ? std::cin : file;
  std::string text;
  std::size_t line_no = 0;
  while (std::getline(input, text)) {
    ++line_no;
    std::istringstream in(text);
    std::string cmd;
    if (!(in >> cmd) || cmd[0] == '#') continue;
    if (cmd == "quit" || cmd == "exit") break;
    SegmentConstraints c = project.constraints;
    try {
      if (cmd == "seed") {
        const auto p = parse_points(in, "seed", 1);
        if (p.size() != 1) throw UserError("seed", 0, "takes one point x,y,z");
        c.seeds.push_back({p[0]});
      } else if (cmd == "move-seed") {
        const std::size_t i = parse_index(in, c.seeds.size(), "move-seed");
        const auto p = parse_points(in, "move-seed", 1);
        if (p.size() != 1) throw UserError("move-seed", 0, "takes an index and one point x,y,z");
        c.seeds[i].point_mm = p[0];
      } else if (cmd == "remove-seed") {
        c.seeds.erase(c.seeds.begin() + static_cast<long>(parse_index(in, c.seeds.size(), "remove-seed")));
      } else if (cmd == "seam") {
        c.seams.push_back({parse_points(in, "seam", 2)});
      } else if (cmd == "remove-seam") {
        c.seams.erase(c.seams.begin() + static_cast<long>(parse_index(in, c.seams.size(), "remove-seam")));
      } else if (cmd == "smooth") {
        std::string pt;
        double radius = 0;
        if (!(in >> pt >> radius) || !(radius > 0) || !std::isfinite(radius))
          throw UserError("smooth", 0, "takes a centre x,y,z and a radius > 0 in mm");
        c.smoothing.push_back({parse_point(pt, "smooth"), radius});
      } else if (cmd == "remove-smooth") {
        c.smoothing.erase(c.smoothing.begin() + static_cast<long>(parse_index(in, c.smoothing.size(), "remove-smooth")));
      } else if (cmd == "plane") {
        const auto p = parse_points(in, "plane", 1);
        const double n = std::sqrt(p[0].x * p[0].x + p[0].y * p[0].y + p[0].z * p[0].z);
        if (p.size() != 1 || !(n > 1e-12)) throw UserError("plane", 0, "takes one non-zero normal nx,ny,nz");
        c.planes.push_back({{p[0].x / n, p[0].y / n, p[0].z / n}});
      } else if (cmd == "remove-plane") {
        c.planes.erase(c.planes.begin() + static_cast<long>(parse_index(in, c.planes.size(), "remove-plane")));
      } else if (cmd == "clear") {
        c = {};
      } else if (cmd != "run") {
        throw UserError("command", 0, "'" + cmd + "' is not seed, move-seed, remove-seed, seam, remove-seam, smooth, "
                                      "remove-smooth, plane, remove-plane, clear, run or quit");
      }
      const auto t0 = std::chrono::steady_clock::now();
      SegmentOptions o = so;
      if (!c.planes.empty() && o.visibility == VisibilityMode::Off) o.visibility = VisibilityMode::Planes;
      const SegmentResult r = session.segment(c, o);
      const double ms = ms_since(t0);
      project.constraints = std::move(c);
      answer_run(r, ms, line_no);
      write_segment_outputs(a, project, material, mesh, mesh_path, 0, o, r, ms, t0, g);
    } catch (const UserError& e) {
      answer_error(line_no, e.what());
    }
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
  sub->add_flag("--interactive", args->interactive,
                "Then read edits from stdin (seed P, move-seed I P, remove-seed I, seam P P..., smooth P R, plane N, "
                "clear, run, quit; P = x,y,z mm) and re-segment at once (warm start); one JSON line per run");
  sub->add_option("--commands", args->commands, "As --interactive, reading the edits from this file")->type_name("FILE");
  args->mesh.add_to(*sub);
  sub->callback([args, &g] { run_segment(*args, g); });
}

}  // namespace coverit::cli
