// Serial over POSIX termios: for pseudo-terminals and socat links that libserialport
// cannot open, and as a fallback for any tty.
#include <fcntl.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "devices/transport/fd_transport.hpp"

namespace coverit::devices {
namespace {

speed_t baud_constant(int baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: return B0;
  }
}

class TermiosTransport final : public FdTransport {
public:
  TermiosTransport(std::string path, LineSettings s)
      : FdTransport("serial:" + path + "@" + std::to_string(s.baud)), path_(std::move(path)), s_(s) {}

  IoStatus open(Deadline) override {
    if (fd_ >= 0) return IoStatus::good();
    fd_ = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) return IoStatus::fail(code_from_errno(errno), description_ + ": open: " + std::strerror(errno));
    termios t{};
    if (::tcgetattr(fd_, &t) != 0) return fail_and_close("not a terminal");
    ::cfmakeraw(&t);
    const speed_t sp = baud_constant(s_.baud);
    if (sp == B0) return fail_and_close("unsupported baud rate " + std::to_string(s_.baud));
    ::cfsetispeed(&t, sp);
    ::cfsetospeed(&t, sp);
    t.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
    t.c_cflag |= (s_.data_bits == 7 ? CS7 : CS8) | CLOCAL | CREAD;
    if (s_.parity == 'E') t.c_cflag |= PARENB;
    if (s_.parity == 'O') t.c_cflag |= PARENB | PARODD;
    if (s_.stop_bits == 2) t.c_cflag |= CSTOPB;
    if (s_.rtscts) t.c_cflag |= CRTSCTS;
    t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
    if (s_.xonxoff) t.c_iflag |= IXON | IXOFF;
    t.c_cc[VMIN] = 1;
    t.c_cc[VTIME] = 0;
    if (::tcsetattr(fd_, TCSANOW, &t) != 0) return fail_and_close("cannot set the line settings");
    return IoStatus::good();
  }

protected:
  long pending_output() const override {
    int n = 0;
    if (::ioctl(fd_, TIOCOUTQ, &n) != 0) return 0;
    return n;
  }

private:
  IoStatus fail_and_close(const std::string& what) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    return IoStatus::fail(IoCode::Error, description_ + ": " + what + (err ? std::string(" (") + std::strerror(err) + ")" : ""));
  }
  std::string path_;
  LineSettings s_;
};

}  // namespace

std::unique_ptr<Transport> make_termios_transport(std::string path, LineSettings settings) {
  return std::make_unique<TermiosTransport>(std::move(path), settings);
}

}  // namespace coverit::devices
