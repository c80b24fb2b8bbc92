// coverit convert IN OUT [--ascii] [--repair]: read any mesh format, write any.
#include <iostream>

#include "cli/commands/commands.hpp"
#include "core/common/error.hpp"
#include "core/mesh/repair.hpp"

namespace coverit::cli {
namespace {

struct ConvertArgs {
  std::string in, out;
  bool ascii = false;
  bool repair = false;
  std::string out_format = "auto";
  MeshInputOptions mesh;
};

void run_convert(const ConvertArgs& a, const GlobalOptions& g) {
  LoadResult loaded = load_for_cli(a.in, a.mesh, g);
  Mesh m = std::move(loaded.mesh);
  if (a.repair) {
    RepairResult r = repair(m);
    for (const std::string& line : r.actions) std::cerr << a.in << ": repaired: " << line << "\n";
    m = std::move(r.mesh);
  }
  SaveOptions so;
  const auto f = parse_mesh_format(a.out_format);
  if (!f) throw UserError("--to", 0, "unknown format '" + a.out_format + "'");
  so.format = *f;
  so.binary = !a.ascii;
  save_mesh(m, a.out, so);
  if (g.verbose) std::cerr << "wrote " << a.out << ": " << m.num_faces() << " faces\n";
}

}  // namespace

void register_convert(CLI::App& app, GlobalOptions& g) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* sub = app.add_subcommand("convert", "Convert a mesh between STL, OBJ, OFF, PLY and 3MF (in mm)");
  sub->add_option("IN", args->in, "Input mesh")->required();
  sub->add_option("OUT", args->out, "Output mesh; the format follows the extension")->required();
  sub->add_option("--to", args->out_format, "Output format instead of the extension's");
  sub->add_flag("--ascii", args->ascii, "STL/PLY: write ASCII instead of binary");
  sub->add_flag("--repair", args->repair, "Repair what is safe before writing");
  args->mesh.add_to(*sub);
  sub->callback([args, &g] { run_convert(*args, g); });
}

}  // namespace coverit::cli
