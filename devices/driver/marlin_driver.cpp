#include "devices/driver/marlin_driver.hpp"

#include <algorithm>
#include <deque>

namespace coverit::devices {

namespace mp = marlin;

std::string to_string(PrintState s) {
  switch (s) {
    case PrintState::Done: return "done";
    case PrintState::Failed: return "failed";
    case PrintState::Cancelled: return "cancelled";
    case PrintState::Interrupted: return "interrupted";
  }
  return "failed";
}

struct MarlinSession::Impl {
  Transport& t;
  PrinterProfile profile;
  MarlinOptions opt;
  PrinterInfo info;
  std::string partial;
  long next_n = 0;  // number of the next line of a new phase
  std::size_t rx_bytes;

  // One run of numbered lines (connect or print).
  struct Run {
    std::function<std::string_view(std::size_t)> src;
    std::size_t count = 0;
    long first_n = 0;
    std::function<void(std::size_t)> on_ack;
    PrintControl* control = nullptr;
    bool printing = false;
  };

  struct Flight {
    long n;
    std::size_t bytes;
  };
  // Engine state.
  long send_n = 0, acked_n = -1, sent_max_n = -1;
  std::deque<Flight> inflight;
  std::size_t queued_est = 0;
  int swallow_ok = 0;
  bool recovering = false;
  long recover_n = 0;
  long desync_n = -1;  // >= 0: the printer asked for this line of an earlier run (handle() stops)
  std::deque<long> nudge_cover;
  // The highest line the printer itself said it has ("ok N", "Resend: n+1", "Last Line: n").
  long confirmed_n = -1;
  // A reply was garbled or missing during the run: a plain "ok" (or the answer to M105)
  // may have stood for a line the printer refused, so the end must be confirmed.
  bool suspect = false;
  Clock::time_point last_progress, last_nudge;
  PrintProgress progress;
  std::size_t line_errors = 0;
  std::string fatal;
  bool reset_seen = false;
  bool closed = false;
  std::string io_error;

  Impl(Transport& link, const PrinterProfile& p, MarlinOptions o) : t(link), profile(p), opt(std::move(o)) {
    rx_bytes = opt.rx_bytes ? opt.rx_bytes : static_cast<std::size_t>(p.firmware.rx_buffer_bytes);
  }

  bool write_raw(std::string_view s) {
    const IoStatus st = t.write(s, deadline_in(std::chrono::seconds(2)));
    if (!st.ok()) {
      closed = st.code == IoCode::Closed || st.code == IoCode::NotOpen || st.code == IoCode::Error;
      io_error = std::string(to_string(st.code)) + (st.message.empty() ? "" : ": " + st.message);
      closed = true;
      return false;
    }
    return true;
  }

  // Reads what is there until `until`; calls on_line for each complete line.
  template <class F>
  bool read_lines(Deadline until, F&& on_line) {
    std::uint8_t buf[1024];
    const IoStatus st = t.read(buf, until);
    if (st.code == IoCode::Timeout) return true;
    if (!st.ok()) {
      io_error = std::string(to_string(st.code)) + (st.message.empty() ? "" : ": " + st.message);
      closed = true;
      return false;
    }
    for (std::size_t i = 0; i < st.bytes; ++i) {
      const char c = static_cast<char>(buf[i]);
      if (c == '\n') {
        on_line(partial);
        partial.clear();
      } else if (partial.size() < 4096) {
        partial += c;
      }
    }
    return true;
  }

  void note_info(const mp::Reply& r) {
    if (r.kind == mp::ReplyKind::Firmware) info.firmware = r.text;
    if (r.kind == mp::ReplyKind::Capability && r.enabled &&
        std::find(info.capabilities.begin(), info.capabilities.end(), r.text) == info.capabilities.end())
      info.capabilities.push_back(r.text);
    if (r.kind == mp::ReplyKind::Temperatures)
      for (const auto& tp : r.temperatures) {
        if (tp.sensor == "T" || tp.sensor == "T0") progress.nozzle_c = tp.current, progress.nozzle_target_c = tp.target.value_or(0);
        if (tp.sensor == "B") progress.bed_c = tp.current, progress.bed_target_c = tp.target.value_or(0);
      }
  }

