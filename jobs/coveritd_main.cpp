// coveritd: the Cover-it job controller daemon. Until the daemon issue lands it only
// answers --help and --version, and says so when started.
#include <CLI/CLI.hpp>

#include <iostream>

#include "jobs/jobs_library.hpp"

int main(int argc, char** argv) {
  CLI::App app{"coveritd: the Cover-it job controller (durable queue, device workers, HTTP API).", "coveritd"};
  app.set_version_flag("--version", std::string("coveritd ") + COVERIT_VERSION);
  CLI11_PARSE(app, argc, argv);
  std::cerr << "coveritd: the daemon is not built yet (" << coverit::jobs::library_description()
            << "); see the README's roadmap\n";
  return 2;
}
