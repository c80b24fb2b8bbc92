// coveritd: the Cover-it job controller daemon (docs/daemon.md): a durable job queue in
// SQLite, one worker per configured device, a prepare pool, recovery after a crash, and
// an HTTP/JSON API on 127.0.0.1.
#include <CLI/CLI.hpp>

#include <signal.h>

#include <iostream>
#include <thread>

#include "core/common/error.hpp"
#include "jobs/api_server.hpp"
#include "jobs/config.hpp"
#include "jobs/controller.hpp"
#include "jobs/jobs_library.hpp"
#include "jobs/spool.hpp"
#include "jobs/store.hpp"

namespace {

struct Args {
  std::string config;
  std::optional<int> port;
  std::string data_dir;
  std::string bind;
  bool dry_run = false;
  std::optional<double> sim_speed;
  std::string web_dir;     // --web-dir (default: next to the binary)
  std::string models_dir;  // --models-dir (default: the build's data/meshes)
  std::string argv0;
};

int run_daemon(const Args& a) {
  using namespace coverit::jobs;
  DaemonConfig c = load_config(a.config);
  if (a.port) {
    if (*a.port < 0 || *a.port > 65535) throw coverit::UserError("--port: an integer 0..65535");
    c.port = *a.port;
  }
  if (!a.data_dir.empty()) c.data_dir = a.data_dir;
  if (c.data_dir.empty()) c.data_dir = default_data_dir();
  if (!a.bind.empty()) c.bind = a.bind;
  if (a.dry_run) c.dry_run = true;
  if (a.sim_speed) {
    if (!(*a.sim_speed > 0)) throw coverit::UserError("--sim-speed: a number > 0");
    c.sim_speed = *a.sim_speed;
  }
  const std::string token = load_or_make_token(c.data_dir);
  Store store(c.data_dir / "jobs.db");
  Spool spool(c.data_dir / "spool");
  ControllerOptions co;
  co.work_root = c.data_dir / "jobs";
  co.dry_run = c.dry_run;
  co.sim_speed = c.sim_speed;
  co.prepare_threads = c.prepare_threads;
  co.port_poll = std::chrono::milliseconds(static_cast<long long>(c.port_poll_ms));
  co.cutter_profiles = c.cutter_profiles;
  co.printer_profiles = c.printer_profiles;
  co.sim_faults = c.sim_faults;
  co.fault_log = c.data_dir / "sim_faults.jsonl";
  Controller controller(store, spool, c.devices, co);
  ApiOptions ao;
  ao.bind = c.bind;
  ao.port = c.port;
  ao.max_body_bytes = static_cast<std::size_t>(c.max_body_mb * 1024 * 1024);
  ao.token = token;
  ao.projects.root = c.data_dir / "projects";
  ao.projects.models_dir = a.models_dir.empty() ? std::filesystem::path(COVERIT_MODELS_DIR) : std::filesystem::path(a.models_dir);
  ao.projects.web_dir = a.web_dir.empty() ? default_web_dir(a.argv0) : std::filesystem::path(a.web_dir);
  if (!a.web_dir.empty() && !std::filesystem::exists(ao.projects.web_dir / "index.html"))
    throw coverit::UserError("--web-dir", 0, "'" + a.web_dir + "' has no index.html (build the web UI: cmake --build build --target web)");
  ApiServer server(controller, store, spool, ao);
  const int port = server.bind();
  write_file_durably(c.data_dir / "port", std::to_string(port) + "\n");
  controller.start();

  // SIGINT/SIGTERM: stop serving, interrupt the running jobs (resumable), exit 0.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  std::thread waiter([&] {
    int sig = 0;
    sigwait(&set, &sig);
    server.stop();
  });
  std::cerr << "coveritd: listening on http://" << c.bind << ":" << port << "/api/v1/ with " << c.devices.size() << " devices"
            << (c.dry_run ? " (dry run: simulators)" : "") << ", data in " << c.data_dir.string() << "\n";
  if (!ao.projects.web_dir.empty())
    std::cerr << "coveritd: web UI on http://" << c.bind << ":" << port << "/ (token: " << (c.data_dir / "token").string() << ")\n";
  server.serve();
  controller.stop();
  if (waiter.joinable()) {
    ::kill(::getpid(), SIGTERM);  // wakes sigwait when serve() ended for another reason
    waiter.join();
  }
  std::cerr << "coveritd: stopped\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Block the stop signals in every thread; one thread waits for them (no global state).
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  CLI::App app{"coveritd: the Cover-it job controller (durable queue, device workers, HTTP API).", "coveritd"};
  app.set_version_flag("--version", std::string("coveritd ") + COVERIT_VERSION + " (" + coverit::jobs::library_description() + ")");
  Args a;
  {
    std::error_code ec;  // the binary itself (argv[0] may be a bare name found on PATH)
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    a.argv0 = !ec ? self.string() : (argc > 0 ? argv[0] : "coveritd");
  }
  app.add_option("--config", a.config, "Configuration file (JSON: devices, port, data_dir, dry_run; docs/daemon.md)")->required();
  app.add_option("--port", a.port, "HTTP port on the bind address (0: any free port, written to DATA_DIR/port)");
  app.add_option("--data-dir", a.data_dir, "Folder of the job database, spool and token (default ~/.local/share/coveritd)");
  app.add_option("--bind", a.bind, "Listen address (default 127.0.0.1)");
  app.add_option("--web-dir", a.web_dir, "Folder of the built web UI served at / (default: BIN/../web or BIN/../share/coverit/web)");
  app.add_option("--models-dir", a.models_dir, "Folder of the bundled models a project can be made from by name (bunny.obj, ...)");
  app.add_flag("--dry-run", a.dry_run, "Replace every device by its simulator");
  app.add_option("--sim-speed", a.sim_speed, "Simulators run this many times faster than the real machine");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help, version or the usage error
    return rc == 0 ? 0 : 2;      // usage errors exit 2, as every Cover-it command
  }
  try {
    return run_daemon(a);
  } catch (const coverit::UserError& e) {
    std::cerr << "coveritd: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "coveritd: error: " << e.what() << "\n";
    return 3;
  }
}