  void ack_through(Run& run, long n) {
    while (!inflight.empty() && inflight.front().n <= n) inflight.pop_front();
    queued_est = std::min(queued_est, inflight.size());
    for (long k = acked_n + 1; k <= n; ++k) {
      const long idx = k - run.first_n;
      if (idx >= 0 && static_cast<std::size_t>(idx) < run.count) {
        ++progress.lines_acked;
        if (run.on_ack) run.on_ack(static_cast<std::size_t>(idx));
      }
    }
    acked_n = std::max(acked_n, n);
    if (recovering && acked_n >= recover_n) recovering = false;
  }

  bool can_send(const Run& run) const {
    const long last = run.first_n + static_cast<long>(run.count) - 1;
    if (send_n > last) return false;
    if (run.control && (run.control->paused() || run.control->cancelled()) && send_n > sent_max_n) return false;
    if (inflight.empty()) return true;
    if (!opt.windowing || !info.advanced_ok || recovering || !nudge_cover.empty()) return false;
    std::size_t unqueued = 0;
    for (std::size_t i = queued_est; i < inflight.size(); ++i) unqueued += inflight[i].bytes;
    const std::size_t len = mp::numbered_line(send_n, run.src(static_cast<std::size_t>(send_n - run.first_n))).size();
    return unqueued + len + 1 <= rx_bytes;
  }

  void handle(Run& run, const std::vector<mp::Reply>& msgs) {
    if (desync_n >= 0) return;  // the run is over (interrupted): nothing more counts
    const auto now = Clock::now();
    for (std::size_t i = 0; i < msgs.size(); ++i) {
      const mp::Reply& r = msgs[i];
      note_info(r);
      switch (r.kind) {
        case mp::ReplyKind::Ok: {
          last_progress = now;
          if (r.planner_free || r.buffer_free) info.advanced_ok = true;
          const bool with_temps = i + 1 < msgs.size() && msgs[i + 1].kind == mp::ReplyKind::Temperatures;
          if (r.line) {
            const long n = *r.line;
            confirm(run, n);
            if (n > acked_n && n < send_n && n <= sent_max_n) {
              ack_through(run, n);
              if (r.buffer_free) {
                const long q = static_cast<long>(profile.firmware.command_buffer) - *r.buffer_free - 1;
                queued_est = static_cast<std::size_t>(std::clamp<long>(q, 0, static_cast<long>(inflight.size())));
              }
            }
            break;
          }
          if (swallow_ok > 0 && !with_temps) {
            --swallow_ok;
            break;
          }
          if (with_temps && !nudge_cover.empty()) {
            const long cover = nudge_cover.front();
            nudge_cover.pop_front();
            if (cover > acked_n) ack_through(run, std::min(cover, send_n - 1));
            break;
          }
          if (!inflight.empty()) ack_through(run, inflight.front().n);
          break;
        }
        case mp::ReplyKind::Resend: {
          const long n = *r.line;
          if (n >= 0 && n < run.first_n && acked_n < run.first_n) {
            // The printer wants a line of an earlier run (the connect handshake): it took
            // that line garbled, unnumbered, and acknowledged it, so it refuses every line
            // of this run, each with an error, "Resend" and an "ok" that must not count as
            // an acknowledgement. None of this run's lines ran: stop here, interrupted, so
            // a resume reconnects (a fresh handshake) and starts the run again. (Once a
            // line of the run is acknowledged, such a request is a garbled number: ignored.)
            desync_n = n;
            return;
          }
          if (n < run.first_n || n > sent_max_n + 1) break;  // not ours (or garbled)
          last_progress = now;
          suspect = true;
          confirm(run, n - 1);
          ++progress.resends;
          if (profile.firmware.ok_after_resend) ++swallow_ok;
          if (n - 1 > acked_n) ack_through(run, n - 1);
          acked_n = n - 1;
          send_n = n;
          inflight.clear();
          queued_est = 0;
          nudge_cover.clear();
          recovering = true;
          recover_n = n;
          break;
        }
        case mp::ReplyKind::Busy:
          last_progress = now;
          ++progress.busy;
          break;
        case mp::ReplyKind::Wait:
          if (!inflight.empty() && nudge_cover.empty()) nudge();
          break;
        case mp::ReplyKind::Start:
          info.saw_start = true;
          if (run.printing) reset_seen = true;
          break;
        case mp::ReplyKind::Error:
          if (r.line) {
            ++line_errors;
            suspect = true;
            confirm(run, *r.line);
          }
          else if (r.text.find("kill()") != std::string::npos || r.text.find("halted") != std::string::npos ||
                   r.text.find("stopped") != std::string::npos || r.text.find("Thermal") != std::string::npos ||
                   r.text.find("MINTEMP") != std::string::npos || r.text.find("MAXTEMP") != std::string::npos)
            fatal = "printer error: " + r.text;
          break;
        case mp::ReplyKind::Other:
          // An unreadable reply while lines are in flight may be an "ok" garbled on the
          // wire: ask at once instead of waiting for the ok timeout.
          suspect = true;
          if (!inflight.empty() && nudge_cover.empty()) nudge();
          break;
        default: break;
      }
    }
  }

