// coverit info MESH [--json] [--repair]: what the mesh is and what is wrong with it.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands/commands.hpp"
#include "core/mesh/coverable.hpp"
#include "core/mesh/repair.hpp"
#include "core/mesh/validate.hpp"

namespace coverit::cli {
namespace {

struct InfoArgs {
  std::string file;
  bool json = false;
  bool repair = false;
  bool no_self_intersections = false;
  MeshInputOptions mesh;
};

nlohmann::json vec(const Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void run_info(const InfoArgs& a, const GlobalOptions& g) {
  LoadResult loaded = load_for_cli(a.file, a.mesh, g);
  RepairResult repaired;
  const Mesh* mesh = &loaded.mesh;
  if (a.repair) {
    repaired = repair(loaded.mesh);
    mesh = &repaired.mesh;
    for (const std::string& line : repaired.actions) std::cerr << a.file << ": repaired: " << line << "\n";
  }
  ValidateOptions vo;
  vo.self_intersections = !a.no_self_intersections;
  const auto t0 = std::chrono::steady_clock::now();
  const MeshReport r = validate(*mesh, vo);
  const double validate_ms = ms_since(t0);

  nlohmann::json j;
  j["file"] = a.file;
  j["format"] = to_string(loaded.format);
  j["unit"] = to_string(loaded.unit);
  j["scale_to_mm"] = loaded.scale_applied;
  j["faces"] = r.faces;
  j["vertices"] = r.vertices;
  j["edges"] = r.edges;
  j["components"] = r.components;
  j["boundary_loops"] = r.boundary_loops;
  j["boundary_edges"] = r.boundary_edges;
  j["non_manifold_edges"] = r.non_manifold_edges;
  j["non_manifold_vertices"] = r.non_manifold_vertices;
  j["isolated_vertices"] = r.isolated_vertices;
  j["degenerate_faces"] = r.degenerate_faces;
  j["duplicate_faces"] = r.duplicate_faces;
  j["orientation_conflicts"] = r.orientation_conflicts;
  j["consistently_oriented"] = r.consistently_oriented;
  j["orientable"] = r.orientable;
  j["self_intersections"] = r.self_intersections ? nlohmann::json(*r.self_intersections) : nlohmann::json(nullptr);
  j["closed"] = r.closed;
  j["manifold"] = r.manifold;
  j["genus"] = r.genus ? nlohmann::json(*r.genus) : nlohmann::json(nullptr);
  j["bbox_mm"] = {{"min", vec(r.bbox.min)}, {"max", vec(r.bbox.max)}, {"size", vec(r.bbox.size())}};
  j["area_mm2"] = r.area_mm2;
  j["volume_mm3"] = r.volume_mm3 ? nlohmann::json(*r.volume_mm3) : nlohmann::json(nullptr);
  j["welded_vertices"] = loaded.welded_vertices;
  j["warnings"] = loaded.warnings;
  j["repaired"] = a.repair ? nlohmann::json(repaired.actions) : nlohmann::json(nullptr);
  j["timings_ms"] = {{"load", loaded.read_ms}, {"validate", validate_ms}};

  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    auto yn = [](bool b) { return b ? "yes" : "no"; };
    const Vec3 s = r.bbox.size();
    char size[128];
    std::snprintf(size, sizeof size, "%.3f x %.3f x %.3f mm", s.x, s.y, s.z);
    std::cout << a.file << " (" << to_string(loaded.format) << ")\n"
              << "  faces                 " << r.faces << "\n"
              << "  vertices              " << r.vertices << "\n"
              << "  edges                 " << r.edges << "\n"
              << "  components            " << r.components << "\n"
              << "  closed                " << yn(r.closed) << "\n"
              << "  boundary loops        " << r.boundary_loops << " (" << r.boundary_edges << " edges)\n"
              << "  manifold              " << yn(r.manifold) << " (" << r.non_manifold_edges << " edges, "
              << r.non_manifold_vertices << " vertices not)\n"
              << "  consistently oriented " << yn(r.consistently_oriented) << " (" << r.orientation_conflicts
              << " conflicting edges)\n"
              << "  genus                 " << (r.genus ? std::to_string(*r.genus) : std::string("undefined")) << "\n"
              << "  degenerate faces      " << r.degenerate_faces << "\n"
              << "  duplicate faces       " << r.duplicate_faces << "\n"
              << "  isolated vertices     " << r.isolated_vertices << "\n"
              << "  self-intersections    "
              << (r.self_intersections ? std::to_string(*r.self_intersections) : std::string("not checked")) << "\n"
              << "  size                  " << size << "\n";
  }
  if (g.verbose) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f", validate_ms);
    std::cerr << "validated in " << buf << " ms\n";
  }
  require_coverable(r, a.file);
}

}  // namespace

void register_info(CLI::App& app, GlobalOptions& g) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* sub = app.add_subcommand("info", "Report what a mesh is and what is wrong with it");
  sub->add_option("MESH", args->file, "Mesh file (STL, OBJ, OFF, PLY, 3MF)")->required();
  sub->add_flag("--json", args->json, "Print one JSON object");
  sub->add_flag("--repair", args->repair, "Repair what is safe first, and report the repaired mesh");
  sub->add_flag("--no-self-intersections", args->no_self_intersections, "Skip the (slowest) self-intersection test");
  args->mesh.add_to(*sub);
  sub->callback([args, &g] { run_info(*args, g); });
}

}  // namespace coverit::cli
