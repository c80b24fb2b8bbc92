// coverit cut FILE.svg|LAYOUT.json --device PROFILE[@PORT] | sim:PROFILE | sim-usb:PROFILE:
// sends the outlines to a cutter (or an in-process simulator) and waits until the cutter
// has run all of it. sim:PROFILE runs the simulator on a pty; sim-usb:PROFILE attaches it
// below libusb with umockdev, so the real USB transport is used (the command re-executes
// itself with libumockdev-preload when it is not preloaded yet).
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands/commands.hpp"
#include "core/common/error.hpp"
#include "devices/driver/driver.hpp"
#include "cli/plan_input.hpp"
#include "devices/plan/plan.hpp"
#include "simulators/sim_server.hpp"
#if COVERIT_HAVE_UMOCKDEV
#include "simulators/usb_sim.hpp"
#endif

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
  std::size_t sheet = 0;
  bool json = false;
  PlanCliOptions plan;
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

#if COVERIT_HAVE_UMOCKDEV
// Runs this same command again with libumockdev-preload in LD_PRELOAD; returns only when
// that cannot be done.
void reexec_with_umockdev() {
  if (std::getenv("COVERIT_UMOCKDEV_REEXEC")) return;  // tried once already
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> words;
  for (std::string w; std::getline(in, w, '\0');) words.push_back(w);
  if (words.empty()) return;
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  // A sanitizer runtime must stay first in LD_PRELOAD: find the one this process runs with.
  std::string first;
  std::ifstream maps("/proc/self/maps");
  for (std::string line; first.empty() && std::getline(maps, line);)
    if (const auto at = line.find('/'); at != std::string::npos && line.find("/libasan.so", at) != std::string::npos) first = line.substr(at) + ":";
  const char* old = std::getenv("LD_PRELOAD");
  const std::string preload = first + "libumockdev-preload.so.0" + (old && *old ? std::string(":") + old : std::string());
  ::setenv("LD_PRELOAD", preload.c_str(), 1);
  ::setenv("COVERIT_UMOCKDEV_REEXEC", "1", 1);
  ::execv("/proc/self/exe", argv.data());
}
#endif

struct DeviceExit : std::exception {};

