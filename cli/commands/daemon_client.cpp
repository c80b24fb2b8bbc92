// The coveritd client commands: coverit send DIR|FILE --device NAME, coverit jobs,
// coverit watch JOB, coverit cancel|pause|resume|restart JOB. They find the daemon
// through its data folder (DATA_DIR/port and DATA_DIR/token) unless --port/--token-file
// say otherwise. Exit codes as every command: 1 a request the daemon refused (4xx),
// 3 the daemon unreachable or the job failed.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <nlohmann/json.hpp>

#include "cli/commands/commands.hpp"
#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "jobs/client.hpp"
#include "jobs/config.hpp"

namespace coverit::cli {
namespace {

namespace fs = std::filesystem;

struct DaemonArgs {
  std::string data_dir;    // empty: coveritd's default
  std::optional<int> port; // absent: DATA_DIR/port, else 8787
  std::string host = "127.0.0.1";
  std::string token_file;  // empty: DATA_DIR/token
  double timeout_s = 30;   // each request (s)

  void add_to(CLI::App& app) {
    app.add_option("--data-dir", data_dir, "coveritd's data folder (its port and token files; default ~/.local/share/coveritd)");
    app.add_option("--port", port, "coveritd's port (default: DATA_DIR/port, else 8787)");
    app.add_option("--host", host, "coveritd's address");
    app.add_option("--token-file", token_file, "File with the API token (default DATA_DIR/token)");
    app.add_option("--timeout", timeout_s, "Give up on a request after this many seconds");
  }

  jobs::ClientOptions options() const {
    const fs::path dir = data_dir.empty() ? jobs::default_data_dir() : fs::path(data_dir);
    jobs::ClientOptions o;
    o.host = host;
    if (port) {
      o.port = *port;
    } else if (std::ifstream in(dir / "port"); in) {
      if (!(in >> o.port)) throw UserError((dir / "port").string(), 1, "not a port number");
    }
    const fs::path tf = token_file.empty() ? dir / "token" : fs::path(token_file);
    std::ifstream t(tf);
    if (!t) throw UserError(tf.string(), 0, "cannot read the API token (is coveritd started with this --data-dir?)");
    std::getline(t, o.token);
    if (!(timeout_s > 0)) throw UserError("--timeout: a number of seconds > 0");
    o.timeout = std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000));
    return o;
  }
};

struct Failure {
  int code;
};

