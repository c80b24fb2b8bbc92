#include "jobs/store.hpp"

#include <sqlite3.h>

#include <algorithm>

namespace coverit::jobs {

const std::vector<std::string>& store_migrations() {
  static const std::vector<std::string> m = {
      // 0 → 1: jobs and events.
      "CREATE TABLE jobs (id INTEGER PRIMARY KEY AUTOINCREMENT, kind TEXT NOT NULL, state TEXT NOT NULL,"
      " device TEXT NOT NULL, priority INTEGER NOT NULL, depends_on INTEGER NOT NULL, doc TEXT NOT NULL);"
      "CREATE TABLE events (id INTEGER PRIMARY KEY AUTOINCREMENT, job_id INTEGER NOT NULL, at_ms INTEGER NOT NULL,"
      " type TEXT NOT NULL, data TEXT NOT NULL);",
      // 1 → 2: devices, and the index the workers' queue query uses.
      "CREATE TABLE devices (name TEXT PRIMARY KEY, kind TEXT NOT NULL, profile TEXT NOT NULL, port TEXT NOT NULL,"
      " status TEXT NOT NULL, updated_ms INTEGER NOT NULL);"
      "CREATE INDEX jobs_queue ON jobs (device, state, priority DESC, id);",
  };
  return m;
}

namespace {

struct Stmt {
  sqlite3_stmt* s = nullptr;
  Stmt(sqlite3* db, const std::string& sql) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) != SQLITE_OK)
      throw StoreError(std::string("sqlite: ") + sqlite3_errmsg(db) + " in: " + sql);
  }
  ~Stmt() { sqlite3_finalize(s); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  void bind(int i, const std::string& v) { sqlite3_bind_text(s, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT); }
  void bind(int i, std::int64_t v) { sqlite3_bind_int64(s, i, v); }
  /// true: a row is there.
  bool step(sqlite3* db) {
    const int rc = sqlite3_step(s);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw StoreError(std::string("sqlite: ") + sqlite3_errmsg(db));
  }
  std::string text(int col) {
    const auto* p = sqlite3_column_text(s, col);
    return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(s, col))) : std::string();
  }
  std::int64_t integer(int col) { return sqlite3_column_int64(s, col); }
};

}  // namespace

Store::Store(const std::filesystem::path& file, int busy_timeout_ms, int migrate_to) : file_(file) {
  if (sqlite3_open_v2(file.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr) != SQLITE_OK) {
    const std::string e = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw StoreError(file.string() + ": cannot open the job database: " + e);
  }
  sqlite3_busy_timeout(db_, busy_timeout_ms);
  try {
    exec("PRAGMA journal_mode=WAL;");
    exec("PRAGMA synchronous=FULL;");
    exec("PRAGMA foreign_keys=ON;");
    migrate(migrate_to);
  } catch (const StoreError& e) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw StoreError(file.string() + ": " + e.what());
  }
}

Store::~Store() {
  if (db_) sqlite3_close(db_);
}

void Store::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string e = err ? err : "unknown error";
    sqlite3_free(err);
    throw StoreError("sqlite: " + e);
  }
}

int Store::schema_version() const {
  std::lock_guard lock(mu_);
  Stmt s(db_, "SELECT version FROM schema_version");
  return s.step(db_) ? static_cast<int>(s.integer(0)) : 0;
}

void Store::migrate(int to) {
  exec("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL);");
  int v = 0;
  {
    Stmt s(db_, "SELECT version FROM schema_version");
    if (s.step(db_)) v = static_cast<int>(s.integer(0));
    else exec("INSERT INTO schema_version (version) VALUES (0);");
  }
  const auto& m = store_migrations();
  if (v > static_cast<int>(m.size()))
    throw StoreError("schema version " + std::to_string(v) + " is newer than this coveritd (" + std::to_string(m.size()) + ")");
  for (; v < std::min(to, static_cast<int>(m.size())); ++v) {
    exec("BEGIN IMMEDIATE;");
    try {
      exec(m[static_cast<std::size_t>(v)]);
      exec("UPDATE schema_version SET version = " + std::to_string(v + 1) + ";");
      exec("COMMIT;");
    } catch (...) {
      exec("ROLLBACK;");
      throw;
    }
  }
}

std::int64_t Store::add_event_locked(std::int64_t job_id, const std::string& type, const nlohmann::json& data) {
  Stmt s(db_, "INSERT INTO events (job_id, at_ms, type, data) VALUES (?, ?, ?, ?)");
  s.bind(1, job_id);
  s.bind(2, now_ms());
  s.bind(3, type);
  s.bind(4, data.dump());
  s.step(db_);
  return sqlite3_last_insert_rowid(db_);
}

std::int64_t Store::insert(Job job) {
  std::lock_guard lock(mu_);
  exec("BEGIN IMMEDIATE;");
  try {
    job.id = 0;
    if (job.created_ms == 0) job.created_ms = now_ms();
    job.updated_ms = job.created_ms;
    {
      Stmt s(db_, "INSERT INTO jobs (kind, state, device, priority, depends_on, doc) VALUES (?, ?, ?, ?, ?, '{}')");
      s.bind(1, to_string(job.kind));
      s.bind(2, to_string(job.state));
      s.bind(3, job.device);
      s.bind(4, static_cast<std::int64_t>(job.priority));
      s.bind(5, job.depends_on);
      s.step(db_);
    }
    job.id = sqlite3_last_insert_rowid(db_);
    {
      Stmt s(db_, "UPDATE jobs SET doc = ? WHERE id = ?");
      s.bind(1, to_json(job).dump());
      s.bind(2, job.id);
      s.step(db_);
    }
    add_event_locked(job.id, "submitted", {{"job", job.id}, {"kind", to_string(job.kind)}, {"device", job.device}, {"state", to_string(job.state)}});
    exec("COMMIT;");
  } catch (...) {
    exec("ROLLBACK;");
    throw;
  }
  return job.id;
}

