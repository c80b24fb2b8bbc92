#include "devices/driver/link.hpp"

#include <algorithm>
#include <thread>

namespace coverit::devices::detail {

Link::Link(Transport& t, JobControl& control, const RunOptions& options, std::function<void(std::string_view)> on_input)
    : t_(t), control_(control), options_(options), on_input_(std::move(on_input)) {}

void Link::set_pacing(double bytes_per_s, std::size_t burst) {
  rate_ = bytes_per_s;
  burst_ = std::max<std::size_t>(1, burst);
  tokens_ = static_cast<double>(burst_);
  last_refill_ = Clock::now();
}

void Link::set_xoff(bool x) {
  xoff_ = x;
  alive();
}

void Link::fail(std::string message) {
  if (error_.empty()) error_ = std::move(message);
}

void Link::report() {
  if (options_.on_progress) options_.on_progress(progress_);
}

bool Link::check_stop() {
  if (failed()) return true;
  if (control_.cancelled()) return true;
  if (Clock::now() >= options_.deadline) {
    fail("the job did not finish before its deadline");
    return true;
  }
  return false;
}

bool Link::poll(Deadline until) {
  std::uint8_t buf[512];
  const IoStatus r = t_.read(buf, std::min(until, options_.deadline));
  if (r.ok() && r.bytes > 0) {
    alive();
    on_input_(std::string_view(reinterpret_cast<const char*>(buf), r.bytes));
    // More may be waiting: take it without blocking.
    for (int i = 0; i < 64; ++i) {
      const IoStatus more = t_.read(buf, Clock::now() - std::chrono::seconds(1));
      if (!more.ok() || more.bytes == 0) break;
      on_input_(std::string_view(reinterpret_cast<const char*>(buf), more.bytes));
    }
    return true;
  }
  if (r.code == IoCode::Timeout || r.code == IoCode::Unsupported) return true;
  fail("lost the device: " + r.message);
  return false;
}

bool Link::send(std::string_view bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    if (check_stop()) return false;
    poll(Clock::now() - std::chrono::seconds(1));  // replies and XON/XOFF first, without waiting
    if (failed()) return false;
    if (control_.paused() || xoff_) {
      if (xoff_ && Clock::now() - last_life_ > options_.stall_timeout) {
        fail("device stalled: it has held XOFF for longer than the stall timeout");
        return false;
      }
      if (control_.paused()) alive();
      poll(Clock::now() + std::chrono::milliseconds(5));
      continue;
    }
    std::size_t n = bytes.size() - done;
    if (rate_ > 0) {
      const auto now = Clock::now();
      tokens_ = std::min(static_cast<double>(burst_), tokens_ + rate_ * std::chrono::duration<double>(now - last_refill_).count());
      last_refill_ = now;
      if (tokens_ < 1) {
        const double wait_s = (1 - tokens_) / rate_;
        poll(now + std::chrono::microseconds(static_cast<long>(wait_s * 1e6) + 1));
        continue;
      }
      n = std::min(n, static_cast<std::size_t>(tokens_));
    }
    n = std::min<std::size_t>(n, 4096);
    const Deadline d = std::min(options_.deadline, Clock::now() + options_.stall_timeout);
    const IoStatus w = t_.write(bytes.substr(done, n), d);
    done += w.bytes;
    progress_.bytes_sent += w.bytes;
    if (rate_ > 0) tokens_ -= static_cast<double>(w.bytes);
    if (w.bytes > 0) alive();
    if (!w.ok()) {
      if (w.code == IoCode::Timeout)
        fail(Clock::now() >= options_.deadline ? "the job did not finish before its deadline"
                                               : "device stalled: it took no data for longer than the stall timeout");
      else
        fail("lost the device: " + w.message);
      return false;
    }
  }
  return !check_stop();
}

bool Link::wait_for(const std::function<bool()>& pred, std::string_view what) {
  alive();
  while (!pred()) {
    if (check_stop()) return false;
    if (Clock::now() - last_life_ > options_.stall_timeout) {
      fail("device stalled: no answer while waiting for " + std::string(what));
      return false;
    }
    if (!poll(Clock::now() + std::chrono::milliseconds(10))) return false;
  }
  return !failed();
}

JobResult Link::finish(Clock::time_point t0) {
  JobResult r;
  r.progress = progress_;
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (control_.cancelled() && error_.empty()) {
    r.state = JobState::Cancelled;
    r.error = "cancelled";
  } else if (!error_.empty()) {
    r.state = JobState::Failed;
    r.error = error_;
  } else {
    r.state = JobState::Done;
  }
  return r;
}

std::string printable(std::string_view bytes) {
  static const char hex[] = "0123456789abcdef";
  std::string out;
  for (const char ch : bytes) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out += ch;
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

}  // namespace coverit::devices::detail
