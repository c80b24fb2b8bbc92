// coverit print FILE --printer PROFILE@PORT | sim:PROFILE [--resume JOURNAL]: streams
// G-code to a Marlin printer (cli/print_stream.hpp). A .3mf/.stl input is sliced first
// (PrusaSlicer); until the slicer is joined here such inputs are refused with a message.
#include <iostream>

#include "cli/commands/commands.hpp"
#include "cli/print_stream.hpp"
#include "core/common/error.hpp"

namespace coverit::cli {
namespace {

bool has_ext(const std::string& f, const char* ext) {
  const std::string e = ext;
  if (f.size() < e.size()) return false;
  std::string tail = f.substr(f.size() - e.size());
  for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return tail == e;
}

}  // namespace

void register_print(CLI::App& app, GlobalOptions& g) {
  auto a = std::make_shared<StreamRequest>();
  auto material = std::make_shared<std::string>("pla");
  CLI::App* sub = app.add_subcommand("print", "Stream G-code to a Marlin 3D printer (sim:PROFILE prints on a simulator)");
  sub->add_option("FILE", a->gcode_file, "G-code to print (.gcode)")->required();
  sub->add_option("--printer", a->printer, "PROFILE@PORT (PORT: /dev/ttyACM0, /dev/ttyUSB0, /dev/pts/N) or sim:PROFILE")->required();
  sub->add_option("--material", *material, "Material of the printer profile (used when slicing)");
  sub->add_option("--resume", a->resume, "Resume the interrupted job of this journal");
  sub->add_option("--journal", a->journal, "Journal file (default: FILE.journal.json)");
  sub->add_option("--timeout", a->timeout_s, "Fail the job after this many seconds");
  sub->add_option("--ok-timeout", a->ok_timeout_s, "No answer this long (s): send M105 to provoke one");
  sub->add_option("--dead-timeout", a->dead_timeout_s, "No answer this long (s): the job is interrupted");
  sub->add_option("--sim-speed", a->sim_speed, "With sim: motion and heating run this many times faster");
  sub->add_option("--sim-baud", a->sim_baud, "With sim: pace the simulated serial line at this rate");
  sub->add_flag("--ping-pong", a->ping_pong, "One line at a time even when the firmware reports ADVANCED_OK");
  sub->add_option("--profiles", a->profiles_dir, "Folder of printer profiles");
  sub->add_flag("--json", a->json, "Print one JSON object");
  sub->callback([a, material, &g] {
    if (a->sim_speed <= 0) throw UserError("--sim-speed must be above 0");
    if (has_ext(a->gcode_file, ".3mf") || has_ext(a->gcode_file, ".stl")) {
      // Hook for the slicer: slice a->gcode_file with the printer profile and *material,
      // set a->gcode_file to the G-code produced, then stream it below.
      throw UserError(a->gcode_file + ": slicing 3MF/STL is not joined to `coverit print` yet; give a .gcode file");
    }
    const int rc = stream_gcode_file(*a, g);
    if (rc != kOk) throw CLI::RuntimeError(rc);
  });
}

}  // namespace coverit::cli