// The reply's JSON, or an exit with the daemon's message.
nlohmann::json expect_ok(const jobs::HttpReply& r) {
  if (r.status == 0) {
    std::cerr << "coverit: error: " << r.error << "\n";
    throw Failure{kDeviceFailure};
  }
  const auto j = r.json();
  if (r.status >= 300) {
    std::string msg = r.body;
    if (j.is_object() && j.contains("error")) msg = j["error"].value("code", "") + ": " + j["error"].value("message", "");
    std::cerr << "coverit: coveritd refused (" << r.status << "): " << msg << "\n";
    throw Failure{r.status >= 500 ? kDeviceFailure : kUserError};
  }
  return j;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string progress_text(const nlohmann::json& j) {
  const auto& p = j["progress"];
  char buf[160];
  if (j["kind"] == "cut")
    std::snprintf(buf, sizeof buf, "%zu/%zu paths", p["paths_acked"].get<std::size_t>(), p["paths_total"].get<std::size_t>());
  else if (j["kind"] == "print")
    std::snprintf(buf, sizeof buf, "%zu/%zu lines", p["lines_acked"].get<std::size_t>(), p["lines_total"].get<std::size_t>());
  else
    std::snprintf(buf, sizeof buf, "%s", p["stage"].get<std::string>().c_str());
  return buf;
}

struct SendArgs {
  DaemonArgs daemon;
  std::string input;
  std::string device;
  std::string printer;
  int priority = 0;
  std::optional<std::size_t> sheet;
  std::string material;
  std::optional<double> size_mm;
  std::optional<double> sheet_width_mm;
  std::string print_material;
  bool y_up = false;
  bool json = false;
};

std::int64_t submit(const jobs::ClientOptions& o, nlohmann::json body) {
  const auto j = expect_ok(jobs::http_request(o, "POST", "/api/v1/jobs", body.dump()));
  return j["id"].get<std::int64_t>();
}

nlohmann::json file_field(const fs::path& f) {
  return {{"name", f.filename().string()}, {"content_base64", jobs::encode_base64(read_file_bytes(f))}};
}

int run_send(const SendArgs& a) {
  const jobs::ClientOptions o = a.daemon.options();
  nlohmann::json options = nlohmann::json::object();
  if (a.sheet) options["sheet"] = *a.sheet;
  std::vector<std::int64_t> ids;
  const fs::path in(a.input);
  auto is_mesh = [](const std::string& n) {
    for (const char* e : {".stl", ".obj", ".off", ".ply", ".3mf"})
      if (ends_with(n, e)) return true;
    return false;
  };
  if (fs::is_directory(in)) {
    // A `coverit cover` folder: its layout to the cutter, its G-code (if any) to the printer.
    fs::path layout;
    for (const char* n : {"layout.json", "layout.svg"})
      if (fs::exists(in / n)) {
        layout = in / n;
        break;
      }
    if (!a.device.empty()) {
      if (layout.empty()) throw UserError(a.input, 0, "no layout.json or layout.svg in the folder to cut");
      ids.push_back(submit(o, {{"kind", "cut"}, {"device", a.device}, {"priority", a.priority}, {"options", options}, {"file", file_field(layout)}}));
    }
    if (!a.printer.empty()) {
      fs::path gcode;
      for (const auto& e : fs::directory_iterator(in))
        if (e.path().extension() == ".gcode") gcode = e.path();
      if (gcode.empty()) throw UserError(a.input, 0, "no .gcode in the folder to print (slice print.3mf with `coverit slice` first)");
      ids.push_back(submit(o, {{"kind", "print"}, {"device", a.printer}, {"priority", a.priority}, {"file", file_field(gcode)}}));
    }
    if (ids.empty()) throw UserError(a.input + ": give --device CUTTER and/or --printer PRINTER");
  } else {
    if (!fs::is_regular_file(in)) throw UserError(a.input, 0, "no such file or folder");
    const std::string name = in.filename().string();
    if (is_mesh(name)) {
      nlohmann::json po = nlohmann::json::object();
      if (!a.material.empty()) po["material"] = a.material;
      if (a.size_mm) po["size_mm"] = *a.size_mm;
      if (a.sheet_width_mm) po["sheet_width_mm"] = *a.sheet_width_mm;
      if (a.y_up) po["up"] = "+y";  // the prepare job writes print.stl standing on the bed
      const auto prep = submit(o, {{"kind", "prepare"}, {"priority", a.priority}, {"options", po}, {"file", file_field(in)}});
      ids.push_back(prep);
      if (!a.device.empty()) ids.push_back(submit(o, {{"kind", "cut"}, {"device", a.device}, {"priority", a.priority}, {"depends_on", prep}}));
      // The etched print: sliced on the daemon with the printer profile's settings.
      if (!a.printer.empty()) {
        nlohmann::json pp = {{"up", "z"}};  // already standing (prepare's "up")
        if (!a.print_material.empty()) pp["material"] = a.print_material;
        ids.push_back(submit(o, {{"kind", "print"}, {"device", a.printer}, {"priority", a.priority}, {"depends_on", prep}, {"options", pp}}));
      }
    } else {
      const bool gcode = ends_with(name, ".gcode");
      const std::string device = gcode && !a.printer.empty() ? a.printer : a.device;
      if (device.empty()) throw UserError("--device: name the device to send " + a.input + " to");
      ids.push_back(submit(o, {{"kind", gcode ? "print" : "cut"}, {"device", device}, {"priority", a.priority}, {"options", options}, {"file", file_field(in)}}));
    }
  }
  if (a.json) std::cout << nlohmann::json{{"jobs", ids}}.dump() << "\n";
  else
    for (auto id : ids) std::cout << "queued job " << id << "\n";
  return kOk;
}

int run_jobs(const DaemonArgs& d, bool json) {
  const auto j = expect_ok(jobs::http_request(d.options(), "GET", "/api/v1/jobs"));
  if (json) {
    std::cout << j.dump(2) << "\n";
    return kOk;
  }
  std::printf("%5s  %-8s %-12s %-12s %-20s %s\n", "id", "kind", "state", "device", "progress", "error");
  for (const auto& job : j["jobs"])
    std::printf("%5lld  %-8s %-12s %-12s %-20s %s\n", static_cast<long long>(job["id"].get<std::int64_t>()), job["kind"].get<std::string>().c_str(),
                job["state"].get<std::string>().c_str(), job["device"].get<std::string>().c_str(), progress_text(job).c_str(),
                job["error"].get<std::string>().c_str());
  return kOk;
}

int run_watch(const DaemonArgs& d, std::int64_t id, double max_s) {
  const jobs::ClientOptions o = d.options();
  const std::string path = "/api/v1/jobs/" + std::to_string(id);
  nlohmann::json job = expect_ok(jobs::http_request(o, "GET", path));
  const auto t0 = std::chrono::steady_clock::now();
  auto show = [&](const nlohmann::json& j) {
    const double f = j["progress"]["fraction"].get<double>();
    const int w = 30, n = static_cast<int>(f * w + 0.5);
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::string eta = "--";
    if (f > 0.01 && f < 1) eta = std::to_string(static_cast<int>(el * (1 - f) / f)) + " s";
    std::cerr << "\rjob " << id << " " << j["state"].get<std::string>() << " " << j["progress"]["stage"].get<std::string>() << " ["
              << std::string(static_cast<std::size_t>(std::max(0, std::min(w, n))), '#') << std::string(static_cast<std::size_t>(w - std::max(0, std::min(w, n))), '.')
              << "] " << static_cast<int>(f * 100) << "% " << progress_text(j) << " ETA " << eta << "   " << std::flush;
  };
  // A job an unplug interrupted resumes by itself when its device is back: keep watching.
  auto final_job = [](const nlohmann::json& j) {
    const std::string s = j["state"];
    if (s == "interrupted") return !(j.contains("interrupted_by") && j["interrupted_by"] == "unplug");
    return s == "done" || s == "failed" || s == "cancelled";
  };
  show(job);
  if (!final_job(job)) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long long>(max_s * 1000));
    jobs::ClientOptions so = o;
    so.timeout = std::chrono::milliseconds(static_cast<long long>(max_s * 1000));
    const auto r = jobs::read_events(so, "/api/v1/events?since=0&job=" + std::to_string(id), deadline, [&](const std::string&, const nlohmann::json&) {
      const auto cur = jobs::http_request(o, "GET", path);
      if (cur.status == 200) job = cur.json();
      show(job);
      return !final_job(job);
    });
    if (r.status != 200) expect_ok(r);
    job = expect_ok(jobs::http_request(o, "GET", path));
  }
  show(job);
  std::cerr << "\n";
  if (job["state"] == "done") return kOk;
  std::cerr << "coverit: job " << id << " " << job["state"].get<std::string>() << ": " << job["error"].get<std::string>() << "\n";
  return kDeviceFailure;
}


