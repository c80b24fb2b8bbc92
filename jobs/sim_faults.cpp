#include "jobs/sim_faults.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <functional>
#include <random>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "jobs/job.hpp"
#include "simulators/marlin_sim.hpp"
#include "simulators/sim_device.hpp"

namespace coverit::jobs {

SimFaultConfig parse_sim_faults(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object()) throw UserError(file, 0, "field 'sim_faults': an object");
  SimFaultConfig c;
  c.enabled = true;
  for (const auto& [k, v] : j.items()) {
    const std::string f = "field 'sim_faults." + k + "'";
    auto probability = [&](double& out) {
      if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0 || v.get<double>() > 1)
        throw UserError(file, 0, f + ": a probability 0..1");
      out = v.get<double>();
    };
    if (k == "seed") {
      if (!v.is_number_unsigned()) throw UserError(file, 0, f + ": an integer >= 0");
      c.seed = v.get<std::uint64_t>();
    } else if (k == "corrupt") probability(c.corrupt);
    else if (k == "lose_reply") probability(c.lose_reply);
    else if (k == "stall") probability(c.stall);
    else if (k == "disconnect") probability(c.disconnect);
    else if (k == "stall_s") {
      if (!v.is_number() || !std::isfinite(v.get<double>()) || !(v.get<double>() > 0) || v.get<double>() > 3600)
        throw UserError(file, 0, f + ": seconds, > 0 and at most 3600");
      c.stall_s = v.get<double>();
    } else if (k == "cutter_bytes") {
      if (!v.is_number_unsigned() || v.get<std::uint64_t>() == 0) throw UserError(file, 0, f + ": an integer > 0");
      c.cutter_bytes = v.get<std::size_t>();
    } else {
      throw UserError(file, 0, "unknown field 'sim_faults." + k + "'");
    }
  }
  return c;
}

void FaultLog::record(std::int64_t job, int run, const std::string& device, std::string_view kind) {
  const std::string line =
      nlohmann::json{{"job", job}, {"run", run}, {"device", device}, {"kind", std::string(kind)}}.dump() + "\n";
  std::lock_guard lock(mu_);
  const int fd = ::open(file_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return;  // a log that cannot be written must not stop the job
  const ssize_t w = ::write(fd, line.data(), line.size());
  (void)w;
  ::close(fd);
}

namespace {

std::mt19937_64 run_rng(const SimFaultConfig& c, const Job& job) {
  std::seed_seq seq{static_cast<std::uint32_t>(c.seed), static_cast<std::uint32_t>(c.seed >> 32), static_cast<std::uint32_t>(job.id),
                    static_cast<std::uint32_t>(job.runs)};
  return std::mt19937_64(seq);
}

bool chance(std::mt19937_64& rng, double p) { return p > 0 && std::uniform_real_distribution<double>(0, 1)(rng) < p; }

std::function<void(std::string_view)> log_to(FaultLog* log, const Job& job, const std::string& device) {
  return [log, id = job.id, run = job.runs, device](std::string_view kind) {
    if (log) log->record(id, run, device, kind);
  };
}

}  // namespace

void apply_sim_faults(const SimFaultConfig& c, const Job& job, const std::string& device, FaultLog* log, simulators::SimOptions& o) {
  if (!c.enabled) return;
  auto rng = run_rng(c, job);
  auto& f = o.faults;
  f.seed = rng();
  f.corrupt_reply_probability = c.corrupt;
  f.lose_reply_probability = c.lose_reply;
  std::uniform_int_distribution<std::size_t> at(1, std::max<std::size_t>(1, c.cutter_bytes));
  if (chance(rng, c.stall)) {
    f.stall_after_bytes = at(rng);
    f.stall_s = c.stall_s;
  }
  if (chance(rng, c.disconnect)) f.disconnect_after_bytes = at(rng);
  f.on_fault = log_to(log, job, device);
}

void apply_sim_faults(const SimFaultConfig& c, const Job& job, const std::string& device, FaultLog* log, std::size_t lines,
                      simulators::MarlinSimOptions& o) {
  if (!c.enabled) return;
  auto rng = run_rng(c, job);
  auto& f = o.faults;
  f.seed = rng();
  f.corrupt_to_printer = f.corrupt_to_host = c.corrupt;
  // The driver numbers the lines it sends from 1 (after M110), the resume preamble included.
  const long n = static_cast<long>(std::max<std::size_t>(lines, 1));
  std::uniform_int_distribution<long> at(1, n);
  if (c.lose_reply > 0)
    for (long i = 1; i <= n; ++i)
      if (chance(rng, c.lose_reply)) f.lose_ok_for.insert(i);
  if (chance(rng, c.stall)) {
    f.stall_at_line = at(rng);
    f.stall_s = c.stall_s;
  }
  if (chance(rng, c.disconnect)) f.disconnect_at_line = at(rng);
  f.on_fault = log_to(log, job, device);
}

}  // namespace coverit::jobs
