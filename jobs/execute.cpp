#include "jobs/execute.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/print/stand_up.hpp"
#include "core/common/error.hpp"
#include "core/export/drawing.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/print/slicer.hpp"
#include "core/project/pipeline.hpp"
#include "devices/driver/gcode_program.hpp"
#include "devices/driver/print_journal.hpp"
#include "devices/plan/layout_input.hpp"
#include "devices/plan/plan.hpp"
#include "devices/plan/svg_input.hpp"
#include "devices/profile/printer_slicer_settings.hpp"
#include "simulators/marlin_sim.hpp"
#include "simulators/sim_server.hpp"

namespace coverit::jobs {

namespace fs = std::filesystem;

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

ExecResult failed(std::string why, Progress p = {}) {
  ExecResult r;
  r.state = JobState::Failed;
  r.error = std::move(why);
  r.progress = std::move(p);
  return r;
}

std::string input_bytes(const Job& job, const ExecContext& ctx) {
  if (job.input.hash.empty()) throw UserError("job " + std::to_string(job.id) + ": no input file");
  return ctx.spool->read(job.input.hash);
}

// The tool paths of a cut input, in run order.
std::vector<devices::ToolPath> cut_steps(const Job& job, const std::string& text, const devices::CutterProfile& profile) {
  const std::string& name = job.input.name;
  std::size_t sheet_index = 0;
  if (job.options.contains("sheet")) {
    if (!job.options["sheet"].is_number_unsigned()) throw UserError(name + ": option 'sheet' must be a sheet index ≥ 0");
    sheet_index = job.options["sheet"].get<std::size_t>();
  }
  devices::LayoutSheet sheet;
  std::vector<devices::PolylineMm> raw;
  if (ends_with(name, ".json")) {
    const auto sheets = devices::parse_layout(text, name);
    if (sheet_index >= sheets.size())
      throw UserError(name + ": option 'sheet' is " + std::to_string(sheet_index) + " but the layout has " + std::to_string(sheets.size()) + " sheets");
    sheet = sheets[sheet_index];
  } else if (ends_with(name, ".svg")) {
    if (devices::is_layout_svg(text)) sheet = devices::parse_layout_svg(text, name);
    else raw = devices::parse_svg_polylines(text, name);
  } else {
    throw UserError(name + ": a cut job takes a layout .json or an .svg");
  }
  std::vector<devices::ToolPath> steps;
  if (!sheet.outlines.empty()) {
    devices::PlanOptions po;
    steps = devices::plan_cuts(sheet, profile, po).steps;
  }
  if (!raw.empty()) {
    devices::ToolPath t;
    t.polylines = std::move(raw);
    t.tool = "knife";
    steps.push_back(std::move(t));
  }
  if (steps.empty()) throw UserError(name + ": no outlines to cut");
  for (const auto& s : steps)
    if (const std::string bad = devices::check_tool_path(profile, s); !bad.empty()) throw UserError(name + ": " + bad);
  return steps;
}

JobState from_driver(devices::JobState s) {
  switch (s) {
    case devices::JobState::Done: return JobState::Done;
    case devices::JobState::Cancelled: return JobState::Cancelled;
    case devices::JobState::Failed: return JobState::Failed;
  }
  return JobState::Failed;
}

}  // namespace

