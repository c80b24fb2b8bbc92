#pragma once
// A Transport over a POSIX file descriptor (non-blocking, poll with deadlines). The
// termios, TCP, file and raw-fd transports are this with their own open and drain.
#include <string>

#include "devices/transport/transport.hpp"

namespace coverit::devices {

class FdTransport : public Transport {
public:
  ~FdTransport() override;
  IoStatus close(Deadline deadline) override;
  IoStatus write(std::span<const std::uint8_t> data, Deadline deadline) override;
  IoStatus read(std::span<std::uint8_t> out, Deadline deadline) override;
  IoStatus drain(Deadline deadline) override;
  IoStatus flush() override;
  bool is_open() const override { return fd_ >= 0; }
  std::string describe() const override { return description_; }
  using Transport::write;

protected:
  explicit FdTransport(std::string description) : description_(std::move(description)) {}
  /// Bytes still queued for sending (0 when unknown).
  virtual long pending_output() const { return 0; }
  int fd_ = -1;
  std::string description_;
};

/// errno to a status code.
IoCode code_from_errno(int err);
/// Milliseconds from now to the deadline, clamped to [0, 1000*3600].
int ms_until(Deadline d);

}  // namespace coverit::devices
