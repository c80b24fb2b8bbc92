// coverit: the command line of Cover-it.
#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

#include "cli/cli_common.hpp"
#include "cli/commands/commands.hpp"
#include "core/common/error.hpp"

int main(int argc, char** argv) {
  using namespace coverit::cli;
  CLI::App app{"Cover-it: cover a 3D print with real material (felt, fur, leather, paper, vinyl).", "coverit"};
  app.set_version_flag("--version", std::string("coverit ") + COVERIT_VERSION);
  app.require_subcommand(1);
  GlobalOptions g;
  app.add_flag("-v,--verbose", g.verbose, "Log stages and timings to stderr");
  register_commands(app, g);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own exit code (cut: 3 on a device failure)
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kUsage;
  } catch (const coverit::UserError& e) {
    std::cerr << "coverit: error: " << e.what() << "\n";
    return kUserError;
  } catch (const coverit::Cancelled&) {
    std::cerr << "coverit: cancelled\n";
    return kUserError;
  } catch (const std::bad_alloc&) {
    std::cerr << "coverit: error: out of memory\n";
    return kUserError;
  } catch (const std::exception& e) {
    std::cerr << "coverit: internal error: " << e.what() << "\n";
    return kInternal;
  }
  return kOk;
}
