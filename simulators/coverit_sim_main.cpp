// coverit-sim: virtual cutters and printers. Until the device issues land it only
// answers --help and --version, and says so when started.
#include <CLI/CLI.hpp>

#include <iostream>

#include "simulators/simulator_library.hpp"

int main(int argc, char** argv) {
  CLI::App app{"coverit-sim: virtual HPGL/GP-GL/GRBL cutters and Marlin printers on a pty or TCP port.",
               "coverit-sim"};
  app.set_version_flag("--version", std::string("coverit-sim ") + COVERIT_VERSION);
  CLI11_PARSE(app, argc, argv);
  std::cerr << "coverit-sim: no simulator is built yet (" << coverit::simulators::library_description()
            << "); see the README's roadmap\n";
  return 2;
}
