#include "cli/project_input.hpp"

namespace coverit::cli {

ProjectInput project_for_input(const std::string& input, const MeshInputOptions& mesh) {
  ProjectInput in;
  in.mesh = mesh;
  if (input.ends_with(".json")) {
    in.project = load_project(input);
    in.mesh_path = resolve_mesh_path(in.project, input);
    if (!in.mesh.size_mm) in.mesh.size_mm = in.project.size_mm;
    if (in.mesh.unit.empty()) in.mesh.unit = in.project.unit;
  } else {
    in.mesh_path = input;
    in.project.mesh_file = std::filesystem::absolute(in.mesh_path).string();
    in.project.size_mm = in.mesh.size_mm;
    in.project.unit = in.mesh.unit;
  }
  return in;
}

}  // namespace coverit::cli
