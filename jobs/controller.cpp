#include "jobs/controller.hpp"

#include <algorithm>
#include <thread>

namespace coverit::jobs {

namespace {

bool set_state(Job& j, JobState to) {
  if (!can_transition(j.state, to)) return false;
  j.state = to;
  return true;
}

}  // namespace

Controller::Controller(Store& store, const Spool& spool, std::vector<DeviceConfig> devices, ControllerOptions options)
    : store_(store), spool_(spool), devices_(std::move(devices)), options_(std::move(options)) {
  if (options_.sim_faults.enabled)
    fault_log_ = std::make_unique<FaultLog>(options_.fault_log.empty() ? options_.work_root.parent_path() / "sim_faults.jsonl" : options_.fault_log);
}

Controller::~Controller() { stop(); }

const DeviceConfig* Controller::find_device(const std::string& name) const {
  for (const auto& d : devices_)
    if (d.name == name) return &d;
  return nullptr;
}

void Controller::recover() {
  for (JobState s : {JobState::Preparing, JobState::Running, JobState::Paused}) {
    for (Job j : store_.list_in_state(s)) {
      j.state = JobState::Interrupted;
      j.error = "the daemon stopped while the job was " + to_string(s) + " (last acknowledged: " + std::to_string(j.progress.paths_acked) +
                " paths, " + std::to_string(j.progress.lines_acked) + " lines)";
      store_.update(j);
      if (j.kind == JobKind::Prepare) {  // prepare jobs simply run again
        j.state = JobState::Queued;
        j.progress = {};
        store_.update(j);
      }
    }
  }
}

void Controller::start() {
  {
    std::lock_guard lock(mu_);
    if (started_) return;
    started_ = true;
    recover();
    for (const auto& d : devices_) store_.put_device({d.name, d.kind, d.profile, d.port, "idle", 0});
    try {
      usb_ids_ = profile_usb_ids(options_.cutter_profiles, options_.printer_profiles);
    } catch (const std::exception&) {
      usb_ids_.clear();  // the profiles were checked when the config was read; detection by USB id is then off
    }
  }
  // Which devices are there before any job is taken (and jobs a previous run left
  // interrupted by an unplug resume when their device is back).
  if (options_.port_poll.count() > 0) poll_devices();
  std::lock_guard lock(mu_);
  for (const auto& d : devices_) threads_.emplace_back([this, name = d.name] { worker(name); });
  unsigned n = options_.prepare_threads ? options_.prepare_threads : std::max(1u, std::thread::hardware_concurrency());
  for (unsigned i = 0; i < n; ++i) threads_.emplace_back([this] { worker(""); });
  if (options_.port_poll.count() > 0) threads_.emplace_back([this] { watch_ports(); });
}

void Controller::stop() {
  {
    std::lock_guard lock(mu_);
    if (stopping_ || !started_) {
      stopping_ = true;
      return;
    }
    stopping_ = true;
    for (auto& [id, c] : active_) c->shutdown();
  }
  cv_.notify_all();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

void Controller::wake() { cv_.notify_all(); }

bool Controller::take_next(const std::string& device, Job& out) {
  // Called with mu_ held. An unplugged device takes nothing until it is back.
  if (auto it = present_.find(device); !device.empty() && it != present_.end() && !it->second) return false;
  for (Job j : store_.queued_for(device)) {
    if (j.depends_on) {
      const auto dep = store_.get(j.depends_on);
      if (!dep || dep->state == JobState::Failed || dep->state == JobState::Cancelled) {
        j.state = JobState::Failed;
        j.error = "job " + std::to_string(j.depends_on) + (dep ? " it depends on ended " + to_string(dep->state) : " it depends on does not exist");
        j.finished_ms = now_ms();
        store_.update(j);
        continue;
      }
      if (dep->state != JobState::Done) continue;  // wait for it
      if (j.input.hash.empty()) {  // take the dependency's output as input
        const std::string want = j.kind == JobKind::Cut ? "layout.svg" : "print.stl";
        for (const auto& a : dep->artifacts)
          if (a.name == want) j.input = a;
        if (j.input.hash.empty()) {
          j.state = JobState::Failed;
          j.error = "job " + std::to_string(j.depends_on) + " made no " + want;
          j.finished_ms = now_ms();
          store_.update(j);
          continue;
        }
      }
    }
    set_state(j, j.kind == JobKind::Prepare ? JobState::Preparing : JobState::Running);
    j.runs += 1;
    if (!j.started_ms) j.started_ms = now_ms();
    j.error.clear();
    store_.update(j);
    out = std::move(j);
    return true;
  }
  return false;
}

void Controller::worker(std::string device) {
  std::unique_lock lock(mu_);
  while (!stopping_) {
    Job j;
    bool got = false;
    try {
      got = take_next(device, j);
    } catch (const std::exception&) {
      got = false;  // the store is busy or broken: try again after the wait
    }
    if (!got) {
      cv_.wait_for(lock, options_.idle_wait);
      continue;
    }
    auto control = std::make_shared<RunControl>();
    active_[j.id] = control;
    if (!device.empty()) {
      active_on_[device] = j.id;
      const int n = ++active_count_[device];
      max_active_[device] = std::max(max_active_[device], n);
      try {
        const DeviceConfig* d = find_device(device);
        store_.put_device({d->name, d->kind, d->profile, d->port, "busy", 0});
      } catch (const std::exception&) {
      }
    }
    lock.unlock();
    const std::int64_t id = j.id;
    try {
      run(std::move(j));
    } catch (const std::exception&) {
      // The store failed mid-run: the job stays active there and becomes interrupted on
      // the next start; this worker carries on.
      std::lock_guard relock(mu_);
      active_.erase(id);
    }
    lock.lock();
    if (!device.empty()) {
      --active_count_[device];
      active_on_.erase(device);
      try {
        const DeviceConfig* d = find_device(device);
        const auto pr = present_.find(device);
        store_.put_device({d->name, d->kind, d->profile, d->port, pr != present_.end() && !pr->second ? "unplugged" : "idle", 0});
      } catch (const std::exception&) {
      }
    }
    lock.unlock();
    cv_.notify_all();  // dependents on other devices may run now
    lock.lock();
  }
}

void Controller::run(Job job) {
  std::shared_ptr<RunControl> control;
  {
    std::lock_guard lock(mu_);
    control = active_[job.id];
  }
  ExecContext ctx;
  if (const DeviceConfig* d = find_device(job.device)) ctx.device = *d;
  ctx.simulate = options_.dry_run || ctx.device.simulated();
  ctx.sim_speed = options_.sim_speed;
  ctx.work_dir = options_.work_root / std::to_string(job.id);
  ctx.cutter_profiles = options_.cutter_profiles;
  ctx.printer_profiles = options_.printer_profiles;
  ctx.spool = &spool_;
  ctx.control = control.get();
  if (options_.sim_faults.enabled) {
    ctx.sim_faults = &options_.sim_faults;
    ctx.fault_log = fault_log_.get();
  }
  auto last_write = std::chrono::steady_clock::now() - std::chrono::hours(1);
  std::size_t last_paths = job.progress.paths_acked;
  ctx.on_progress = [&](const Progress& p) {
    // Every confirmed cut path is written at once (resume starts after it); print and
    // prepare progress at most every 250 ms (the print journal is the resume point).
    const auto now = std::chrono::steady_clock::now();
    const bool path_step = p.paths_acked != last_paths;
    if (!path_step && now - last_write < std::chrono::milliseconds(250)) return;
    last_write = now;
    last_paths = p.paths_acked;
    std::lock_guard lock(mu_);
    auto cur = store_.get(job.id);
    if (!cur) return;
    cur->progress = p;
    try {
      store_.update(*cur);
    } catch (const std::exception&) {
    }
  };
  {
    std::lock_guard lock(mu_);  // a device found by its serial number: where it is now
    if (auto it = port_now_.find(job.device); it != port_now_.end() && !it->second.empty()) ctx.device.port = it->second;
  }
  ExecResult r;
  switch (job.kind) {
    case JobKind::Cut: r = run_cut_job(job, ctx); break;
    case JobKind::Print: r = run_print_job(job, ctx); break;
    case JobKind::Prepare: r = run_prepare_job(job, ctx); break;
  }
  // Unplugged mid-run: the watcher stopped the driver, or the driver failed first and the
  // port is gone (looked for up to unplug_grace). Either way the job is interrupted, with
  // its confirmed paths / journal kept, and resumes when the device is back.
  bool unplugged = false;
  if (!job.device.empty() && !control->cancelled() && !control->shutting_down() && r.state != JobState::Done) {
    if (control->unplugged() && r.state != JobState::Done) unplugged = true;
    else if ((r.state == JobState::Failed || r.state == JobState::Interrupted) && options_.port_poll.count() > 0 &&
             port_gone(ctx.device, options_.unplug_grace)) {
      unplugged = true;
      on_unplug(job.device, "the port vanished during job " + std::to_string(job.id));
    }
    if (unplugged) {
      r.error = "device " + job.device + " unplugged during the job" + (r.error.empty() ? "" : " (" + r.error + ")");
      r.state = JobState::Interrupted;
    }
  }
  std::lock_guard lock(mu_);
  active_.erase(job.id);
  auto cur = store_.get(job.id);
  if (!cur) return;
  Job& j = *cur;
  if (control->cancelled() && r.state != JobState::Done) r.state = JobState::Cancelled;
  if (j.state == JobState::Paused && r.state == JobState::Done) j.state = JobState::Running;
  j.progress = r.progress;
  j.error = r.error;
  for (auto& a : r.artifacts) j.artifacts.push_back(a);
  if (!set_state(j, r.state)) {
    j.state = JobState::Failed;
    if (j.error.empty()) j.error = "internal: no transition to " + to_string(r.state);
  }
  if (is_final(j.state)) j.finished_ms = now_ms();
  j.resume = false;
  j.interrupted_by = unplugged ? "unplug" : "";
  store_.update(j);
  // Back already (re-plugged while the driver was stopping): resume at once.
  if (unplugged && present_[job.device]) {
    j.state = JobState::Queued;
    j.resume = true;
    j.interrupted_by.clear();
    store_.update(j);
  }
}

OpResult Controller::error(int http, std::string code, std::string message) const {
  OpResult r;
  r.http = http;
  r.code = std::move(code);
  r.message = std::move(message);
  return r;
}

OpResult Controller::check(const Job& job, bool has_file) const {
  if (job.kind == JobKind::Prepare) {
    if (!job.device.empty()) return error(400, "bad_request", "a prepare job runs on no device: leave 'device' out");
  } else {
    const DeviceConfig* d = find_device(job.device);
    if (!d) return error(404, "unknown_device", "no device '" + job.device + "' is configured");
    const std::string want = job.kind == JobKind::Cut ? "cutter" : "printer";
    if (d->kind != want) return error(400, "bad_request", "device '" + job.device + "' is a " + d->kind + ", a " + to_string(job.kind) + " job needs a " + want);
  }
  if (job.depends_on) {
    if (!store_.get(job.depends_on)) return error(404, "not_found", "field 'depends_on': no job " + std::to_string(job.depends_on));
  } else if (!has_file) {
    return error(400, "bad_request", "a job needs a file (or 'depends_on' a job that makes it)");
  }
  return {};
}

OpResult Controller::submit(Job job) {
  if (OpResult c = check(job, !job.input.hash.empty()); !c.ok()) return c;
  job.state = JobState::Queued;
  job.id = 0;
  job.progress = {};
  job.artifacts.clear();
  job.runs = 0;
  job.resume = false;
  job.created_ms = job.started_ms = job.finished_ms = 0;
  OpResult r;
  {
    std::lock_guard lock(mu_);
    const auto id = store_.insert(job);
    r.job = *store_.get(id);
  }
  wake();
  return r;
}

OpResult Controller::cancel(std::int64_t id) {
  std::unique_lock lock(mu_);
  auto j = store_.get(id);
  if (!j) return error(404, "not_found", "no job " + std::to_string(id));
  if (is_active(j->state)) {
    if (auto it = active_.find(id); it != active_.end()) it->second->cancel();
    OpResult r;
    r.http = 202;  // the worker records "cancelled" when the driver has stopped
    r.job = *j;
    return r;
  }
  if (!set_state(*j, JobState::Cancelled)) return error(409, "conflict", "job " + std::to_string(id) + " is " + to_string(j->state) + ": nothing to cancel");
  j->finished_ms = now_ms();
  store_.update(*j);
  OpResult r;
  r.job = *j;
  lock.unlock();
  wake();  // its dependents fail now
  return r;
}

OpResult Controller::pause(std::int64_t id) {
  std::lock_guard lock(mu_);
  auto j = store_.get(id);
  if (!j) return error(404, "not_found", "no job " + std::to_string(id));
  auto it = active_.find(id);
  if (j->kind == JobKind::Prepare || it == active_.end() || !set_state(*j, JobState::Paused))
    return error(409, "conflict", "job " + std::to_string(id) + " is " + to_string(j->state) + ": only a running cut or print pauses");
  it->second->pause();
  store_.update(*j);
  OpResult r;
  r.job = *j;
  return r;
}

OpResult Controller::resume(std::int64_t id) {
  std::unique_lock lock(mu_);
  auto j = store_.get(id);
  if (!j) return error(404, "not_found", "no job " + std::to_string(id));
  if (j->state == JobState::Paused) {
    auto it = active_.find(id);
    if (it == active_.end()) return error(409, "conflict", "job " + std::to_string(id) + " has no worker");
    set_state(*j, JobState::Running);
    it->second->resume();
    store_.update(*j);
  } else if (j->state == JobState::Interrupted) {
    set_state(*j, JobState::Queued);
    j->resume = j->kind != JobKind::Prepare;
    j->interrupted_by.clear();  // queued: it runs once its device is there
    store_.update(*j);
  } else {
    return error(409, "conflict", "job " + std::to_string(id) + " is " + to_string(j->state) + ": only a paused or interrupted job resumes");
  }
  OpResult r;
  r.job = *j;
  lock.unlock();
  wake();
  return r;
}

OpResult Controller::restart(std::int64_t id) {
  std::unique_lock lock(mu_);
  auto j = store_.get(id);
  if (!j) return error(404, "not_found", "no job " + std::to_string(id));
  if (!set_state(*j, JobState::Queued))
    return error(409, "conflict", "job " + std::to_string(id) + " is " + to_string(j->state) + ": only an interrupted, failed or cancelled job restarts");
  j->resume = false;
  j->interrupted_by.clear();
  j->progress = {};
  j->error.clear();
  j->finished_ms = 0;
  std::error_code ec;
  std::filesystem::remove_all(options_.work_root / std::to_string(id), ec);  // the old journal
  store_.update(*j);
  OpResult r;
  r.job = *j;
  lock.unlock();
  wake();
  return r;
}

std::vector<DeviceStatus> Controller::device_status() const {
  std::lock_guard lock(mu_);
  std::vector<DeviceStatus> out;
  for (const auto& d : devices_) {
    DeviceStatus s;
    s.config = d;
    s.simulated = options_.dry_run || d.simulated();
    s.port_now = d.port;
    if (auto it = port_now_.find(d.name); it != port_now_.end() && !it->second.empty()) s.port_now = it->second;
    if (auto pr = present_.find(d.name); pr != present_.end() && !pr->second) {
      s.status = "unplugged";
      if (auto a = active_on_.find(d.name); a != active_on_.end()) s.job = a->second;  // still stopping
    } else if (auto it = active_on_.find(d.name); it != active_on_.end()) {
      s.job = it->second;
      const auto j = store_.get(s.job);
      s.status = j && j->state == JobState::Paused ? "paused" : "busy";
    } else {
      s.status = "idle";
    }
    s.queued = store_.queued_for(d.name).size();
    out.push_back(std::move(s));
  }
  return out;
}

int Controller::max_active(const std::string& device) const {
  std::lock_guard lock(mu_);
  auto it = max_active_.find(device);
  return it == max_active_.end() ? 0 : it->second;
}

}  // namespace coverit::jobs

namespace coverit::jobs {

// ---- Device detection: unplug and re-plug ----

bool Controller::port_gone(const DeviceConfig& d, std::chrono::milliseconds grace) const {
  if (options_.dry_run || d.simulated()) return false;
  const auto deadline = std::chrono::steady_clock::now() + grace;
  for (;;) {
    const Enumeration e = needs_enumeration(d) ? enumerate_ports() : Enumeration{};
    if (!locate(d, e, usb_ids_).present) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void Controller::poll_devices() {
  std::lock_guard poll_lock(poll_mu_);
  bool need = false;
  for (const auto& d : devices_) need = need || (!options_.dry_run && needs_enumeration(d));
  const Enumeration e = need ? enumerate_ports() : Enumeration{};
  for (const auto& d : devices_) {
    if (options_.dry_run || d.simulated()) continue;
    // A list that could not be made says nothing about the devices found through it.
    if (needs_enumeration(d) && !(d.port.rfind("usb", 0) == 0 ? e.usb_error : e.serial_error).empty()) continue;
    const Presence p = locate(d, e, usb_ids_);
    bool known = false, was = false;
    {
      std::lock_guard lock(mu_);
      const auto it = present_.find(d.name);
      known = it != present_.end();
      was = known && it->second;
      if (p.present) port_now_[d.name] = p.port;
    }
    if (p.present && (!known || !was)) on_replug(d.name);
    else if (!p.present && (!known || was)) on_unplug(d.name, p.why);
  }
}

void Controller::watch_ports() {
  std::unique_lock lock(mu_);
  while (!stopping_) {
    cv_.wait_for(lock, options_.port_poll, [this] { return stopping_; });
    if (stopping_) break;
    lock.unlock();
    try {
      poll_devices();
    } catch (const std::exception&) {
      // the store is busy: the next poll tries again
    }
    lock.lock();
  }
}

void Controller::on_unplug(const std::string& device, const std::string& why) {
  std::shared_ptr<RunControl> control;
  {
    std::lock_guard lock(mu_);
    const auto was = present_.find(device);
    const bool known_gone = was != present_.end() && !was->second;  // the watcher and a failing run may both see it
    present_[device] = false;
    if (auto it = active_on_.find(device); it != active_on_.end())
      if (auto a = active_.find(it->second); a != active_.end()) control = a->second;
    const DeviceConfig* d = find_device(device);
    if (!known_gone) try {
      store_.put_device({d->name, d->kind, d->profile, d->port, "unplugged", 0});
      store_.add_event(0, "device", {{"device", device}, {"status", "unplugged"}, {"why", why}});
    } catch (const std::exception&) {
    }
  }
  if (control) control->unplug();  // the driver stops within a second; run() records "interrupted"
}

void Controller::on_replug(const std::string& device) {
  {
    std::lock_guard lock(mu_);
    present_[device] = true;
    const DeviceConfig* d = find_device(device);
    try {
      store_.put_device({d->name, d->kind, d->profile, d->port, active_on_.count(device) ? "busy" : "idle", 0});
      store_.add_event(0, "device", {{"device", device}, {"status", "present"}, {"port", port_now_[device]}});
      // Jobs an unplug interrupted continue where they stopped.
      for (Job j : store_.list_in_state(JobState::Interrupted)) {
        if (j.device != device || j.interrupted_by != "unplug") continue;
        j.state = JobState::Queued;
        j.resume = true;
        j.interrupted_by.clear();
        store_.update(j);
      }
    } catch (const std::exception&) {
    }
  }
  wake();
}

nlohmann::json Controller::ports_json() const {
  const Enumeration e = enumerate_ports();
  nlohmann::json ports = nlohmann::json::array(), devs = nlohmann::json::array();
  for (const auto& p : detect_ports(e, devices_, usb_ids_)) ports.push_back(to_json(p));
  for (const auto& d : devices_) {
    const bool sim = options_.dry_run || d.simulated();
    const Presence p = sim ? Presence{} : locate(d, e, usb_ids_);
    devs.push_back({{"name", d.name}, {"profile", d.profile}, {"port", d.port}, {"serial_number", d.serial_number}, {"simulated", sim},
                    {"present", p.present}, {"port_now", p.present ? p.port : ""}, {"why", p.why}});
  }
  return {{"ports", ports}, {"devices", devs}, {"serial_error", e.serial_error}, {"usb_error", e.usb_error}};
}

}  // namespace coverit::jobs
