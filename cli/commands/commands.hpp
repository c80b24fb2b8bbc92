#pragma once
// Every coverit subcommand: one file in cli/commands/ each, registered here.
#include <CLI/CLI.hpp>

#include "cli/cli_common.hpp"

namespace coverit::cli {

void register_info(CLI::App& app, GlobalOptions& g);
void register_convert(CLI::App& app, GlobalOptions& g);
void register_nest(CLI::App& app, GlobalOptions& g);

/// Adds every subcommand, in the order --help lists them.
inline void register_commands(CLI::App& app, GlobalOptions& g) {
  register_info(app, g);
  register_convert(app, g);
  register_nest(app, g);
}

}  // namespace coverit::cli
