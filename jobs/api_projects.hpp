#pragma once
// The projects API of coveritd (docs/web.md): a project is a mesh with everything the
// user placed on it (project.json), kept under DATA_DIR/projects/ID/. The daemon keeps a
// SegmentSession per open project, so every edit (seed, seam, smoothing region,
// visibility plane, material, weights, tolerance) is answered by a warm re-segmentation
// with the new charts at once; the edit history (undo/redo) lives on the server. The
// layout (flattened patches nested on the roll) is edited by moving and rotating parts
// with an exact overlap check; the fold animation (guide.glb) and the print (offset,
// simplification, grooves: print.stl/3mf) are made on request, and a cut or print job
// can be sent to a configured device. Also serves the web UI's static files.
#include <filesystem>
#include <memory>

#include "jobs/controller.hpp"
#include "jobs/spool.hpp"

namespace httplib {
class Server;
}

namespace coverit::jobs {

struct ProjectsOptions {
  /// Projects live in root/ID/ (project.json, the mesh, meta.json, outputs); empty: no
  /// projects API.
  std::filesystem::path root;
  /// Bundled models, created by name ({"model": "bunny"} → models_dir/bunny.obj|stl|off|ply|3mf).
  std::filesystem::path models_dir;
  /// Static files served at / (the built web UI: index.html, app.js); empty or missing: none.
  std::filesystem::path web_dir;
  /// Largest extent of a bundled model, mm (the bunny is 100 mm tall in the demo).
  double model_size_mm = 100;
  /// Nesting time budget of a project's first layout, s (re-nest asks for its own).
  double nest_seconds = 1;
  /// Edits kept for undo, count.
  std::size_t max_history = 200;
};

/// The web UI folder next to a binary: BIN/../web (build tree) or BIN/../share/coverit/web
/// (installed); empty when neither holds an index.html.
std::filesystem::path default_web_dir(const std::filesystem::path& executable);

class ProjectsApi {
public:
  ProjectsApi(Controller& controller, const Spool& spool, ProjectsOptions options);
  ~ProjectsApi();
  ProjectsApi(const ProjectsApi&) = delete;
  ProjectsApi& operator=(const ProjectsApi&) = delete;

  /// Adds the routes under /api/v1/projects and the static mount of web_dir.
  void register_routes(httplib::Server& server);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coverit::jobs
