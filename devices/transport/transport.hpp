#pragma once
// One interface for every link to a device: serial (libserialport, or POSIX termios for
// pseudo-terminals and socat links), USB bulk (libusb), raw TCP, a file or device node.
// Devices return status values, never exceptions; every blocking call takes a deadline.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace coverit::devices {

using Clock = std::chrono::steady_clock;
using Deadline = Clock::time_point;

inline Deadline deadline_in(std::chrono::milliseconds ms) { return Clock::now() + ms; }

enum class IoCode {
  Ok,
  Timeout,       ///< the deadline passed (partial progress is in `bytes`)
  Closed,        ///< the other end went away (hang-up, EOF, USB unplug)
  NotOpen,
  NotFound,      ///< no such port or device
  Permission,    ///< access denied (udev rules, dialout group)
  Busy,          ///< claimed by another program or driver
  Unsupported,   ///< the operation makes no sense on this transport
  Error,         ///< anything else, see message
};

struct IoStatus {
  IoCode code = IoCode::Ok;
  std::size_t bytes = 0;  ///< bytes moved by read/write (also on Timeout)
  std::string message;    ///< empty on Ok

  bool ok() const { return code == IoCode::Ok; }
  static IoStatus good(std::size_t n = 0) { return {IoCode::Ok, n, {}}; }
  static IoStatus fail(IoCode c, std::string msg, std::size_t n = 0) { return {c, n, std::move(msg)}; }
};

std::string_view to_string(IoCode c);

/// Serial line settings (baud, framing, flow control handled by the kernel or UART).
struct LineSettings {
  int baud = 9600;
  int data_bits = 8;
  char parity = 'N';  ///< 'N', 'E', 'O'
  int stop_bits = 1;
  bool rtscts = false;
  bool xonxoff = false;  ///< kernel-level IXON/IXOFF; the drivers do XON/XOFF themselves by default
};

class Transport {
public:
  virtual ~Transport() = default;
  Transport() = default;
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;

  virtual IoStatus open(Deadline deadline) = 0;
  /// Drains what was written (until the deadline), then closes. Safe to call twice.
  virtual IoStatus close(Deadline deadline) = 0;
  /// Writes all of data unless the deadline passes or the link fails.
  virtual IoStatus write(std::span<const std::uint8_t> data, Deadline deadline) = 0;
  /// Returns as soon as at least one byte was read (up to out.size()), or at the deadline
  /// with 0 bytes and IoCode::Timeout. A deadline in the past polls without waiting.
  virtual IoStatus read(std::span<std::uint8_t> out, Deadline deadline) = 0;
  /// Waits until everything written has left the host.
  virtual IoStatus drain(Deadline deadline) = 0;
  /// Discards unread input and unsent output.
  virtual IoStatus flush() = 0;
  virtual bool is_open() const = 0;
  /// "serial:/dev/ttyUSB0@9600", "tcp:127.0.0.1:9100", ...
  virtual std::string describe() const = 0;

  IoStatus write(std::string_view s, Deadline deadline) {
    return write(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), deadline);
  }
};

/// termios on a tty or pty path (what libserialport cannot open: /dev/pts/N, socat links).
std::unique_ptr<Transport> make_termios_transport(std::string path, LineSettings settings);
/// libserialport on a named port (/dev/ttyUSB0, /dev/ttyACM0).
std::unique_ptr<Transport> make_serialport_transport(std::string port, LineSettings settings);
/// Raw TCP (network cutters listen on 9100).
std::unique_ptr<Transport> make_tcp_transport(std::string host, int port);
/// A file or device node (/dev/usb/lp0): written, and read when it can be.
std::unique_ptr<Transport> make_file_transport(std::string path, bool truncate);
/// An already open file descriptor (socketpair, pty master); takes ownership.
std::unique_ptr<Transport> make_fd_transport(int fd, std::string description);

struct UsbSelector {
  std::uint16_t vendor_id = 0;
  std::optional<std::uint16_t> product_id;
  std::string product_match;  ///< substring of the product string, when no product id
  int interface_number = 0;
  std::uint8_t endpoint_out = 0x01;
  std::uint8_t endpoint_in = 0x82;
  int bus = -1;      ///< -1: any
  int address = -1;  ///< -1: any
};
/// libusb bulk transfer: finds the device, detaches a kernel driver, claims the interface.
std::unique_ptr<Transport> make_usb_transport(UsbSelector selector);

}  // namespace coverit::devices