// Downloads every artifact of a job into `dir` (names as the daemon gives them; the
// newest of each name), each written atomically.
int run_artifacts(const DaemonArgs& d, std::int64_t id, const std::string& dir) {
  const jobs::ClientOptions o = d.options();
  const std::string base = "/api/v1/jobs/" + std::to_string(id) + "/artifacts";
  const auto list = expect_ok(jobs::http_request(o, "GET", base));
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw UserError(dir, 0, "cannot create the folder: " + ec.message());
  std::set<std::string> seen;
  for (const auto& a : list["artifacts"]) {
    const std::string name = a["name"].get<std::string>();
    if (!seen.insert(name).second) continue;
    // The daemon names artifacts itself; refuse anything that would leave the folder.
    if (name.empty() || name.find('/') != std::string::npos || name.find('\\') != std::string::npos || name[0] == '.')
      throw UserError("job " + std::to_string(id) + ": artifact name '" + name + "' is not a plain file name");
    const auto r = jobs::http_request(o, "GET", base + "/" + name);
    if (r.status != 200) expect_ok(r);
    write_file_atomically(fs::path(dir) / name, r.body);
    std::cout << (fs::path(dir) / name).string() << " (" << r.body.size() << " bytes)\n";
  }
  return kOk;
}

void add_client_command(CLI::App& app, const std::string& op, const std::string& help) {
  struct A {
    DaemonArgs d;
    std::int64_t id = 0;
  };
  auto a = std::make_shared<A>();
  CLI::App* sub = app.add_subcommand(op, help);
  sub->add_option("JOB", a->id, "Job id")->required()->check(CLI::PositiveNumber);
  a->d.add_to(*sub);
  sub->callback([a, op] {
    try {
      const auto j = expect_ok(jobs::http_request(a->d.options(), "POST", "/api/v1/jobs/" + std::to_string(a->id) + "/" + op));
      std::cout << "job " << a->id << ": " << j["state"].get<std::string>() << (op == "cancel" && j["state"] != "cancelled" ? " (cancelling)" : "") << "\n";
    } catch (const Failure& f) {
      throw CLI::RuntimeError(f.code);
    }
  });
}

