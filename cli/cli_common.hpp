#pragma once
// What every coverit subcommand shares: mesh loading options, exit codes, verbose log.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "core/mesh/mesh_io.hpp"

namespace coverit::cli {

/// Exit codes (docs/cli.md): 0 ok, 1 bad input or user error, 2 usage error,
/// 3 device or job failure, 4 internal error (a bug: please report it).
enum ExitCode : int { kOk = 0, kUserError = 1, kUsage = 2, kDeviceFailure = 3, kInternal = 4 };

/// --unit, --size-mm, --format, --weld-mm: added to every command that loads a mesh.
struct MeshInputOptions {
  std::string unit;          // empty: the file's own unit (3MF) or mm
  std::optional<double> size_mm;
  std::string format = "auto";
  double weld_mm = 1e-6;

  void add_to(CLI::App& app);
  /// Validated LoadOptions; throws UserError naming the option on bad values.
  LoadOptions to_load_options() const;
};

/// Global flags given before or after the subcommand.
struct GlobalOptions {
  bool verbose = false;
};

/// Loads with the options and, with --verbose, logs "loaded FILE (FORMAT): N faces,
/// M vertices in T ms" and every reader warning to stderr (warnings always go there).
LoadResult load_for_cli(const std::string& file, const MeshInputOptions& in, const GlobalOptions& g);

}  // namespace coverit::cli