ExecResult run_cut_job(const Job& job, const ExecContext& ctx) {
  Progress prog = job.progress;
  prog.stage = "cut";
  try {
    const auto dir = ctx.cutter_profiles.empty() ? devices::default_cutter_profile_dir() : ctx.cutter_profiles;
    const devices::CutterProfile profile = devices::find_cutter_profile(dir, ctx.device.profile);
    std::vector<devices::ToolPath> steps = cut_steps(job, input_bytes(job, ctx), profile);
    std::size_t total = 0;
    for (const auto& s : steps) total += s.polylines.size();
    std::size_t skip = job.resume ? std::min(job.progress.paths_acked, total) : 0;
    prog.paths_total = total;
    prog.paths_acked = skip;
    prog.fraction = total ? static_cast<double>(skip) / static_cast<double>(total) : 0;
    if (ctx.on_progress) ctx.on_progress(prog);

    std::unique_ptr<simulators::SimServer> server;
    std::string port = ctx.device.port;
    if (ctx.simulate) {
      simulators::SimOptions so;
      so.speed_factor = ctx.sim_speed;
      so.backpressure = profile.buffer.fill == devices::FlowControl::Enq || profile.buffer.fill == devices::FlowControl::None;
      if (profile.buffer.fill == devices::FlowControl::XonXoff && profile.serial) so.line_baud = profile.serial->baud;
      if (ctx.sim_faults) apply_sim_faults(*ctx.sim_faults, job, ctx.device.name, ctx.fault_log, so);
      server = simulators::SimServer::on_pty(profile, so);
      port = server->path();
    }
    std::string err;
    auto transport = devices::make_transport_for(profile, port, &err);
    if (!transport) return failed(ctx.device.name + ": " + err, prog);
    const auto open = transport->open(devices::deadline_in(std::chrono::seconds(5)));
    if (!open.ok()) return failed(ctx.device.name + ": " + transport->describe() + ": " + open.message, prog);
    auto driver = devices::make_driver(profile);
    if (!driver) return failed(profile.file + ": no driver for protocol '" + profile.protocol + "'", prog);

    devices::RunOptions o;
    o.deadline = devices::Clock::now() + std::chrono::milliseconds(static_cast<long long>(ctx.timeout_s * 1000));
    o.stall_timeout = std::chrono::seconds(10);
    std::size_t base = skip;  // paths confirmed before the current step's run
    o.on_progress = [&](const devices::JobProgress& p) {
      const std::size_t acked = base + p.paths_acked;
      if (acked == prog.paths_acked) return;
      prog.paths_acked = acked;
      prog.fraction = total ? static_cast<double>(acked) / static_cast<double>(total) : 1;
      if (ctx.on_progress) ctx.on_progress(prog);
    };
    ExecResult r;
    r.state = JobState::Done;
    std::size_t k = skip;
    for (auto& step : steps) {
      if (k >= step.polylines.size()) {
        k -= step.polylines.size();
        continue;
      }
      step.polylines.erase(step.polylines.begin(), step.polylines.begin() + static_cast<std::ptrdiff_t>(k));
      k = 0;
      const devices::JobResult jr = driver->run(step, *transport, ctx.control->cut, o);
      base += jr.progress.paths_acked;
      prog.paths_acked = base;
      prog.fraction = total ? static_cast<double>(base) / static_cast<double>(total) : 1;
      if (!jr.ok()) {
        r.state = from_driver(jr.state);
        r.error = jr.error;
        break;
      }
    }
    transport->close(devices::deadline_in(std::chrono::seconds(5)));
    if (server) {
      server->stop();
      r.artifacts.push_back(ctx.spool->put("recording.json", server->recording().to_json()));
    }
    if (r.state == JobState::Cancelled && ctx.control->shutting_down()) {
      r.state = JobState::Interrupted;
      r.error = "the daemon stopped during the cut";
    }
    if (r.state == JobState::Done) prog.fraction = 1;
    r.progress = prog;
    return r;
  } catch (const std::exception& e) {
    return failed(e.what(), prog);
  }
}