int run_daemon_devices(const DaemonArgs& d, bool json) {
  const auto j = expect_ok(jobs::http_request(d.options(), "GET", "/api/v1/devices"));
  if (json) {
    std::cout << j.dump(2) << "\n";
    return kOk;
  }
  std::printf("%-14s %-8s %-10s %-24s %-22s %5s %6s\n", "device", "kind", "status", "profile", "port", "job", "queued");
  for (const auto& dev : j["devices"]) {
    std::string port = dev["port"].get<std::string>();
    if (dev["simulated"] == true && port != "sim") port += " (sim)";
    if (dev.contains("port_now") && dev["port_now"].is_string() && dev["port_now"] != dev["port"] && !dev["port_now"].get<std::string>().empty())
      port += " -> " + dev["port_now"].get<std::string>();
    const auto job = dev["job"].get<std::int64_t>();
    std::printf("%-14s %-8s %-10s %-24s %-22s %5s %6zu\n", dev["name"].get<std::string>().c_str(), dev["kind"].get<std::string>().c_str(),
                dev["status"].get<std::string>().c_str(), dev["profile"].get<std::string>().c_str(), port.c_str(),
                job ? std::to_string(job).c_str() : "-", dev["queued"].get<std::size_t>());
  }
  return kOk;
}

}  // namespace

std::function<void(bool json)> add_daemon_devices_options(CLI::App& sub) {
  auto a = std::make_shared<DaemonArgs>();
  a->add_to(sub);
  return [a](bool json) {
    try {
      run_daemon_devices(*a, json);
    } catch (const Failure& f) {
      throw CLI::RuntimeError(f.code);
    }
  };
}

