// Raw TCP to a network cutter (port 9100) or a simulator.
#include <fcntl.h>
#include <linux/sockios.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "devices/transport/fd_transport.hpp"

namespace coverit::devices {
namespace {

class TcpTransport final : public FdTransport {
public:
  TcpTransport(std::string host, int port)
      : FdTransport("tcp:" + host + ":" + std::to_string(port)), host_(std::move(host)), port_(port) {}

  IoStatus open(Deadline deadline) override {
    if (fd_ >= 0) return IoStatus::good();
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* res = nullptr;
    const std::string port = std::to_string(port_);
    if (const int rc = ::getaddrinfo(host_.c_str(), port.c_str(), &hints, &res); rc != 0)
      return IoStatus::fail(IoCode::NotFound, description_ + ": " + ::gai_strerror(rc));
    IoStatus last = IoStatus::fail(IoCode::NotFound, description_ + ": no address");
    for (addrinfo* a = res; a; a = a->ai_next) {
      const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
      if (fd < 0) continue;
      int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
      if (rc != 0 && errno == EINPROGRESS) {
        pollfd p{fd, POLLOUT, 0};
        rc = ::poll(&p, 1, ms_until(deadline));
        if (rc == 0) {
          ::close(fd);
          last = IoStatus::fail(IoCode::Timeout, description_ + ": connect timed out");
          continue;
        }
        int err = 0;
        socklen_t len = sizeof err;
        ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
        errno = err;
        rc = err == 0 ? 0 : -1;
      }
      if (rc != 0) {
        last = IoStatus::fail(errno == ECONNREFUSED ? IoCode::NotFound : code_from_errno(errno),
                              description_ + ": connect: " + std::strerror(errno));
        ::close(fd);
        continue;
      }
      int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      fd_ = fd;
      last = IoStatus::good();
      break;
    }
    ::freeaddrinfo(res);
    return last;
  }

protected:
  long pending_output() const override {
    int n = 0;
    if (::ioctl(fd_, SIOCOUTQ, &n) != 0) return 0;
    return n;
  }

private:
  std::string host_;
  int port_;
};

}  // namespace

std::unique_ptr<Transport> make_tcp_transport(std::string host, int port) {
  return std::make_unique<TcpTransport>(std::move(host), port);
}

}  // namespace coverit::devices