void Store::update(const Job& job, bool with_progress_event) {
  std::lock_guard lock(mu_);
  exec("BEGIN IMMEDIATE;");
  try {
    std::string old_state;
    {
      Stmt s(db_, "SELECT state FROM jobs WHERE id = ?");
      s.bind(1, job.id);
      if (!s.step(db_)) throw StoreError("job " + std::to_string(job.id) + " is not in the store");
      old_state = s.text(0);
    }
    Job copy = job;
    copy.updated_ms = now_ms();
    {
      Stmt s(db_, "UPDATE jobs SET state = ?, device = ?, priority = ?, depends_on = ?, doc = ? WHERE id = ?");
      s.bind(1, to_string(copy.state));
      s.bind(2, copy.device);
      s.bind(3, static_cast<std::int64_t>(copy.priority));
      s.bind(4, copy.depends_on);
      s.bind(5, to_json(copy).dump());
      s.bind(6, copy.id);
      s.step(db_);
    }
    if (old_state != to_string(copy.state))
      add_event_locked(copy.id, "state", {{"job", copy.id}, {"from", old_state}, {"state", to_string(copy.state)}, {"error", copy.error}});
    else if (with_progress_event)
      add_event_locked(copy.id, "progress",
                       {{"job", copy.id},
                        {"stage", copy.progress.stage},
                        {"fraction", copy.progress.fraction},
                        {"paths_acked", copy.progress.paths_acked},
                        {"lines_acked", copy.progress.lines_acked}});
    exec("COMMIT;");
  } catch (...) {
    exec("ROLLBACK;");
    throw;
  }
}

std::vector<Job> Store::query_jobs(const std::string& sql, const std::vector<std::string>& args) const {
  std::lock_guard lock(mu_);
  Stmt s(db_, sql);
  for (std::size_t i = 0; i < args.size(); ++i) s.bind(static_cast<int>(i + 1), args[i]);
  std::vector<Job> out;
  while (s.step(db_)) {
    try {
      out.push_back(job_from_json(nlohmann::json::parse(s.text(0))));
    } catch (const std::exception& e) {
      throw StoreError(file_.string() + ": " + e.what());
    }
  }
  return out;
}

std::optional<Job> Store::get(std::int64_t id) const {
  auto v = query_jobs("SELECT doc FROM jobs WHERE id = " + std::to_string(id), {});
  if (v.empty()) return std::nullopt;
  return v.front();
}

std::vector<Job> Store::list() const { return query_jobs("SELECT doc FROM jobs ORDER BY id", {}); }

std::vector<Job> Store::list_in_state(JobState st) const {
  return query_jobs("SELECT doc FROM jobs WHERE state = ? ORDER BY id", {to_string(st)});
}

std::vector<Job> Store::list_page(const std::vector<JobState>& states, std::int64_t after_id, std::size_t limit) const {
  std::string sql = "SELECT doc FROM jobs WHERE id > " + std::to_string(after_id);
  std::vector<std::string> args;
  if (!states.empty()) {
    sql += " AND state IN (";
    for (std::size_t i = 0; i < states.size(); ++i) {
      sql += i ? ",?" : "?";
      args.push_back(to_string(states[i]));
    }
    sql += ")";
  }
  sql += " ORDER BY id";
  if (limit) sql += " LIMIT " + std::to_string(limit);
  return query_jobs(sql, args);
}

std::vector<Job> Store::queued_for(const std::string& device) const {
  return query_jobs("SELECT doc FROM jobs WHERE device = ? AND state = 'queued' ORDER BY priority DESC, id", {device});
}

std::int64_t Store::add_event(std::int64_t job_id, const std::string& type, const nlohmann::json& data) {
  std::lock_guard lock(mu_);
  return add_event_locked(job_id, type, data);
}

std::vector<Event> Store::events_after(std::int64_t after, std::size_t limit) const {
  std::lock_guard lock(mu_);
  Stmt s(db_, "SELECT id, job_id, at_ms, type, data FROM events WHERE id > ? ORDER BY id LIMIT ?");
  s.bind(1, after);
  s.bind(2, static_cast<std::int64_t>(limit));
  std::vector<Event> out;
  while (s.step(db_)) {
    Event e;
    e.id = s.integer(0);
    e.job_id = s.integer(1);
    e.at_ms = s.integer(2);
    e.type = s.text(3);
    e.data = nlohmann::json::parse(s.text(4), nullptr, false);
    out.push_back(std::move(e));
  }
  return out;
}

void Store::put_device(const DeviceRow& d) {
  std::lock_guard lock(mu_);
  Stmt s(db_, "INSERT INTO devices (name, kind, profile, port, status, updated_ms) VALUES (?, ?, ?, ?, ?, ?)"
              " ON CONFLICT(name) DO UPDATE SET kind = excluded.kind, profile = excluded.profile, port = excluded.port,"
              " status = excluded.status, updated_ms = excluded.updated_ms");
  s.bind(1, d.name);
  s.bind(2, d.kind);
  s.bind(3, d.profile);
  s.bind(4, d.port);
  s.bind(5, d.status);
  s.bind(6, now_ms());
  s.step(db_);
}

std::vector<DeviceRow> Store::devices() const {
  std::lock_guard lock(mu_);
  Stmt s(db_, "SELECT name, kind, profile, port, status, updated_ms FROM devices ORDER BY name");
  std::vector<DeviceRow> out;
  while (s.step(db_)) out.push_back({s.text(0), s.text(1), s.text(2), s.text(3), s.text(4), s.integer(5)});
  return out;
}

}  // namespace coverit::jobs
