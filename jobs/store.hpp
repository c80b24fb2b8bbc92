#pragma once
// The durable job store: one SQLite database (WAL journal, synchronous=FULL, so every
// committed state change survives kill -9 and power loss) with the jobs, the events the
// API streams, and the configured devices. The schema is versioned (table
// schema_version); opening an older database runs the missing migrations in order, each
// in one transaction. Thread-safe: one connection behind a mutex.
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "jobs/job.hpp"

struct sqlite3;

namespace coverit::jobs {

struct StoreError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Event {
  std::int64_t id = 0;      ///< increasing, never reused
  std::int64_t job_id = 0;  ///< 0: not about one job
  std::int64_t at_ms = 0;   ///< Unix ms
  std::string type;         ///< "state", "progress", "submitted", "device"
  nlohmann::json data;
};

struct DeviceRow {
  std::string name;
  std::string kind;    ///< "cutter" or "printer"
  std::string profile;
  std::string port;    ///< as configured ("sim" for a simulator)
  std::string status;  ///< "idle", "busy", "unplugged"
  std::int64_t updated_ms = 0;
};

class Store {
public:
  /// The schema this build writes.
  static constexpr int kSchemaVersion = 2;
  /// Opens (creating) the database and migrates it up to migrate_to (tests open older
  /// schemas with it). Throws StoreError naming the file. busy_timeout_ms: how long a
  /// statement waits for a lock before failing (ms).
  explicit Store(const std::filesystem::path& file, int busy_timeout_ms = 5000, int migrate_to = kSchemaVersion);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  int schema_version() const;

  /// Inserts a new job (its id is ignored) and a "submitted" event; returns the id.
  std::int64_t insert(Job job);
  /// Writes the whole job (by id); records a "state" event when the state differs from
  /// the stored one, else a "progress" event when with_progress_event.
  void update(const Job& job, bool with_progress_event = true);
  std::optional<Job> get(std::int64_t id) const;
  /// Every job, oldest first.
  std::vector<Job> list() const;
  std::vector<Job> list_in_state(JobState s) const;
  /// One page of jobs, oldest first: ids above `after_id`, in one of `states` (empty: any),
  /// at most `limit` (0: no limit).
  std::vector<Job> list_page(const std::vector<JobState>& states, std::int64_t after_id, std::size_t limit) const;
  /// Queued jobs of a device ("" for prepare jobs), best first: priority high to low,
  /// then oldest first.
  std::vector<Job> queued_for(const std::string& device) const;

  std::int64_t add_event(std::int64_t job_id, const std::string& type, const nlohmann::json& data);
  /// Events with id > after, oldest first, at most limit.
  std::vector<Event> events_after(std::int64_t after, std::size_t limit = 500) const;

  void put_device(const DeviceRow& d);
  std::vector<DeviceRow> devices() const;

private:
  void exec(const std::string& sql);
  void migrate(int to);
  std::int64_t add_event_locked(std::int64_t job_id, const std::string& type, const nlohmann::json& data);
  std::vector<Job> query_jobs(const std::string& sql, const std::vector<std::string>& args) const;
  std::filesystem::path file_;
  sqlite3* db_ = nullptr;
  mutable std::mutex mu_;
};

/// The migrations, in order: entry i moves the schema from version i to i + 1 (SQL run
/// in one transaction). Exposed for the migration test.
const std::vector<std::string>& store_migrations();

}  // namespace coverit::jobs
