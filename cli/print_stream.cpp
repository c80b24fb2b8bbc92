#include "cli/print_stream.hpp"

#include <iostream>
#include <thread>
#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "devices/driver/marlin_driver.hpp"
#include "devices/transport/transport.hpp"
#include "simulators/marlin_sim.hpp"

namespace coverit::cli {

int stream_gcode_file(const StreamRequest& a, const GlobalOptions& g) {
  using namespace devices;
  std::string spec = a.printer;
  const bool sim = spec.rfind("sim:", 0) == 0;
  if (sim) spec = spec.substr(4);
  std::string id = spec, port;
  if (const auto at = spec.find('@'); at != std::string::npos) {
    id = spec.substr(0, at);
    port = spec.substr(at + 1);
  }
  if (!sim && port.empty()) throw UserError("--printer " + a.printer + ": give PROFILE@PORT (e.g. prusa-mk3s@/dev/ttyACM0) or sim:PROFILE");
  const auto dir = a.profiles_dir.empty() ? default_printer_profile_dir() : std::filesystem::path(a.profiles_dir);
  const PrinterProfile profile = find_printer_profile(dir, id);
  const GcodeProgram program = load_gcode(a.gcode_file);
  if (program.lines.empty()) throw UserError(a.gcode_file, 0, "no G-code commands");

  std::size_t from_line = 0;
  std::string preamble;
  if (!a.resume.empty()) {
    const PrintJournal j = read_journal(a.resume);
    if (j.file_hash != program.hash || j.file_bytes != program.bytes)
      throw UserError(a.resume, 0, "journal is of another file (" + j.gcode_file + "), not " + a.gcode_file);
    if (j.status == JournalStatus::Done) throw UserError(a.resume, 0, "the journal's job is done: nothing to resume");
    if (j.line >= program.lines.size()) throw UserError(a.resume, 0, "field 'line' is past the end of " + a.gcode_file);
    if (j.status == JournalStatus::Printing)
      std::cerr << "coverit: the job of " << a.resume << " was interrupted (the host stopped while printing); resuming it\n";
    from_line = j.line;
    preamble = resume_preamble(j, profile);
    std::cerr << "coverit: resuming layer " << j.layer << " at byte " << j.byte_offset << " (Z " << j.state.z << " mm)\n";
  }
  const std::string journal = !a.journal.empty() ? a.journal : !a.resume.empty() ? a.resume : a.gcode_file + ".journal.json";

  std::unique_ptr<simulators::MarlinSimServer> server;
  if (sim) {
    simulators::MarlinSimOptions so;
    so.speed_factor = a.sim_speed;
    so.baud = a.sim_baud > 0 ? a.sim_baud : profile.serial.baud;
    so.dtr_reset = profile.serial.dtr_reset;
    server = simulators::MarlinSimServer::on_pty(profile, so);
    port = server->path();
  }
  LineSettings ls;
  ls.baud = (port.rfind("/dev/pts/", 0) == 0) ? 115200 : profile.serial.baud;
  auto transport = port.rfind("/dev/pts/", 0) == 0 ? make_termios_transport(port, ls) : make_serialport_transport(port, ls);
  const IoStatus open = transport->open(deadline_in(std::chrono::seconds(5)));
  if (!open.ok()) {
    std::cerr << "coverit: error: " << transport->describe() << ": " << open.message << "\n";
    return kDeviceFailure;
  }
  MarlinOptions mo;
  mo.deadline = Clock::now() + std::chrono::milliseconds(static_cast<long long>(a.timeout_s * 1000));
  mo.ok_timeout = std::chrono::milliseconds(static_cast<long long>(a.ok_timeout_s * 1000));
  mo.dead_timeout = std::chrono::milliseconds(static_cast<long long>(a.dead_timeout_s * 1000));
  mo.start_timeout = std::chrono::milliseconds(static_cast<long long>((profile.serial.boot_s + 3) * 1000));
  mo.windowing = !a.ping_pong;
  mo.journal = journal;
  if (g.verbose || !a.json)
    mo.on_progress = [](const PrintProgress& p) {
      std::cerr << "\rprint: " << p.lines_acked << "/" << p.lines_total << " lines, layer " << p.layer << "/" << p.layers_total
                << ", byte " << p.byte_offset << "/" << p.bytes_total << ", nozzle " << static_cast<int>(p.nozzle_c) << " C"
                << std::flush;
    };
  MarlinSession session(*transport, profile, mo);
  const std::string err = session.connect(Clock::now() + std::chrono::seconds(30));
  PrintResult r;
  if (!err.empty()) {
    r.state = PrintState::Failed;
    r.error = err;
  } else {
    for (const auto& c : session.info().missing)
      std::cerr << "coverit: warning: the firmware does not report capability " << c << " (the profile expects it)\n";
    PrintControl control;
    r = session.print(program, from_line, preamble, control);
  }
  if (mo.on_progress) std::cerr << "\n";
  // On the simulator, let the planner finish what it was given.
  std::size_t moves = 0;
  if (server) {
    for (int i = 0; i < 3000 && !server->with([](const simulators::MarlinSim& s) { return s.idle(); }); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    moves = server->with([](const simulators::MarlinSim& s) { return s.moves().size(); });
  }
  transport->close(deadline_in(std::chrono::seconds(2)));
  if (server) server->stop();
  nlohmann::json j{{"state", to_string(r.state)},
                   {"error", r.error},
                   {"printer", profile.id},
                   {"port", transport->describe()},
                   {"firmware", session.info().firmware},
                   {"advanced_ok", session.info().advanced_ok},
                   {"lines", r.progress.lines_total},
                   {"lines_done", r.progress.lines_acked},
                   {"layers", r.progress.layers_total},
                   {"layer", r.progress.layer},
                   {"resends", r.progress.resends},
                   {"nudges", r.progress.nudges},
                   {"probes", r.progress.probes},
                   {"seconds", r.seconds},
                   {"journal", journal}};
  if (server) j["simulator"] = {{"moves", moves}};
  if (a.json) std::cout << j.dump(2) << "\n";
  else if (r.ok())
    std::cout << "printed " << r.progress.lines_acked << " lines (" << r.progress.layers_total << " layers) on " << profile.id << " ("
              << transport->describe() << ") in " << r.seconds << " s\n";
  if (!r.ok()) {
    std::cerr << "coverit: print " << to_string(r.state) << ": " << r.error << "\n";
    if (r.state == PrintState::Interrupted) std::cerr << "coverit: resume with --resume " << journal << "\n";
    return kDeviceFailure;
  }
  return kOk;
}

}  // namespace coverit::cli
