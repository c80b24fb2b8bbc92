// MarlinSimServer: a MarlinSim on a pty master, one thread; and coverit-sim's printer mode.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "simulators/marlin_sim.hpp"

namespace coverit::simulators {

MarlinSimServer::MarlinSimServer(const devices::PrinterProfile& profile, MarlinSimOptions options)
    : profile_(profile), options_(options), sim_(std::make_unique<MarlinSim>(profile, options)) {}

std::unique_ptr<MarlinSimServer> MarlinSimServer::on_pty(const devices::PrinterProfile& profile, MarlinSimOptions options) {
  std::unique_ptr<MarlinSimServer> s(new MarlinSimServer(profile, options));
  s->open_pty();
  s->thread_ = std::thread([p = s.get()] { p->run(); });
  return s;
}

void MarlinSimServer::open_pty() {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0)
    throw std::runtime_error(std::string("cannot make a pseudo-terminal: ") + std::strerror(errno));
  char name[128];
  if (::ptsname_r(master_, name, sizeof name) != 0) throw std::runtime_error("ptsname failed");
  path_ = name;
  // Raw mode once (it stays with the pty while the master is open), then close the slave
  // so that a client opening it is seen (the master stops reporting POLLHUP).
  const int slave = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (slave < 0) throw std::runtime_error(std::string("cannot open ") + name + ": " + std::strerror(errno));
  termios t{};
  ::tcgetattr(slave, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(slave, TCSANOW, &t);
  ::close(slave);
}

MarlinSimServer::~MarlinSimServer() {
  stop();
  if (master_ >= 0) ::close(master_);
}

void MarlinSimServer::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void MarlinSimServer::run() {
  bool client = false;
  std::string out;
  char buf[4096];
  while (!stop_) {
    auto now = MarlinClock::now();
    MarlinClock::time_point next;
    {
      std::lock_guard lock(mu_);
      next = sim_->next_event(now, std::chrono::microseconds(1000));
    }
    const auto wait_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(next - now).count();
    timespec ts{0, static_cast<long>(std::max<long long>(50000, std::min<long long>(wait_ns, 1000000)))};
    pollfd p{master_, static_cast<short>(POLLIN | (out.empty() || !client ? 0 : POLLOUT)), 0};
    const int pr = ::ppoll(&p, 1, &ts, nullptr);
    const bool hup = pr > 0 && (p.revents & POLLHUP);
    if (hup) {
      if (client) out.clear();
      client = false;
      ::nanosleep(&ts, nullptr);  // POLLHUP returns at once: wait anyway
    }
    now = MarlinClock::now();
    std::lock_guard lock(mu_);
    if (!hup && !client) {
      client = true;
      ::tcflush(master_, TCIOFLUSH);
      sim_->connect(now);
    }
    if (client && pr > 0 && (p.revents & POLLIN)) {
      const ssize_t n = ::read(master_, buf, sizeof buf);
      if (n > 0) sim_->receive(std::string_view(buf, static_cast<std::size_t>(n)), now);
    }
    sim_->step(now);
    if (sim_->disconnected()) {
      // A pty cannot be unplugged: closing the master hangs the client up.
      ::close(master_);
      master_ = -1;
      return;
    }
    std::string o = sim_->take_output(now);
    if (client) out += o;
    if (client && !out.empty()) {
      const ssize_t w = ::write(master_, out.data(), out.size());
      if (w > 0) out.erase(0, static_cast<std::size_t>(w));
    }
  }
}

// ---- Unplug and re-plug ----

void MarlinSimServer::link_at(const std::string& link) {
  std::error_code ec;
  std::filesystem::remove(link, ec);
  std::filesystem::create_symlink(path_, link, ec);
  if (ec) throw std::runtime_error("cannot link " + link + " to " + path_ + ": " + ec.message());
  link_ = link;
}

void MarlinSimServer::unplug() {
  std::error_code ec;
  if (!link_.empty()) std::filesystem::remove(link_, ec);  // the node goes first, as udev removes it
  stop();
  std::lock_guard lock(mu_);
  if (master_ >= 0) ::close(master_);
  master_ = -1;
}

void MarlinSimServer::replug() {
  if (master_ >= 0) return;  // plugged in already
  {
    std::lock_guard lock(mu_);
    sim_ = std::make_unique<MarlinSim>(profile_, options_);  // powered through USB: it reboots
  }
  open_pty();
  if (!link_.empty()) link_at(link_);
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

int run_marlin_sim_command(const devices::PrinterProfile& profile, MarlinSimOptions options, double seconds,
                           const volatile int* stop_flag) {
  auto server = MarlinSimServer::on_pty(profile, options);
  std::cout << server->path() << std::endl;
  const auto t0 = MarlinClock::now();
  while (!*stop_flag && (seconds <= 0 || MarlinClock::now() - t0 < std::chrono::duration<double>(seconds)))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  server->stop();
  server->with([](const MarlinSim& s) {
    const auto& st = s.stats();
    std::cerr << "coverit-sim: " << st.commands << " commands, " << s.moves().size() << " moves, " << st.line_errors
              << " line errors, " << st.overflows << " RX overflows, " << st.corrupted_in << "/" << st.corrupted_out
              << " bytes corrupted in/out, " << st.resets << " resets\n";
    return 0;
  });
  return 0;
}

}  // namespace coverit::simulators
