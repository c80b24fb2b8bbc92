// coverit guide MESH --out DIR [--material NAME] [--size-mm H]: segments and flattens the
// mesh, then writes the pasting guides: guide.glb (fold animation), assembly.pdf
// (assembly sheet) and guide_preview.ply (the model in the patch colours).
#include <chrono>
#include <filesystem>
#include <iostream>

#include "cli/commands/commands.hpp"
#include "core/common/error.hpp"
#include "core/flatten/flatten.hpp"
#include "core/guide/guide.hpp"
#include "core/material/material.hpp"
#include "core/project/project.hpp"
#include "core/segment/segment.hpp"

namespace coverit::cli {
namespace {

struct GuideArgs {
  std::string file;
  std::string out;
  std::string material = "felt";
  std::string page = "a4";
  double seconds_per_patch = 2.0;
  MeshInputOptions mesh;
};

void run_guide(const GuideArgs& a, const GlobalOptions& g) {
  const auto t0 = std::chrono::steady_clock::now();
  if (a.seconds_per_patch <= 0) throw UserError("--seconds-per-patch", 0, "must be > 0");
  const Material mat = find_material(a.material);
  const LoadResult loaded = load_for_cli(a.file, a.mesh, g);
  const Mesh& mesh = loaded.mesh;
  const SegmentContext ctx = prepare_segmentation(mesh);
  const SegmentResult seg = segment(ctx, {}, segment_options_for(mat));
  Charts charts{mesh, std::vector<int>(seg.chart_of_face.begin(), seg.chart_of_face.end())};
  FlattenOptions fo;
  fo.material = mat;
  const FlattenResult flat = flatten(charts, fo);
  const Guide guide = make_guide(mesh, flat);
  GuideFileOptions go;
  go.page = a.page;
  go.seconds_per_patch = a.seconds_per_patch;
  const GuideFiles files = write_guide_files(mesh, flat, guide, a.out, go);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::cout << a.file << ": " << flat.patches.size() << " patches, smallest neighbour colour difference "
            << guide.min_adjacent_delta_e << " CIEDE2000 -> " << files.glb.string() << ", " << files.pdf.string() << ", "
            << files.ply.string() << "\n";
  if (g.verbose) std::cerr << "guide: " << static_cast<long>(ms) << " ms\n";
}

}  // namespace

void register_guide(CLI::App& app, GlobalOptions& g) {
  auto args = std::make_shared<GuideArgs>();
  CLI::App* sub = app.add_subcommand("guide", "Pasting guides: fold animation (guide.glb), assembly sheet (assembly.pdf)");
  sub->add_option("MESH", args->file, "Mesh file (STL, OBJ, OFF, PLY, 3MF)")->required();
  sub->add_option("--out", args->out, "Output folder (guide.glb, assembly.pdf, guide_preview.ply)")->required();
  sub->add_option("--material", args->material, "Material preset (paper, vinyl, felt, fabric, leather, fur) or .xml")
      ->capture_default_str();
  sub->add_option("--page", args->page, "Assembly sheet paper: a4 or letter")->capture_default_str();
  sub->add_option("--seconds-per-patch", args->seconds_per_patch, "Animation time per patch, s")->capture_default_str();
  args->mesh.add_to(*sub);
  sub->callback([args, &g] { run_guide(*args, g); });
}

}  // namespace coverit::cli
