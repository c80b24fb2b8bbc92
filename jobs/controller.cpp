#include "jobs/controller.hpp"

#include <algorithm>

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
  std::lock_guard lock(mu_);
  if (started_) return;
  started_ = true;
  recover();
  for (const auto& d : devices_) {
    store_.put_device({d.name, d.kind, d.profile, d.port, "idle", 0});
    threads_.emplace_back([this, name = d.name] { worker(name); });
  }
  unsigned n = options_.prepare_threads ? options_.prepare_threads : std::max(1u, std::thread::hardware_concurrency());
  for (unsigned i = 0; i < n; ++i) threads_.emplace_back([this] { worker(""); });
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
  // Called with mu_ held.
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
        store_.put_device({d->name, d->kind, d->profile, d->port, "idle", 0});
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
  ExecResult r;
  switch (job.kind) {
    case JobKind::Cut: r = run_cut_job(job, ctx); break;
    case JobKind::Print: r = run_print_job(job, ctx); break;
    case JobKind::Prepare: r = run_prepare_job(job, ctx); break;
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
  store_.update(j);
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
    if (auto it = active_on_.find(d.name); it != active_on_.end()) {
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