ExecResult run_print_job(const Job& job, const ExecContext& ctx) {
  using namespace devices;
  Progress prog = job.progress;
  prog.stage = "print";
  try {
    const bool model = ends_with(job.input.name, ".stl") || ends_with(job.input.name, ".3mf");
    if (!model && !ends_with(job.input.name, ".gcode") && !ends_with(job.input.name, ".gco") && !ends_with(job.input.name, ".g"))
      throw UserError(job.input.name + ": a print job takes G-code (.gcode) or a model to slice (.stl, .3mf)");
    const auto dir = ctx.printer_profiles.empty() ? default_printer_profile_dir() : ctx.printer_profiles;
    const PrinterProfile profile = find_printer_profile(dir, ctx.device.profile);
    fs::create_directories(ctx.work_dir);
    const fs::path gcode = ctx.work_dir / "input.gcode";
    const fs::path journal = ctx.work_dir / "print.journal.json";
    // The journal names this file and its hash: write it once per job (same bytes each run).
    if (!fs::exists(gcode)) {
      if (model) {  // slice with the profile's settings for options.material (default pla)
        prog.stage = "slice";
        if (ctx.on_progress) ctx.on_progress(prog);
        std::string material = "pla";
        if (job.options.contains("material")) {
          if (!job.options["material"].is_string()) throw UserError(job.input.name + ": option 'material' must be a printer material name");
          material = job.options["material"].get<std::string>();
        }
        const fs::path model_file = ctx.work_dir / ("model" + fs::path(job.input.name).extension().string());
        write_file_durably(model_file, input_bytes(job, ctx));
        SliceOptions so;
        so.output = ctx.work_dir / "sliced.gcode";
        if (job.options.contains("up")) {
          const auto& up = job.options["up"];
          if (!up.is_string() || (up != "y" && up != "z")) throw UserError(job.input.name + ": option 'up' must be \"y\" or \"z\"");
          so.up = up == "y" ? UpAxis::Y : UpAxis::Z;
        }
        so.progress = [&](std::string_view, double) { return !ctx.control->cancelled() && !ctx.control->shutting_down(); };
        const SliceResult sr = slice(model_file, slicer_settings(profile, printer_material(profile, material)), so);
        const std::string bytes = read_file_bytes(sr.gcode);
        write_file_durably(gcode, bytes);
        prog.stage = "print";
      } else {
        write_file_durably(gcode, input_bytes(job, ctx));
      }
    }
    // The G-code this job streams (the input, or what the slicer made of it) is kept as
    // the artifact print.gcode, once per job (a resumed run streams the same file).
    std::vector<Artifact> kept;
    if (std::none_of(job.artifacts.begin(), job.artifacts.end(), [](const Artifact& a) { return a.name == "print.gcode"; }))
      kept.push_back(ctx.spool->put("print.gcode", read_file_bytes(gcode)));
    auto with_kept = [&](ExecResult r) {
      r.artifacts.insert(r.artifacts.begin(), kept.begin(), kept.end());
      return r;
    };
    const GcodeProgram program = load_gcode(gcode);
    if (program.lines.empty()) return with_kept(failed(job.input.name + ": no G-code commands", prog));
    std::size_t from_line = 0;
    std::string preamble;
    if (job.resume && fs::exists(journal)) {
      const PrintJournal j = read_journal(journal);
      if (j.file_hash != program.hash) return with_kept(failed(journal.string() + ": journal of another file", prog));
      if (j.status != JournalStatus::Done && j.line < program.lines.size()) {
        from_line = j.line;
        preamble = resume_preamble(j, profile);
      }
    }
    prog.lines_total = program.lines.size();
    prog.lines_acked = from_line;
    if (ctx.on_progress) ctx.on_progress(prog);

    std::unique_ptr<simulators::MarlinSimServer> server;
    std::string port = ctx.device.port;
    if (ctx.simulate) {
      simulators::MarlinSimOptions so;
      so.speed_factor = ctx.sim_speed;
      so.dtr_reset = profile.serial.dtr_reset;
      if (ctx.sim_faults)
        apply_sim_faults(*ctx.sim_faults, job, ctx.device.name, ctx.fault_log, program.lines.size() - from_line + 16, so);
      server = simulators::MarlinSimServer::on_pty(profile, so);
      port = server->path();
    }
    LineSettings ls;
    // A pseudo-terminal (a simulator, also behind a symlink) through termios; a real port
    // through libserialport.
    std::error_code pty_ec;
    const bool pty = port.rfind("/dev/pts/", 0) == 0 || fs::canonical(port, pty_ec).string().rfind("/dev/pts/", 0) == 0;
    ls.baud = pty ? 115200 : profile.serial.baud;
    auto transport = pty ? make_termios_transport(port, ls) : make_serialport_transport(port, ls);
    const IoStatus open = transport->open(deadline_in(std::chrono::seconds(5)));
    if (!open.ok()) return with_kept(failed(ctx.device.name + ": " + transport->describe() + ": " + open.message, prog));
    MarlinOptions mo;
    mo.deadline = Clock::now() + std::chrono::milliseconds(static_cast<long long>(ctx.timeout_s * 1000));
    mo.start_timeout = std::chrono::milliseconds(static_cast<long long>((profile.serial.boot_s / (ctx.simulate ? ctx.sim_speed : 1) + 3) * 1000));
    mo.journal = journal;
    const std::size_t preamble_lines = static_cast<std::size_t>(std::count(preamble.begin(), preamble.end(), '\n'));
    mo.on_progress = [&](const PrintProgress& p) {
      const std::size_t done = p.lines_acked > preamble_lines ? p.lines_acked - preamble_lines : 0;
      prog.lines_acked = std::min(prog.lines_total, from_line + done);
      prog.fraction = p.bytes_total ? static_cast<double>(p.byte_offset) / static_cast<double>(p.bytes_total) : 0;
      if (ctx.on_progress) ctx.on_progress(prog);
    };
    MarlinSession session(*transport, profile, mo);
    ExecResult r;
    const std::string err = session.connect(Clock::now() + std::chrono::seconds(30));
    PrintResult pr;
    if (!err.empty()) {
      pr.state = PrintState::Interrupted;
      pr.error = err;
    } else {
      pr = session.print(program, from_line, preamble, ctx.control->print);
    }
    if (server)
      for (int i = 0; i < 3000 && !server->with([](const simulators::MarlinSim& s) { return s.idle(); }); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    transport->close(deadline_in(std::chrono::seconds(2)));
    if (server) {
      nlohmann::json moves = nlohmann::json::array();
      server->with([&](const simulators::MarlinSim& s) {
        for (const auto& m : s.moves()) moves.push_back({m.line, m.x, m.y, m.z, m.e});
        return 0;
      });
      server->stop();
      r.artifacts.push_back(ctx.spool->put("moves.json", nlohmann::json{{"units", "mm"}, {"moves", moves}}.dump() + "\n"));
    }
    switch (pr.state) {
      case PrintState::Done: r.state = JobState::Done; break;
      case PrintState::Failed: r.state = JobState::Failed; break;
      case PrintState::Cancelled: r.state = ctx.control->shutting_down() ? JobState::Interrupted : JobState::Cancelled; break;
      case PrintState::Interrupted: r.state = JobState::Interrupted; break;
    }
    r.error = r.state == JobState::Interrupted && ctx.control->shutting_down() ? "the daemon stopped during the print" : pr.error;
    if (r.state == JobState::Done) {
      prog.lines_acked = prog.lines_total;
      prog.fraction = 1;
    }
    r.progress = prog;
    return with_kept(std::move(r));
  } catch (const std::exception& e) {
    return failed(e.what(), prog);
  }
}

ExecResult run_prepare_job(const Job& job, const ExecContext& ctx) {
  Progress prog;
  prog.stage = "load";
  try {
    fs::create_directories(ctx.work_dir);
    const std::string ext = fs::path(job.input.name).extension().string();
    const fs::path mesh_file = ctx.work_dir / ("input" + ext);
    write_file_durably(mesh_file, input_bytes(job, ctx));
    LoadOptions lo;
    if (job.options.contains("size_mm")) {
      if (!job.options["size_mm"].is_number() || !(job.options["size_mm"].get<double>() > 0))
        throw UserError(job.input.name + ": option 'size_mm' must be a number > 0");
      lo.size_mm = job.options["size_mm"].get<double>();
    }
    const LoadResult loaded = load_mesh(mesh_file, lo);
    Project project;
    if (job.options.contains("material")) {
      if (!job.options["material"].is_string()) throw UserError(job.input.name + ": option 'material' must be a preset name");
      project.material = job.options["material"].get<std::string>();
    }
    UpDirection up = UpDirection::PlusZ;
    if (job.options.contains("up")) {
      const auto& u = job.options["up"];
      const auto d = u.is_string() ? parse_up_direction(u.get<std::string>()) : std::nullopt;
      if (!d) throw UserError(job.input.name + ": option 'up' must be +x, -x, +y, -y, +z or -z");
      up = *d;
    }
    CoverOptions co;
    co.make_guide = false;
    if (job.options.contains("sheet_width_mm")) {
      const auto& w = job.options["sheet_width_mm"];
      if (!w.is_number() || !(w.get<double>() > 0)) throw UserError(job.input.name + ": option 'sheet_width_mm' must be a number of mm > 0");
      co.sheet_width_mm = w.get<double>();
    }
    co.progress = [&](std::string_view stage, double f) {
      prog.stage = std::string(stage);
      prog.fraction = f;
      if (ctx.on_progress) ctx.on_progress(prog);
      return !ctx.control->cancelled() && !ctx.control->shutting_down();
    };
    const CoverResult cr = run_cover(loaded.mesh, project, co);
    ExecResult r;
    r.state = JobState::Done;
    r.artifacts.push_back(ctx.spool->put("layout.svg", write_svg(cr.layout.drawing)));
    if (const Mesh* m = cr.print_mesh())  // standing on the bed: the model's up axis as +Z
      r.artifacts.push_back(ctx.spool->put("print.stl", write_stl_binary(stand_up(*m, up))));
    prog.stage = "done";
    prog.fraction = 1;
    r.progress = prog;
    return r;
  } catch (const Cancelled&) {
    ExecResult r;
    r.state = ctx.control->shutting_down() ? JobState::Interrupted : JobState::Cancelled;
    r.progress = prog;
    return r;
  } catch (const std::exception& e) {
    return failed(e.what(), prog);
  }
}

}  // namespace coverit::jobs
