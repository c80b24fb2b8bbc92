// coverit print FILE --printer PROFILE@PORT | sim:PROFILE [--resume JOURNAL]: streams
// G-code to a Marlin printer (cli/print_stream.hpp). A .3mf/.stl input is sliced first
// (PrusaSlicer) with the printer profile's settings for --material, to FILE.gcode, then
// streamed.
#include <iostream>

#include "cli/commands/commands.hpp"
#include "cli/print_stream.hpp"
#include "core/common/error.hpp"
#include "core/print/slicer.hpp"
#include "devices/profile/printer_slicer_settings.hpp"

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
  auto y_up = std::make_shared<bool>(false);
  auto engine = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("print", "Stream G-code to a Marlin 3D printer (sim:PROFILE prints on a simulator)");
  sub->add_option("FILE", a->gcode_file, "G-code to print (.gcode)")->required();
  sub->add_option("--printer", a->printer, "PROFILE@PORT (PORT: /dev/ttyACM0, /dev/ttyUSB0, /dev/pts/N) or sim:PROFILE")->required();
  sub->add_option("--material", *material, "Material of the printer profile (used when slicing)");
  sub->add_flag("--y-up", *y_up, "With a 3MF/STL: the model's +Y is up (stand it on the bed)");
  sub->add_option("--engine", *engine, "With a 3MF/STL: PrusaSlicer executable (default: $COVERIT_PRUSA_SLICER, else PATH)");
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
  sub->callback([a, material, y_up, engine, &g] {
    if (a->sim_speed <= 0) throw UserError("--sim-speed must be above 0");
    if (has_ext(a->gcode_file, ".3mf") || has_ext(a->gcode_file, ".stl")) {
      if (!a->resume.empty()) throw UserError("--resume: give the G-code file the journal was written for, not the model");
      std::string spec = a->printer.rfind("sim:", 0) == 0 ? a->printer.substr(4) : a->printer;
      spec = spec.substr(0, spec.find('@'));
      const auto dir = a->profiles_dir.empty() ? devices::default_printer_profile_dir() : std::filesystem::path(a->profiles_dir);
      const devices::PrinterProfile p = devices::find_printer_profile(dir, spec);
      const SlicerSettings s = devices::slicer_settings(p, devices::printer_material(p, *material));
      SliceOptions o;
      o.engine = *engine;
      o.up = *y_up ? UpAxis::Y : UpAxis::Z;
      std::filesystem::path out = a->gcode_file;
      out.replace_extension(".gcode");
      o.output = out;
      SliceResult r;
      try {
        r = slice(a->gcode_file, s, o);
      } catch (const SliceError& e) {
        std::cerr << "coverit: error: " << e.what() << "\n";
        const bool users = e.kind() == SliceErrorKind::EngineMissing || e.kind() == SliceErrorKind::BadModel ||
                           e.kind() == SliceErrorKind::TooLarge;
        throw CLI::RuntimeError(users ? kUserError : kDeviceFailure);
      }
      if (!a->json)
        std::cout << r.gcode.string() << ": sliced by " << (r.engine_version.empty() ? "PrusaSlicer" : r.engine_version) << ", "
                  << r.layer_count << " layers, " << r.gcode_lines << " lines\n";
      a->gcode_file = r.gcode.string();
    }
    const int rc = stream_gcode_file(*a, g);
    if (rc != kOk) throw CLI::RuntimeError(rc);
  });
}

}  // namespace coverit::cli