void register_daemon_client(CLI::App& app, GlobalOptions&) {
  {
    auto a = std::make_shared<SendArgs>();
    CLI::App* sub = app.add_subcommand("send", "Queue a job on coveritd: a layout (.json/.svg) or G-code file, a mesh (prepare, then cut), or a `cover` folder");
    sub->add_option("INPUT", a->input, "layout.json|.svg (cut), .gcode (print), mesh (prepare, then cut on --device and print on --printer), or a folder of `coverit cover`")->required();
    sub->add_option("--device", a->device, "Configured device to cut on (or print on, for a .gcode file)");
    sub->add_option("--printer", a->printer, "Configured printer for the folder's (or file's) G-code");
    sub->add_option("--priority", a->priority, "Higher runs first on its device (-1000..1000)");
    sub->add_option("--sheet", a->sheet, "Layout .json: the sheet to cut (0-based)");
    sub->add_option("--material", a->material, "Mesh: the material preset (default felt)");
    sub->add_option("--size-mm", a->size_mm, "Mesh: scale so the largest extent is this many mm");
    sub->add_option("--sheet-width-mm", a->sheet_width_mm, "Mesh: width of the roll the patches are laid out on, mm (default 500; use the cutter's)");
    sub->add_option("--print-material", a->print_material, "Mesh with --printer: the printer profile's material to slice with (default pla)");
    sub->add_flag("--y-up", a->y_up, "Mesh with --printer: the model's up axis is Y (OBJ, glTF habit)");
    sub->add_flag("--json", a->json, "Print {\"jobs\": [ids]}");
    a->daemon.add_to(*sub);
    sub->callback([a] {
      try {
        run_send(*a);
      } catch (const Failure& f) {
        throw CLI::RuntimeError(f.code);
      }
    });
  }
  {
    auto a = std::make_shared<DaemonArgs>();
    auto json = std::make_shared<bool>(false);
    CLI::App* sub = app.add_subcommand("jobs", "List coveritd's jobs");
    sub->add_flag("--json", *json, "Print the daemon's JSON");
    a->add_to(*sub);
    sub->callback([a, json] {
      try {
        run_jobs(*a, *json);
      } catch (const Failure& f) {
        throw CLI::RuntimeError(f.code);
      }
    });
  }
  {
    struct A {
      DaemonArgs d;
      std::int64_t id = 0;
      double max_s = 72 * 3600;
    };
    auto a = std::make_shared<A>();
    CLI::App* sub = app.add_subcommand("watch", "Follow a coveritd job to its end (progress bar with stage and ETA); exit 0 when done, 3 otherwise");
    sub->add_option("JOB", a->id, "Job id")->required()->check(CLI::PositiveNumber);
    sub->add_option("--max-seconds", a->max_s, "Stop watching after this long (s)");
    a->d.add_to(*sub);
    sub->callback([a] {
      int rc = kOk;
      try {
        rc = run_watch(a->d, a->id, a->max_s);
      } catch (const Failure& f) {
        rc = f.code;
      }
      if (rc != kOk) throw CLI::RuntimeError(rc);
    });
  }
  {
    struct A {
      DaemonArgs d;
      std::int64_t id = 0;
      std::string out;
    };
    auto a = std::make_shared<A>();
    CLI::App* sub = app.add_subcommand("artifacts", "Download the outputs of a coveritd job (layout.svg, print.stl, recordings) into a folder");
    sub->add_option("JOB", a->id, "Job id")->required()->check(CLI::PositiveNumber);
    sub->add_option("--out", a->out, "Folder to write them to")->required();
    a->d.add_to(*sub);
    sub->callback([a] {
      try {
        run_artifacts(a->d, a->id, a->out);
      } catch (const Failure& f) {
        throw CLI::RuntimeError(f.code);
      }
    });
  }
  add_client_command(app, "cancel", "Cancel a coveritd job (a running one stops within a second)");
  add_client_command(app, "pause", "Pause a running cut or print on coveritd");
  add_client_command(app, "resume", "Resume a paused job, or an interrupted one from where it stopped");
  add_client_command(app, "restart", "Queue an interrupted, failed or cancelled job again from the start");
}

}  // namespace coverit::cli
