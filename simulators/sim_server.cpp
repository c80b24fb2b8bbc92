#include "simulators/sim_server.hpp"

#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace coverit::simulators {

SimServer::SimServer(const CutterProfile& profile, SimOptions options)
    : profile_(profile), options_(options), device_(std::make_unique<SimDevice>(profile, options)) {}

std::unique_ptr<SimServer> SimServer::on_pty(const CutterProfile& profile, SimOptions options) {
  std::unique_ptr<SimServer> s(new SimServer(profile, options));
  s->open_pty();
  s->thread_ = std::thread([p = s.get()] { p->run(); });
  return s;
}

void SimServer::open_pty() {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0)
    throw std::runtime_error(std::string("cannot make a pseudo-terminal: ") + std::strerror(errno));
  char name[128];
  if (::ptsname_r(master_, name, sizeof name) != 0) throw std::runtime_error("ptsname failed");
  path_ = name;
  slave_keep_ = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (slave_keep_ >= 0) {
    termios t{};
    ::tcgetattr(slave_keep_, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(slave_keep_, TCSANOW, &t);
  }
}

std::unique_ptr<SimServer> SimServer::on_tcp(const CutterProfile& profile, SimOptions options, int port) {
  std::unique_ptr<SimServer> s(new SimServer(profile, options));
  s->listen_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (s->listen_ < 0) throw std::runtime_error("socket failed");
  int one = 1;
  ::setsockopt(s->listen_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(s->listen_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(s->listen_, 1) != 0)
    throw std::runtime_error("cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(errno));
  socklen_t len = sizeof a;
  ::getsockname(s->listen_, reinterpret_cast<sockaddr*>(&a), &len);
  s->port_ = ntohs(a.sin_port);
  s->thread_ = std::thread([p = s.get()] { p->run(); });
  return s;
}

SimServer::~SimServer() {
  stop();
  for (int fd : {master_, slave_keep_, listen_})
    if (fd >= 0) ::close(fd);
}

std::string SimServer::address() const { return listen_ >= 0 ? "tcp:127.0.0.1:" + std::to_string(port_) : path_; }

void SimServer::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

SimStats SimServer::stats() const {
  std::lock_guard lock(mu_);
  return device_->stats();
}
Recording SimServer::recording() const {
  std::lock_guard lock(mu_);
  return device_->recording();
}
bool SimServer::idle() const {
  std::lock_guard lock(mu_);
  return device_->idle();
}
bool SimServer::disconnected() const {
  std::lock_guard lock(mu_);
  return device_->disconnected();
}
void SimServer::reset() {
  std::lock_guard lock(mu_);
  device_ = std::make_unique<SimDevice>(profile_, options_);
}

void SimServer::run() {
  if (master_ >= 0) {
    serve_fd(master_, false);
    return;
  }
  while (!stop_) {
    pollfd p{listen_, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    const int c = ::accept4(listen_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (c < 0) continue;
    serve_fd(c, true);
    ::close(c);
  }
}

// One loop per millisecond: take host bytes (at the line rate, within what the device
// accepts), run the device, send its replies.
void SimServer::serve_fd(int fd, bool is_socket) {
  std::string out;
  const double bytes_per_s = options_.line_baud > 0 ? options_.line_baud / 10.0 : 0;
  double budget = 0;
  auto last = SimClock::now();
  char buf[4096];
  while (!stop_) {
    pollfd p{fd, static_cast<short>(POLLIN | (out.empty() ? 0 : POLLOUT)), 0};
    ::poll(&p, 1, 1);
    const auto now = SimClock::now();
    {
      std::lock_guard lock(mu_);
      if (device_->disconnected()) {
        if (master_ >= 0 && fd == master_) {
          // A pty cannot be unplugged: close both ends so the client sees a hang-up.
          ::close(master_);
          master_ = -1;
          if (slave_keep_ >= 0) ::close(slave_keep_);
          slave_keep_ = -1;
          return;
        }
        return;  // socket: closed by run()
      }
      std::size_t want = device_->accepts();
      if (bytes_per_s > 0) {
        budget = std::min(budget + bytes_per_s * std::chrono::duration<double>(now - last).count(), 64.0);
        want = std::min(want, static_cast<std::size_t>(budget));
      }
      last = now;
      want = std::min(want, sizeof buf);
      if (want > 0) {
        const ssize_t n = ::read(fd, buf, want);
        if (n > 0) {
          device_->receive(std::string_view(buf, static_cast<std::size_t>(n)), now);
          budget -= static_cast<double>(n);
        } else if (n == 0 && is_socket) {
          return;  // client went away
        } else if (n < 0 && errno == EIO && !is_socket) {
          // No client has the pty open: nothing to read.
        }
      }
      device_->step(now);
      out += device_->take_output();
    }
    if (!out.empty()) {
      const ssize_t w = ::write(fd, out.data(), out.size());
      if (w > 0) out.erase(0, static_cast<std::size_t>(w));
      else if (w < 0 && errno != EAGAIN && is_socket) return;
    }
  }
}

// ---- Unplug and re-plug (pty only) ----

void SimServer::link_at(const std::string& link) {
  if (listen_ >= 0) throw std::runtime_error("link_at: a TCP simulator has no device node");
  std::error_code ec;
  std::filesystem::remove(link, ec);
  std::filesystem::create_symlink(path_, link, ec);
  if (ec) throw std::runtime_error("cannot link " + link + " to " + path_ + ": " + ec.message());
  link_ = link;
}

void SimServer::unplug() {
  if (listen_ >= 0) throw std::runtime_error("unplug: only a pty simulator unplugs");
  std::error_code ec;
  if (!link_.empty()) std::filesystem::remove(link_, ec);  // the node goes first, as udev removes it
  stop();
  std::lock_guard lock(mu_);
  for (int* fd : {&master_, &slave_keep_}) {
    if (*fd >= 0) ::close(*fd);
    *fd = -1;
  }
}

void SimServer::replug() {
  if (listen_ >= 0) throw std::runtime_error("replug: only a pty simulator unplugs");
  if (master_ >= 0) return;  // plugged in already
  {
    std::lock_guard lock(mu_);
    device_ = std::make_unique<SimDevice>(profile_, options_);  // the cutter's input buffer is gone
  }
  open_pty();
  if (!link_.empty()) link_at(link_);
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

}  // namespace coverit::simulators