  // The printer named line n as its last: it has every line of the run up to n.
  void confirm(const Run& run, long n) {
    if (n >= run.first_n && n <= sent_max_n) confirmed_n = std::max(confirmed_n, n);
  }

  void nudge() {
    suspect = true;
    if (!write_raw("M105\n")) return;
    nudge_cover.push_back(sent_max_n < send_n ? sent_max_n : send_n - 1);
    ++progress.nudges;
    last_nudge = Clock::now();
  }

  // Sends line `n` again (it was sent before, so a printer that has it refuses the copy).
  void probe(const Run& run, long n) {
    if (!write_raw(mp::numbered_line(n, run.src(static_cast<std::size_t>(n - run.first_n))))) return;
    ++progress.probes;
    last_nudge = Clock::now();
  }

  // Runs lines until all are confirmed; returns the end state (Done unless trouble).
  PrintResult run_lines(Run& run, Deadline deadline) {
    PrintResult res;
    const auto t0 = Clock::now();
    send_n = run.first_n;
    acked_n = run.first_n - 1;
    sent_max_n = run.first_n - 1;
    inflight.clear();
    queued_est = 0;
    recovering = false;
    desync_n = -1;
    nudge_cover.clear();
    confirmed_n = run.first_n - 1;
    suspect = false;
    bool probing = false;
    last_progress = last_nudge = t0;
    const long last = run.first_n + static_cast<long>(run.count) - 1;
    auto last_report = t0;
    auto finish = [&](PrintState s, std::string err) {
      res.state = s;
      res.error = std::move(err);
      res.progress = progress;
      res.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      res.line_errors = line_errors;
      next_n = std::max(next_n, sent_max_n + 1);
      return res;
    };
    while (true) {
      if (run.control && run.control->estop()) {
        write_raw("M112\n");
        return finish(PrintState::Cancelled, "emergency stop: M112 sent");
      }
      if (desync_n >= 0)
        return finish(PrintState::Interrupted, "the printer lost the line numbering of the connection (it asks for line " +
                                                   std::to_string(desync_n) + " of the handshake): nothing of this run ran; resume to start it again");
      if (acked_n >= last) {
        if (!suspect || confirmed_n >= last) return finish(PrintState::Done, {});
        // Every line looks acknowledged, but some reply was garbled or lost on the way, so
        // an "ok" may have stood for a line the printer refused (its "Resend:" garbled).
        // Send the last line again until the printer says it has it: a copy of a line it
        // has is refused ("Last Line:", "Resend:"), a line it lacks runs now, once.
        if (!probing) {
          probing = true;
          probe(run, last);
        }
      } else {
        probing = false;
      }
      if (run.control && run.control->cancelled() && inflight.empty()) return finish(PrintState::Cancelled, "cancelled");
      if (!fatal.empty()) return finish(PrintState::Failed, fatal);
      if (reset_seen) return finish(PrintState::Failed, "the printer reset itself mid-print (\"start\"): the job cannot go on");
      if (closed) return finish(PrintState::Interrupted, "link lost: " + io_error);
      const auto now = Clock::now();
      if (now > deadline) return finish(PrintState::Interrupted, "the job's deadline passed");
      while (can_send(run) && !closed) {
        const std::string wire = mp::numbered_line(send_n, run.src(static_cast<std::size_t>(send_n - run.first_n)));
        if (!write_raw(wire)) break;
        if (inflight.empty()) last_progress = std::max(last_progress, Clock::now() - std::chrono::milliseconds(0));
        inflight.push_back({send_n, wire.size()});
        if (send_n > sent_max_n) {
          sent_max_n = send_n;
          ++progress.lines_sent;
        }
        ++send_n;
      }
      if (closed) continue;
      const bool more = can_send(run);
      const auto until = more ? now : std::min(deadline, now + std::chrono::milliseconds(10));
      std::vector<std::string> lines;
      read_lines(until, [&](const std::string& l) { lines.push_back(l); });
      for (const std::string& l : lines) handle(run, mp::parse_reply(l));
      const auto after = Clock::now();
      if (!inflight.empty() || send_n <= sent_max_n || probing) {
        if (after - last_progress > opt.dead_timeout)
          return finish(PrintState::Interrupted,
                        "the printer stopped answering (" +
                            std::to_string(std::chrono::duration_cast<std::chrono::seconds>(opt.dead_timeout).count()) + " s)");
        if (after - last_progress > opt.ok_timeout && after - last_nudge > opt.ok_timeout) {
          if (probing) probe(run, last);
          else nudge();
        }
      } else {
        last_progress = after;
      }
      if (opt.on_progress && after - last_report > std::chrono::milliseconds(100)) {
        last_report = after;
        opt.on_progress(progress);
      }
    }
  }
};

MarlinSession::MarlinSession(Transport& link, const PrinterProfile& profile, MarlinOptions options)
    : impl_(std::make_unique<Impl>(link, profile, std::move(options))) {}
MarlinSession::~MarlinSession() = default;
const PrinterInfo& MarlinSession::info() const { return impl_->info; }

std::string MarlinSession::connect(Deadline deadline) {
  Impl& m = *impl_;
  if (m.profile.serial.dtr_reset) {
    const Deadline until = std::min(deadline, Clock::now() + m.opt.start_timeout);
    while (!m.info.saw_start && Clock::now() < until && !m.closed)
      m.read_lines(until, [&](const std::string& l) {
        for (const auto& r : mp::parse_reply(l))
          if (r.kind == mp::ReplyKind::Start) m.info.saw_start = true;
      });
    // Let the banner finish.
    auto quiet = Clock::now() + std::chrono::milliseconds(100);
    while (m.info.saw_start && Clock::now() < quiet && !m.closed) {
      bool got = false;
      m.read_lines(quiet, [&](const std::string&) { got = true; });
      if (got) quiet = Clock::now() + std::chrono::milliseconds(100);
    }
    if (m.closed) return "link lost while waiting for the printer: " + m.io_error;
  }
  static const std::string cmds[] = {"M110 N0", "M115"};
  Impl::Run run;
  run.src = [](std::size_t i) { return std::string_view(cmds[i]); };
  run.count = 2;
  run.first_n = 0;
  MarlinOptions saved = m.opt;
  // Shorter patience while connecting.
  m.opt.ok_timeout = std::min(m.opt.ok_timeout, std::chrono::milliseconds(2000));
  m.opt.dead_timeout = std::min(m.opt.dead_timeout, std::chrono::milliseconds(8000));
  const PrintResult r = m.run_lines(run, deadline);
  m.opt = saved;
  m.progress = {};
  m.line_errors = 0;
  if (!r.ok()) return "the printer did not answer M110/M115: " + r.error;
  for (const auto& c : m.profile.firmware.capabilities)
    if (std::find(m.info.capabilities.begin(), m.info.capabilities.end(), c) == m.info.capabilities.end()) m.info.missing.push_back(c);
  return {};
}

PrintResult MarlinSession::print(const GcodeProgram& program, std::size_t from_line, std::string_view preamble, PrintControl& control) {
  Impl& m = *impl_;
  std::vector<std::string> pre;
  for (std::size_t b = 0; b < preamble.size();) {
    std::size_t e = preamble.find('\n', b);
    if (e == std::string_view::npos) e = preamble.size();
    std::string c = mp::strip_comment(preamble.substr(b, e - b));
    if (!c.empty()) pre.push_back(std::move(c));
    b = e + 1;
  }
  from_line = std::min(from_line, program.lines.size());
  Impl::Run run;
  run.count = pre.size() + program.lines.size() - from_line;
  run.src = [&](std::size_t i) -> std::string_view {
    return i < pre.size() ? std::string_view(pre[i]) : std::string_view(program.lines[from_line + i - pre.size()].command);
  };
  run.first_n = m.next_n;
  run.control = &control;
  run.printing = true;
  m.progress = {};
  m.progress.lines_total = run.count;
  m.progress.bytes_total = program.bytes;
  m.progress.layers_total = program.layers.size();
  m.line_errors = 0;
  m.reset_seen = false;
  m.fatal.clear();

  // Layer index by first line, for the journal.
  std::vector<std::size_t> layer_of(program.lines.size(), static_cast<std::size_t>(-1));
  for (std::size_t k = 0; k < program.layers.size(); ++k) layer_of[program.layers[k].line] = k;
  PrintJournal j;
  j.gcode_file = std::filesystem::absolute(program.name).string();
  j.file_bytes = program.bytes;
  j.file_hash = program.hash;
  j.printer = m.profile.id;
  std::string journal_error;
  if (const GcodeLayer* l = program.layer_at_or_before(from_line)) {
    j.layer = static_cast<std::size_t>(l - program.layers.data());
    j.line = l->line;
    j.state = l->before;
  }
  if (from_line < program.lines.size()) j.byte_offset = program.lines[j.line].offset;
  if (!m.opt.journal.empty()) journal_error = write_journal(m.opt.journal, j);
  run.on_ack = [&](std::size_t i) {
    if (i < pre.size()) return;
    const std::size_t line = from_line + i - pre.size();
    m.progress.byte_offset = program.lines[line].offset;
    const std::size_t k = layer_of[line];
    if (k == static_cast<std::size_t>(-1)) return;
    m.progress.layer = k + 1;
    if (m.opt.journal.empty() || line == j.line) return;
    j.layer = k;
    j.line = line;
    j.byte_offset = program.lines[line].offset;
    j.state = program.layers[k].before;
    if (auto e = write_journal(m.opt.journal, j); !e.empty()) journal_error = e;
  };
  PrintResult r = m.run_lines(run, m.opt.deadline);
  if (!m.opt.journal.empty()) {
    j.status = r.state == PrintState::Done ? JournalStatus::Done
               : r.state == PrintState::Interrupted ? JournalStatus::Interrupted
               : r.state == PrintState::Cancelled ? JournalStatus::Cancelled
                                                  : JournalStatus::Failed;
    j.error = r.error;
    if (auto e = write_journal(m.opt.journal, j); !e.empty()) journal_error = e;
    if (!journal_error.empty() && r.ok()) {
      r.state = PrintState::Failed;
      r.error = "journal: " + journal_error;
    }
  }
  if (m.opt.on_progress) m.opt.on_progress(r.progress);
  return r;
}

}  // namespace coverit::devices
