#pragma once
// The input of the commands that run from a project: a mesh file (a new project) or a
// project.json (its mesh, size and unit, unless the command line overrides them).
#include <filesystem>
#include <string>

#include "cli/cli_common.hpp"
#include "core/project/project.hpp"

namespace coverit::cli {

struct ProjectInput {
  Project project;
  std::filesystem::path mesh_path;  ///< the mesh to load
  MeshInputOptions mesh;            ///< loading options, the project's filled in
};

/// INPUT ending in .json is a project file; anything else is a mesh for a new project.
ProjectInput project_for_input(const std::string& input, const MeshInputOptions& mesh);

}  // namespace coverit::cli
