#pragma once
// Every coverit subcommand: one file in cli/commands/ each, registered here.
#include <CLI/CLI.hpp>
#include <functional>

#include "cli/cli_common.hpp"

namespace coverit::cli {

void register_info(CLI::App& app, GlobalOptions& g);
void register_convert(CLI::App& app, GlobalOptions& g);
void register_cover(CLI::App& app, GlobalOptions& g);
void register_devices(CLI::App& app, GlobalOptions& g);
void register_cut(CLI::App& app, GlobalOptions& g);
void register_plan(CLI::App& app, GlobalOptions& g);
void register_offset(CLI::App& app, GlobalOptions& g);
void register_simplify(CLI::App& app, GlobalOptions& g);
void register_etch(CLI::App& app, GlobalOptions& g);
void register_segment(CLI::App& app, GlobalOptions& g);
void register_flatten(CLI::App& app, GlobalOptions& g);
void register_guide(CLI::App& app, GlobalOptions& g);
void register_nest(CLI::App& app, GlobalOptions& g);
void register_slice(CLI::App& app, GlobalOptions& g);
void register_print(CLI::App& app, GlobalOptions& g);
/// send, jobs, watch, cancel, pause, resume, restart: clients of coveritd.
void register_daemon_client(CLI::App& app, GlobalOptions& g);
/// `coverit devices --daemon`: adds the daemon connection options (--data-dir, --port,
/// --host, --token-file, --timeout) to `sub`; the function lists the daemon's devices.
std::function<void(bool json)> add_daemon_devices_options(CLI::App& sub);

/// Adds every subcommand, in the order --help lists them.
inline void register_commands(CLI::App& app, GlobalOptions& g) {
  register_info(app, g);
  register_convert(app, g);
  register_cover(app, g);
  register_devices(app, g);
  register_cut(app, g);
  register_plan(app, g);
  register_offset(app, g);
  register_simplify(app, g);
  register_etch(app, g);
  register_segment(app, g);
  register_flatten(app, g);
  register_guide(app, g);
  register_nest(app, g);
  register_slice(app, g);
  register_print(app, g);
  register_daemon_client(app, g);
}

}  // namespace coverit::cli
