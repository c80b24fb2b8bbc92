#include "jobs/job.hpp"

#include <chrono>
#include <stdexcept>

namespace coverit::jobs {

namespace {
const char* const kKinds[] = {"prepare", "cut", "print"};
const char* const kStates[] = {"queued", "preparing", "running", "paused", "done", "failed", "cancelled", "interrupted"};
}  // namespace

std::string to_string(JobKind k) { return kKinds[static_cast<int>(k)]; }
std::string to_string(JobState s) { return kStates[static_cast<int>(s)]; }

std::optional<JobKind> parse_kind(const std::string& s) {
  for (int i = 0; i < 3; ++i)
    if (s == kKinds[i]) return static_cast<JobKind>(i);
  return std::nullopt;
}

std::optional<JobState> parse_state(const std::string& s) {
  for (int i = 0; i < 8; ++i)
    if (s == kStates[i]) return static_cast<JobState>(i);
  return std::nullopt;
}

bool can_transition(JobState from, JobState to) {
  using S = JobState;
  switch (from) {
    case S::Queued: return to == S::Preparing || to == S::Running || to == S::Cancelled || to == S::Failed;
    case S::Preparing: return to == S::Done || to == S::Failed || to == S::Cancelled || to == S::Interrupted;
    case S::Running: return to == S::Paused || to == S::Done || to == S::Failed || to == S::Cancelled || to == S::Interrupted;
    case S::Paused: return to == S::Running || to == S::Cancelled || to == S::Interrupted;
    case S::Interrupted: return to == S::Queued || to == S::Cancelled;
    case S::Failed:
    case S::Cancelled: return to == S::Queued;
    case S::Done: return false;
  }
  return false;
}

bool is_final(JobState s) { return s == JobState::Done || s == JobState::Failed || s == JobState::Cancelled; }
bool is_active(JobState s) { return s == JobState::Preparing || s == JobState::Running || s == JobState::Paused; }

nlohmann::json to_json(const Artifact& a) { return {{"name", a.name}, {"hash", a.hash}, {"bytes", a.bytes}}; }

namespace {
Artifact artifact_from_json(const nlohmann::json& j) {
  Artifact a;
  a.name = j.at("name").get<std::string>();
  a.hash = j.at("hash").get<std::string>();
  a.bytes = j.at("bytes").get<std::size_t>();
  return a;
}
}  // namespace

nlohmann::json to_json(const Job& j) {
  nlohmann::json arts = nlohmann::json::array();
  for (const Artifact& a : j.artifacts) arts.push_back(to_json(a));
  return {{"id", j.id},
          {"kind", to_string(j.kind)},
          {"state", to_string(j.state)},
          {"device", j.device},
          {"priority", j.priority},
          {"depends_on", j.depends_on},
          {"input", to_json(j.input)},
          {"options", j.options},
          {"progress",
           {{"stage", j.progress.stage},
            {"fraction", j.progress.fraction},
            {"lines_total", j.progress.lines_total},
            {"lines_acked", j.progress.lines_acked},
            {"paths_total", j.progress.paths_total},
            {"paths_acked", j.progress.paths_acked}}},
          {"error", j.error},
          {"artifacts", arts},
          {"resume", j.resume},
          {"interrupted_by", j.interrupted_by},
          {"runs", j.runs},
          {"created_ms", j.created_ms},
          {"started_ms", j.started_ms},
          {"finished_ms", j.finished_ms},
          {"updated_ms", j.updated_ms}};
}

Job job_from_json(const nlohmann::json& j) {
  Job r;
  try {
    r.id = j.at("id").get<std::int64_t>();
    const auto k = parse_kind(j.at("kind").get<std::string>());
    if (!k) throw std::runtime_error("field 'kind': unknown kind");
    r.kind = *k;
    const auto s = parse_state(j.at("state").get<std::string>());
    if (!s) throw std::runtime_error("field 'state': unknown state");
    r.state = *s;
    r.device = j.at("device").get<std::string>();
    r.priority = j.at("priority").get<int>();
    r.depends_on = j.at("depends_on").get<std::int64_t>();
    r.input = artifact_from_json(j.at("input"));
    r.options = j.at("options");
    const auto& p = j.at("progress");
    r.progress.stage = p.at("stage").get<std::string>();
    r.progress.fraction = p.at("fraction").get<double>();
    r.progress.lines_total = p.at("lines_total").get<std::size_t>();
    r.progress.lines_acked = p.at("lines_acked").get<std::size_t>();
    r.progress.paths_total = p.at("paths_total").get<std::size_t>();
    r.progress.paths_acked = p.at("paths_acked").get<std::size_t>();
    r.error = j.at("error").get<std::string>();
    for (const auto& a : j.at("artifacts")) r.artifacts.push_back(artifact_from_json(a));
    r.resume = j.at("resume").get<bool>();
    r.runs = j.at("runs").get<int>();
    r.interrupted_by = j.value("interrupted_by", std::string());  // absent in records of older builds
    r.created_ms = j.at("created_ms").get<std::int64_t>();
    r.started_ms = j.at("started_ms").get<std::int64_t>();
    r.finished_ms = j.at("finished_ms").get<std::int64_t>();
    r.updated_ms = j.at("updated_ms").get<std::int64_t>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("job record: ") + e.what());
  }
  return r;
}

std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace coverit::jobs