int run_cut(const CutArgs& a, const GlobalOptions& g) {
  std::string spec = a.device;
  bool sim = false, sim_usb = false;
  if (spec.rfind("sim-usb:", 0) == 0) {
    sim_usb = true;
    spec = spec.substr(8);
  } else if (spec.rfind("sim:", 0) == 0) {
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
  // The planned tool paths (devices/plan): pen work first, then the knife, ordered,
  // looped with overcut and compensated for the drag knife where the firmware does not.
  std::vector<devices::PolylineMm> open_paths;
  const devices::LayoutSheet sheet = load_cut_sheet(a.file, a.sheet, &open_paths);
  if (sheet.outlines.empty() && open_paths.empty()) throw UserError(a.file, 0, "no outlines to cut (paths, polylines or polygons)");
  devices::PlanOptions po = a.plan.to_options(a.speed, a.force, profile);
  po.knife = a.tool;
  std::vector<devices::ToolPath> steps;
  if (!sheet.outlines.empty()) {
    devices::CutPlan plan = devices::plan_cuts(sheet, profile, po);
    for (const std::string& d : plan.diagnostics) std::cerr << "coverit: warning: " << d << "\n";
    steps = std::move(plan.steps);
  }
  if (!open_paths.empty()) {  // open SVG paths: cut as drawn
    devices::ToolPath raw;
    raw.polylines = std::move(open_paths);
    raw.tool = a.tool;
    raw.speed = a.speed;
    raw.force = a.force;
    steps.push_back(std::move(raw));
  }
  for (const devices::ToolPath& path : steps)
    if (const std::string bad = devices::check_tool_path(profile, path); !bad.empty()) throw UserError(a.file + ": " + bad);

  std::unique_ptr<simulators::SimServer> server;
#if COVERIT_HAVE_UMOCKDEV
  std::unique_ptr<simulators::UsbSimHarness> usb_sim;
  if (sim_usb) {
    if (!simulators::umockdev_preloaded()) reexec_with_umockdev();
    simulators::SimOptions so;
    so.speed_factor = a.sim_speed;
    so.backpressure = true;
    std::string why;
    usb_sim = simulators::UsbSimHarness::create(profile, so, &why);
    if (!usb_sim) throw UserError("--device " + a.device + ": " + why);
    port = "usb:" + std::to_string(usb_sim->bus()) + ":" + std::to_string(usb_sim->address());
  }
#else
  if (sim_usb) throw UserError("--device " + a.device + ": this build has no USB simulator (install libumockdev-dev and rebuild)");
#endif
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
  devices::JobResult r;
  r.state = devices::JobState::Done;
  devices::JobProgress total;
  double seconds = 0;
  for (const devices::ToolPath& path : steps) {
    r = driver->run(path, *transport, control, o);
    total.paths_total += r.progress.paths_total;
    total.paths_acked += r.progress.paths_acked;
    total.bytes_sent += r.progress.bytes_sent;
    seconds += r.seconds;
    if (!r.ok()) break;
  }
  r.progress = total;
  r.seconds = seconds;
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
  std::optional<simulators::SimStats> st;
  std::optional<simulators::Recording> rec;
  if (server) {
    server->stop();
    st = server->stats();
    rec = server->recording();
  }
#if COVERIT_HAVE_UMOCKDEV
  if (usb_sim) {
    st = usb_sim->stats();
    rec = usb_sim->recording();
  }
#endif
  if (st) {
    j["simulator"] = {{"overflows", st->overflows}, {"max_fill", st->max_fill}, {"command_errors", st->command_errors}};
    if (!a.record.empty()) {
      std::ofstream out(a.record, std::ios::binary);
      if (ends_with(a.record, ".svg")) out << rec->to_svg(profile.width_mm, std::min(profile.length_mm, 2000.0));
      else out << rec->to_json();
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
  CLI::App* sub = app.add_subcommand("cut", "Plan (devices/plan) and send a layout (JSON or SVG) to a cutter; sim:PROFILE cuts on a simulator");
  sub->add_option("FILE", args->file,
                  "SVG with the outlines (paths with M/L/H/V/Z, polylines, polygons), or a layout .json "
                  "({sheets:[{width_mm,length_mm,parts:[{id,polygon:[[x,y],...]}]}]}), in mm")
      ->required();
  sub->add_option("--device", args->device,
                  "PROFILE[@PORT] (PORT: /dev/ttyUSB0, /dev/pts/N, tcp:HOST:PORT, usb:BUS:ADDR, file:PATH), sim:PROFILE (pty "
                  "simulator) or sim-usb:PROFILE (USB simulator below libusb, umockdev)")
      ->required();
  sub->add_option("--sheet", args->sheet, "With a layout: the sheet to cut (0-based)");
  sub->add_option("--tool", args->tool, "Tool of the profile (knife, pen)");
  sub->add_option("--speed", args->speed, "Speed in the profile's unit");
  sub->add_option("--force", args->force, "Force in the profile's unit");
  sub->add_option("--timeout", args->timeout_s, "Fail the job after this many seconds");
  sub->add_option("--stall", args->stall_s, "Fail when the device shows no sign of life this long (s)");
  sub->add_option("--record", args->record, "With sim or sim-usb: write the simulator's recording (.json or .svg)");
  sub->add_option("--sim-speed", args->sim_speed, "With sim or sim-usb: motion runs this many times faster");
  sub->add_option("--profiles", args->profiles, "Folder of cutter profiles");
  sub->add_flag("--json", args->json, "Print one JSON object");
  args->plan.add_to(*sub);
  sub->callback([args, &g] {
    const int rc = run_cut(*args, g);
    if (rc != kOk) throw CLI::RuntimeError(rc);
  });
}

}  // namespace coverit::cli
