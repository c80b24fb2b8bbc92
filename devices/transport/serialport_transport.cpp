// Serial through libserialport: enumeration with USB ids, open, baud, framing, flow control.
#include <libserialport.h>

#include <thread>

#include "devices/transport/enumerate.hpp"
#include "devices/transport/fd_transport.hpp"

namespace coverit::devices {
namespace {

IoCode code_of(sp_return r) {
  switch (r) {
    case SP_ERR_ARG: return IoCode::Error;
    case SP_ERR_FAIL: return code_from_errno(errno);
    case SP_ERR_SUPP: return IoCode::Unsupported;
    default: return IoCode::Error;
  }
}

std::string last_message() {
  char* m = sp_last_error_message();
  std::string s = m ? m : "unknown error";
  sp_free_error_message(m);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

unsigned timeout_ms(Deadline d) {
  const int ms = ms_until(d);
  return ms <= 0 ? 1u : static_cast<unsigned>(ms);
}

class SerialPortTransport final : public Transport {
public:
  SerialPortTransport(std::string name, LineSettings s) : name_(std::move(name)), s_(s) {}
  ~SerialPortTransport() override {
    if (port_) {
      sp_close(port_);
      sp_free_port(port_);
    }
  }

  IoStatus open(Deadline) override {
    if (port_) return IoStatus::good();
    if (sp_get_port_by_name(name_.c_str(), &port_) != SP_OK) {
      port_ = nullptr;
      return IoStatus::fail(IoCode::NotFound, describe() + ": " + last_message());
    }
    if (const sp_return r = sp_open(port_, SP_MODE_READ_WRITE); r != SP_OK) {
      const IoCode c = code_of(r);
      const std::string m = last_message();
      sp_free_port(port_);
      port_ = nullptr;
      return IoStatus::fail(c, describe() + ": open: " + m);
    }
    sp_set_baudrate(port_, s_.baud);
    sp_set_bits(port_, s_.data_bits);
    sp_set_parity(port_, s_.parity == 'E' ? SP_PARITY_EVEN : s_.parity == 'O' ? SP_PARITY_ODD : SP_PARITY_NONE);
    sp_set_stopbits(port_, s_.stop_bits);
    sp_set_flowcontrol(port_, s_.rtscts ? SP_FLOWCONTROL_RTSCTS : s_.xonxoff ? SP_FLOWCONTROL_XONXOFF : SP_FLOWCONTROL_NONE);
    return IoStatus::good();
  }
  IoStatus close(Deadline deadline) override {
    if (!port_) return IoStatus::good();
    IoStatus d = drain(deadline);
    sp_close(port_);
    sp_free_port(port_);
    port_ = nullptr;
    return d.code == IoCode::Timeout ? d : IoStatus::good();
  }
  IoStatus write(std::span<const std::uint8_t> data, Deadline deadline) override {
    if (!port_) return IoStatus::fail(IoCode::NotOpen, describe() + ": not open");
    std::size_t done = 0;
    while (done < data.size()) {
      if (Clock::now() >= deadline) return IoStatus::fail(IoCode::Timeout, describe() + ": write timed out", done);
      const int n = sp_blocking_write(port_, data.data() + done, data.size() - done, timeout_ms(deadline));
      if (n < 0) return IoStatus::fail(code_of(static_cast<sp_return>(n)), describe() + ": write: " + last_message(), done);
      done += static_cast<std::size_t>(n);
    }
    return IoStatus::good(done);
  }
  IoStatus read(std::span<std::uint8_t> out, Deadline deadline) override {
    if (!port_) return IoStatus::fail(IoCode::NotOpen, describe() + ": not open");
    const int n = ms_until(deadline) == 0 ? sp_nonblocking_read(port_, out.data(), out.size())
                                          : sp_blocking_read_next(port_, out.data(), out.size(), timeout_ms(deadline));
    if (n < 0) return IoStatus::fail(code_of(static_cast<sp_return>(n)), describe() + ": read: " + last_message());
    if (n == 0) return IoStatus::fail(IoCode::Timeout, describe() + ": read timed out");
    return IoStatus::good(static_cast<std::size_t>(n));
  }
  IoStatus drain(Deadline deadline) override {
    if (!port_) return IoStatus::fail(IoCode::NotOpen, describe() + ": not open");
    // sp_drain() has no timeout: poll the output queue instead.
    while (sp_output_waiting(port_) > 0) {
      if (Clock::now() >= deadline) return IoStatus::fail(IoCode::Timeout, describe() + ": output did not drain before the deadline");
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return IoStatus::good();
  }
  IoStatus flush() override {
    if (!port_) return IoStatus::fail(IoCode::NotOpen, describe() + ": not open");
    sp_flush(port_, SP_BUF_BOTH);
    return IoStatus::good();
  }
  bool is_open() const override { return port_ != nullptr; }
  std::string describe() const override { return "serial:" + name_ + "@" + std::to_string(s_.baud); }
  using Transport::write;

private:
  std::string name_;
  LineSettings s_;
  sp_port* port_ = nullptr;
};

}  // namespace

std::unique_ptr<Transport> make_serialport_transport(std::string port, LineSettings settings) {
  return std::make_unique<SerialPortTransport>(std::move(port), settings);
}

std::vector<SerialPortInfo> list_serial_ports(std::string* error) {
  std::vector<SerialPortInfo> out;
  sp_port** ports = nullptr;
  if (sp_list_ports(&ports) != SP_OK) {
    if (error) *error = last_message();
    return out;
  }
  for (sp_port** p = ports; *p; ++p) {
    SerialPortInfo i;
    i.name = sp_get_port_name(*p);
    if (const char* d = sp_get_port_description(*p)) i.description = d;
    if (sp_get_port_transport(*p) == SP_TRANSPORT_USB) {
      int vid = 0, pid = 0;
      if (sp_get_port_usb_vid_pid(*p, &vid, &pid) == SP_OK) {
        i.usb_vendor_id = static_cast<std::uint16_t>(vid);
        i.usb_product_id = static_cast<std::uint16_t>(pid);
      }
      if (const char* v = sp_get_port_usb_serial(*p)) i.serial_number = v;
      if (const char* v = sp_get_port_usb_manufacturer(*p)) i.manufacturer = v;
      if (const char* v = sp_get_port_usb_product(*p)) i.product = v;
    }
    out.push_back(std::move(i));
  }
  sp_free_port_list(ports);
  return out;
}

}  // namespace coverit::devices
