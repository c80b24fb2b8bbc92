// coverit simplify MESH --faces N [--hausdorff-mm D] --out FILE: fewer, larger triangles.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands/commands.hpp"
#include "core/common/error.hpp"
#include "core/print/simplify.hpp"

namespace coverit::cli {
namespace {

struct SimplifyArgs {
  std::string file, out;
  long long faces = 0;
  double hausdorff_mm = 0;
  std::string method = "coverit";
  bool json = false;
  bool no_self_intersections = false;
  MeshInputOptions mesh;
};

void run_simplify(const SimplifyArgs& a, const GlobalOptions& g) {
  if (a.faces < 0) throw UserError("--faces", 0, "must be a positive number of faces");
  if (!(a.hausdorff_mm >= 0) || !std::isfinite(a.hausdorff_mm))
    throw UserError("--hausdorff-mm", 0, "must be a positive number of millimetres");
  if (a.faces == 0 && a.hausdorff_mm == 0) throw UserError("--faces", 0, "give a face count (or a bound with --hausdorff-mm)");
  if (a.method != "coverit" && a.method != "cgal")
    throw UserError("--method", 0, "unknown method '" + a.method + "' (use coverit or cgal)");
  if (a.method == "cgal" && a.faces == 0) throw UserError("--faces", 0, "--method cgal needs a face count");
  const LoadResult loaded = load_for_cli(a.file, a.mesh, g);
  SimplifyResult r;
  try {
    if (a.method == "cgal") {
      EdgeCollapseOptions o;
      o.target_faces = static_cast<std::size_t>(a.faces);
      o.check_self_intersections = !a.no_self_intersections;
      r = simplify_edge_collapse(loaded.mesh, o);
    } else {
      SimplifyOptions o;
      o.target_faces = static_cast<std::size_t>(a.faces);
      o.max_hausdorff_mm = a.hausdorff_mm;
      o.check_self_intersections = !a.no_self_intersections;
      r = simplify(loaded.mesh, o);
    }
  } catch (const UserError& e) {
    throw UserError(a.file, 0, e.what());
  }
  save_mesh(r.mesh, a.out);

  nlohmann::json j;
  j["file"] = a.file;
  j["out"] = a.out;
  j["method"] = a.method;
  j["input_faces"] = r.input_faces;
  j["faces"] = r.mesh.faces.size();
  j["vertices"] = r.mesh.vertices.size();
  j["reached_target"] = r.reached_target;
  j["closed"] = r.report.closed;
  j["manifold"] = r.report.manifold;
  j["boundary_loops"] = r.report.boundary_loops;
  j["self_intersections"] = r.report.self_intersections ? nlohmann::json(*r.report.self_intersections) : nlohmann::json(nullptr);
  j["hausdorff_mm"] = {{"max", r.hausdorff.max_mm()},
                       {"input_to_output", r.hausdorff.a_to_b_mm},
                       {"output_to_input", r.hausdorff.b_to_a_mm},
                       {"mean_input_to_output", r.hausdorff.mean_a_to_b_mm}};
  j["diagnostics"] = r.diagnostics;
  j["timings_ms"] = {{"load", loaded.read_ms}, {"simplify", r.time_ms}, {"measure", r.measure_ms}};
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    char line[256];
    std::cout << a.out << ": " << a.file << " simplified (" << a.method << ")\n";
    std::snprintf(line, sizeof line, "  faces                 %zu -> %zu\n", r.input_faces, r.mesh.faces.size());
    std::cout << line;
    std::cout << "  closed, manifold      " << (r.report.closed ? "yes" : "no") << ", " << (r.report.manifold ? "yes" : "no")
              << " (" << r.report.boundary_loops << " boundary loops)\n";
    std::cout << "  self-intersections    "
              << (r.report.self_intersections ? std::to_string(*r.report.self_intersections) : std::string("not checked")) << "\n";
    std::snprintf(line, sizeof line, "  Hausdorff distance    %.4f mm (input->output %.4f, output->input %.4f)\n",
                  r.hausdorff.max_mm(), r.hausdorff.a_to_b_mm, r.hausdorff.b_to_a_mm);
    std::cout << line;
    std::snprintf(line, sizeof line, "  time                  %.0f ms (+ %.0f ms measuring)\n", r.time_ms, r.measure_ms);
    std::cout << line;
    for (const std::string& d : r.diagnostics) std::cout << "  note: " << d << "\n";
  }
}

}  // namespace

void register_simplify(CLI::App& app, GlobalOptions& g) {
  auto args = std::make_shared<SimplifyArgs>();
  CLI::App* sub = app.add_subcommand("simplify", "Simplify a mesh to a face count or a Hausdorff bound (boundary kept)");
  sub->add_option("MESH", args->file, "Mesh file (STL, OBJ, OFF, PLY, 3MF)")->required();
  sub->add_option("--faces", args->faces, "Target face count N")->type_name("N");
  sub->add_option("--hausdorff-mm", args->hausdorff_mm, "Never move the surface farther than D mm (estimated)")->type_name("D");
  sub->add_option("--out", args->out, "Output mesh; the format follows the extension")->required();
  sub->add_option("--method", args->method, "coverit (vertex removal, the default) or cgal (edge collapse)");
  sub->add_flag("--json", args->json, "Print one JSON object");
  sub->add_flag("--no-self-intersections", args->no_self_intersections, "Skip the self-intersection check of the result");
  args->mesh.add_to(*sub);
  sub->callback([args, &g] { run_simplify(*args, g); });
}

}  // namespace coverit::cli
