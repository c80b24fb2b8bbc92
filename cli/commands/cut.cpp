// coverit cut FILE.svg --device PROFILE[@PORT] | sim:PROFILE: sends the outlines to a
// cutter (or an in-process simulator) and waits until the cutter has run all of it.
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands/commands.hpp"
#include "core/common/error.hpp"
#include "devices/driver/driver.hpp"
#include "devices/plan/svg_input.hpp"
#include "simulators/sim_server.hpp"

namespace coverit::cli {
namespace {

struct CutArgs {
  std::string file;
  std::string device;
  std::string tool = "knife";
  std::optional<double> speed, force;
  double timeout_s = 3600;
  double stall_s = 10;
  std::string record;
  std::string profiles;
  double sim_speed = 20;
  bool json = false;
};

struct DeviceExit : std::exception {};

int run_cut(const CutArgs& a, const GlobalOptions& g) {
  std::string spec = a.device;
  bool sim = false;
  if (spec.rfind("sim:", 0) == 0) {
    sim = true;
    spec = spec.substr(4);
  }
  std::string id = spec, port;
  if (const auto at = spec.find('@'); at != std::string::npos) {
    id = spec.substr(0, at);
    port = spec.substr(at + 1);
  }
  const auto dir = a.profiles.empty() ? devices::default_cutter_profile_dir() : std::filesystem::path(a.profiles);
  const devices::CutterProfile profile = devices::find_cutter_profile(dir, id);
  devices::ToolPath path;
  path.polylines = devices::read_svg_polylines(a.file);
  if (path.polylines.empty()) throw UserError(a.file, 0, "no outlines to cut (paths, polylines or polygons)");
  path.tool = a.tool;
  path.speed = a.speed;
  path.force = a.force;
  if (const std::string bad = devices::check_tool_path(profile, path); !bad.empty()) throw UserError(a.file + ": " + bad);

  std::unique_ptr<simulators::SimServer> server;
  if (sim) {
    simulators::SimOptions so;
    so.speed_factor = a.sim_speed;
    so.backpressure = profile.buffer.fill == devices::FlowControl::Enq || profile.buffer.fill == devices::FlowControl::None;
    if (profile.buffer.fill == devices::FlowControl::XonXoff && profile.serial) so.line_baud = profile.serial->baud;
    server = simulators::SimServer::on_pty(profile, so);
    port = server->path();
  }
  std::string err;
  auto transport = devices::make_transport_for(profile, port, &err);
  if (!transport) throw UserError("--device " + a.device + ": " + err);
  auto open = transport->open(devices::deadline_in(std::chrono::seconds(5)));
  if (!open.ok()) {
    std::cerr << "coverit: error: " << open.message << "\n";
    return kDeviceFailure;
  }
  auto driver = devices::make_driver(profile);
  if (!driver) throw UserError(profile.file + ": no driver for protocol '" + profile.protocol + "'");
  devices::JobControl control;
  devices::RunOptions o;
  o.deadline = devices::Clock::now() + std::chrono::milliseconds(static_cast<long>(a.timeout_s * 1000));
  o.stall_timeout = std::chrono::milliseconds(static_cast<long>(a.stall_s * 1000));
  if (g.verbose)
    o.on_progress = [](const devices::JobProgress& p) {
      std::cerr << "\rcut: " << p.paths_acked << "/" << p.paths_total << " outlines, " << p.bytes_sent << "/" << p.bytes_total << " bytes"
                << std::flush;
    };
  const devices::JobResult r = driver->run(path, *transport, control, o);
  transport->close(devices::deadline_in(std::chrono::seconds(5)));
  if (g.verbose) std::cerr << "\n";
  nlohmann::json j{{"state", devices::to_string(r.state)},
                   {"error", r.error},
                   {"device", profile.id},
                   {"port", transport->describe()},
                   {"outlines", r.progress.paths_total},
                   {"outlines_done", r.progress.paths_acked},
                   {"bytes", r.progress.bytes_sent},
                   {"seconds", r.seconds}};
  if (server) {
    server->stop();
    const auto st = server->stats();
    j["simulator"] = {{"overflows", st.overflows}, {"max_fill", st.max_fill}, {"command_errors", st.command_errors}};
    if (!a.record.empty()) {
      std::ofstream out(a.record, std::ios::binary);
      const auto rec = server->recording();
      if (a.record.size() > 4 && a.record.substr(a.record.size() - 4) == ".svg") out << rec.to_svg(profile.width_mm, std::min(profile.length_mm, 2000.0));
      else out << rec.to_json();
    }
  }
  if (a.json) std::cout << j.dump(2) << "\n";
  else if (r.ok()) std::cout << "cut " << r.progress.paths_acked << " outlines on " << profile.id << " (" << transport->describe() << ") in "
                             << r.seconds << " s\n";
  if (!r.ok()) {
    std::cerr << "coverit: cut " << devices::to_string(r.state) << ": " << r.error << "\n";
    return kDeviceFailure;
  }
  return kOk;
}

}  // namespace

void register_cut(CLI::App& app, GlobalOptions& g) {
  auto args = std::make_shared<CutArgs>();
  CLI::App* sub = app.add_subcommand("cut", "Send outlines (SVG) to a cutter; sim:PROFILE cuts on a simulator");
  sub->add_option("FILE", args->file, "SVG with the outlines (paths with M/L/H/V/Z, polylines, polygons), in mm")->required();
  sub->add_option("--device", args->device, "PROFILE[@PORT] (PORT: /dev/ttyUSB0, /dev/pts/N, tcp:HOST:PORT, usb:BUS:ADDR, file:PATH) or sim:PROFILE")
      ->required();
  sub->add_option("--tool", args->tool, "Tool of the profile (knife, pen)");
  sub->add_option("--speed", args->speed, "Speed in the profile's unit");
  sub->add_option("--force", args->force, "Force in the profile's unit");
  sub->add_option("--timeout", args->timeout_s, "Fail the job after this many seconds");
  sub->add_option("--stall", args->stall_s, "Fail when the device shows no sign of life this long (s)");
  sub->add_option("--record", args->record, "With sim: write the simulator's recording (.json or .svg)");
  sub->add_option("--sim-speed", args->sim_speed, "With sim: motion runs this many times faster");
  sub->add_option("--profiles", args->profiles, "Folder of cutter profiles");
  sub->add_flag("--json", args->json, "Print one JSON object");
  sub->callback([args, &g] {
    const int rc = run_cut(*args, g);
    if (rc != kOk) throw CLI::RuntimeError(rc);
  });
}

}  // namespace coverit::cli
