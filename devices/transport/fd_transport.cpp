#include "devices/transport/fd_transport.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

namespace coverit::devices {

std::string_view to_string(IoCode c) {
  switch (c) {
    case IoCode::Ok: return "ok";
    case IoCode::Timeout: return "timeout";
    case IoCode::Closed: return "closed";
    case IoCode::NotOpen: return "not open";
    case IoCode::NotFound: return "not found";
    case IoCode::Permission: return "permission denied";
    case IoCode::Busy: return "busy";
    case IoCode::Unsupported: return "unsupported";
    case IoCode::Error: return "error";
  }
  return "error";
}

IoCode code_from_errno(int err) {
  switch (err) {
    case ENOENT: case ENODEV: case ENXIO: return IoCode::NotFound;
    case EACCES: case EPERM: return IoCode::Permission;
    case EBUSY: return IoCode::Busy;
    case EIO: case EPIPE: case ECONNRESET: case ENOTCONN: case ESHUTDOWN: return IoCode::Closed;
    case ETIMEDOUT: return IoCode::Timeout;
    default: return IoCode::Error;
  }
}

int ms_until(Deadline d) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(d - Clock::now()).count();
  if (left <= 0) return 0;
  return static_cast<int>(std::min<long long>(left, 3600LL * 1000));
}

FdTransport::~FdTransport() {
  if (fd_ >= 0) ::close(fd_);
}

IoStatus FdTransport::close(Deadline deadline) {
  if (fd_ < 0) return IoStatus::good();
  IoStatus d = drain(deadline);
  ::close(fd_);
  fd_ = -1;
  if (!d.ok() && d.code != IoCode::Closed) return d;
  return IoStatus::good();
}

IoStatus FdTransport::write(std::span<const std::uint8_t> data, Deadline deadline) {
  if (fd_ < 0) return IoStatus::fail(IoCode::NotOpen, description_ + ": not open");
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd_, data.data() + done, data.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)
      return IoStatus::fail(code_from_errno(errno), description_ + ": write: " + std::strerror(errno), done);
    pollfd p{fd_, POLLOUT, 0};
    const int wait = ms_until(deadline);
    if (wait == 0) return IoStatus::fail(IoCode::Timeout, description_ + ": write timed out", done);
    const int r = ::poll(&p, 1, wait);
    if (r < 0 && errno != EINTR) return IoStatus::fail(code_from_errno(errno), description_ + ": poll: " + std::strerror(errno), done);
    if (r > 0 && (p.revents & (POLLERR | POLLHUP)) && !(p.revents & POLLOUT))
      return IoStatus::fail(IoCode::Closed, description_ + ": the device hung up", done);
  }
  return IoStatus::good(done);
}

IoStatus FdTransport::read(std::span<std::uint8_t> out, Deadline deadline) {
  if (fd_ < 0) return IoStatus::fail(IoCode::NotOpen, description_ + ": not open");
  if (out.empty()) return IoStatus::good();
  for (;;) {
    const ssize_t n = ::read(fd_, out.data(), out.size());
    if (n > 0) return IoStatus::good(static_cast<std::size_t>(n));
    if (n == 0 && !::isatty(fd_)) return IoStatus::fail(IoCode::Closed, description_ + ": end of stream (the device closed the link)");
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)
      return IoStatus::fail(code_from_errno(errno), description_ + ": read: " + std::strerror(errno));
    const int wait = ms_until(deadline);
    if (wait == 0) return IoStatus::fail(IoCode::Timeout, description_ + ": read timed out");
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, wait);
    if (r < 0 && errno != EINTR) return IoStatus::fail(code_from_errno(errno), description_ + ": poll: " + std::strerror(errno));
    if (r > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL)) && !(p.revents & POLLIN))
      return IoStatus::fail(IoCode::Closed, description_ + ": the device hung up");
  }
}

IoStatus FdTransport::drain(Deadline deadline) {
  if (fd_ < 0) return IoStatus::fail(IoCode::NotOpen, description_ + ": not open");
  for (;;) {
    if (pending_output() <= 0) return IoStatus::good();
    if (Clock::now() >= deadline) return IoStatus::fail(IoCode::Timeout, description_ + ": output did not drain before the deadline");
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

IoStatus FdTransport::flush() {
  if (fd_ < 0) return IoStatus::fail(IoCode::NotOpen, description_ + ": not open");
  if (::isatty(fd_)) ::tcflush(fd_, TCIOFLUSH);
  return IoStatus::good();
}

namespace {

class RawFdTransport final : public FdTransport {
public:
  RawFdTransport(int fd, std::string d) : FdTransport(std::move(d)) {
    fd_ = fd;
    ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) | O_NONBLOCK);
  }
  IoStatus open(Deadline) override { return fd_ >= 0 ? IoStatus::good() : IoStatus::fail(IoCode::NotOpen, "closed"); }

protected:
  long pending_output() const override {
    int n = 0;
    if (::ioctl(fd_, TIOCOUTQ, &n) != 0) return 0;
    return n;
  }
};

class FileTransport final : public FdTransport {
public:
  FileTransport(std::string path, bool truncate) : FdTransport("file:" + path), path_(std::move(path)), truncate_(truncate) {}
  IoStatus open(Deadline) override {
    if (fd_ >= 0) return IoStatus::good();
    int flags = O_NOCTTY | O_NONBLOCK | O_CLOEXEC;
    fd_ = ::open(path_.c_str(), flags | O_RDWR);
    if (fd_ < 0 && (errno == EACCES || errno == EISDIR || errno == EROFS || errno == ENOENT))
      fd_ = ::open(path_.c_str(), flags | O_WRONLY | O_CREAT | (truncate_ ? O_TRUNC : O_APPEND), 0644);
    if (fd_ < 0) return IoStatus::fail(code_from_errno(errno), description_ + ": open: " + std::strerror(errno));
    if (truncate_ && !::isatty(fd_)) (void)::ftruncate(fd_, 0);
    return IoStatus::good();
  }
  IoStatus read(std::span<std::uint8_t> out, Deadline deadline) override {
    // A regular file has no replies: reading it would return what was written.
    if (!is_char_device()) {
      std::this_thread::sleep_until(std::min(deadline, Clock::now() + std::chrono::milliseconds(1)));
      (void)out;
      return IoStatus::fail(IoCode::Timeout, description_ + ": a file gives no replies");
    }
    return FdTransport::read(out, deadline);
  }
  IoStatus drain(Deadline deadline) override {
    if (fd_ >= 0 && !is_char_device()) ::fsync(fd_);
    return FdTransport::drain(deadline);
  }

private:
  bool is_char_device() const {
    struct stat st {};
    return fd_ >= 0 && ::fstat(fd_, &st) == 0 && S_ISCHR(st.st_mode);
  }
  std::string path_;
  bool truncate_;
};

}  // namespace

std::unique_ptr<Transport> make_fd_transport(int fd, std::string description) {
  return std::make_unique<RawFdTransport>(fd, std::move(description));
}

std::unique_ptr<Transport> make_file_transport(std::string path, bool truncate) {
  return std::make_unique<FileTransport>(std::move(path), truncate);
}

}  // namespace coverit::devices
