// USB bulk transfers through libusb: find by ids (or product string), detach a kernel
// driver, claim the interface, bulk OUT in chunks and bulk IN with timeouts. After an
// unplug, close() then open() finds the device again (it may have a new address).
#include <libusb-1.0/libusb.h>

#include <algorithm>

#include "devices/transport/enumerate.hpp"
#include "devices/transport/fd_transport.hpp"

namespace coverit::devices {
namespace {

IoCode code_of(int r) {
  switch (r) {
    case LIBUSB_ERROR_TIMEOUT: return IoCode::Timeout;
    case LIBUSB_ERROR_NO_DEVICE: return IoCode::Closed;
    case LIBUSB_ERROR_ACCESS: return IoCode::Permission;
    case LIBUSB_ERROR_BUSY: return IoCode::Busy;
    case LIBUSB_ERROR_NOT_FOUND: return IoCode::NotFound;
    case LIBUSB_ERROR_NOT_SUPPORTED: return IoCode::Unsupported;
    case LIBUSB_ERROR_PIPE: return IoCode::Error;
    default: return IoCode::Error;
  }
}

std::string hex4(unsigned v) {
  static const char* d = "0123456789abcdef";
  std::string s(4, '0');
  for (int i = 3; i >= 0; --i, v >>= 4) s[static_cast<std::size_t>(i)] = d[v & 15];
  return s;
}

std::string string_descriptor(libusb_device_handle* h, std::uint8_t index) {
  if (!h || index == 0) return {};
  unsigned char buf[256];
  const int n = libusb_get_string_descriptor_ascii(h, index, buf, sizeof buf);
  return n > 0 ? std::string(reinterpret_cast<char*>(buf), static_cast<std::size_t>(n)) : std::string();
}

constexpr std::size_t kChunk = 4096;

class UsbTransport final : public Transport {
public:
  explicit UsbTransport(UsbSelector s) : s_(std::move(s)) {}
  ~UsbTransport() override { release(); }

  IoStatus open(Deadline) override {
    if (handle_) return IoStatus::good();
    if (!ctx_) {
      if (const int r = libusb_init(&ctx_); r != 0) {
        ctx_ = nullptr;
        return IoStatus::fail(code_of(r), describe() + ": libusb_init: " + libusb_strerror(r));
      }
    }
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(ctx_, &list);
    if (n < 0) return IoStatus::fail(code_of(static_cast<int>(n)), describe() + ": cannot list USB devices");
    IoStatus result = IoStatus::fail(IoCode::NotFound, describe() + ": no such USB device is plugged in");
    for (ssize_t i = 0; i < n && !handle_; ++i) {
      libusb_device* dev = list[i];
      libusb_device_descriptor dd{};
      if (libusb_get_device_descriptor(dev, &dd) != 0 || dd.idVendor != s_.vendor_id) continue;
      if (s_.product_id && dd.idProduct != *s_.product_id) continue;
      if (s_.bus >= 0 && libusb_get_bus_number(dev) != s_.bus) continue;
      if (s_.address >= 0 && libusb_get_device_address(dev) != s_.address) continue;
      libusb_device_handle* h = nullptr;
      if (const int r = libusb_open(dev, &h); r != 0) {
        result = IoStatus::fail(code_of(r), describe() + ": open: " + libusb_strerror(r) +
                                                (r == LIBUSB_ERROR_ACCESS ? " (add a udev rule giving your user access)" : ""));
        continue;
      }
      if (!s_.product_id && !s_.product_match.empty() &&
          string_descriptor(h, dd.iProduct).find(s_.product_match) == std::string::npos) {
        libusb_close(h);
        continue;
      }
      libusb_set_auto_detach_kernel_driver(h, 1);
      if (libusb_kernel_driver_active(h, s_.interface_number) == 1) {
        const int r = libusb_detach_kernel_driver(h, s_.interface_number);
        if (r != 0 && r != LIBUSB_ERROR_NOT_FOUND) {
          result = IoStatus::fail(code_of(r), describe() + ": cannot detach the kernel driver: " + libusb_strerror(r));
          libusb_close(h);
          continue;
        }
      }
      if (const int r = libusb_claim_interface(h, s_.interface_number); r != 0) {
        result = IoStatus::fail(code_of(r), describe() + ": claim interface: " + libusb_strerror(r));
        libusb_close(h);
        continue;
      }
      handle_ = h;
      result = IoStatus::good();
    }
    libusb_free_device_list(list, 1);
    return result;
  }

  IoStatus close(Deadline deadline) override {
    IoStatus d = drain(deadline);  // bulk OUT is synchronous: written means taken by the device
    release();
    return d.code == IoCode::Timeout ? d : IoStatus::good();
  }

  IoStatus write(std::span<const std::uint8_t> data, Deadline deadline) override {
    if (!handle_) return IoStatus::fail(IoCode::NotOpen, describe() + ": not open");
    std::size_t done = 0;
    while (done < data.size()) {
      const int ms = ms_until(deadline);
      if (ms == 0) return IoStatus::fail(IoCode::Timeout, describe() + ": write timed out (the device takes no more data)", done);
      const int len = static_cast<int>(std::min(kChunk, data.size() - done));
      int sent = 0;
      const int r = libusb_bulk_transfer(handle_, s_.endpoint_out, const_cast<std::uint8_t*>(data.data() + done), len, &sent,
                                         static_cast<unsigned>(ms));
      done += static_cast<std::size_t>(std::max(sent, 0));
      if (r == LIBUSB_ERROR_TIMEOUT) continue;
      if (r != 0) return IoStatus::fail(code_of(r), describe() + ": bulk OUT: " + libusb_strerror(r), done);
    }
    return IoStatus::good(done);
  }

  IoStatus read(std::span<std::uint8_t> out, Deadline deadline) override {
    if (!handle_) return IoStatus::fail(IoCode::NotOpen, describe() + ": not open");
    const int ms = std::max(1, ms_until(deadline));
    int got = 0;
    const int r = libusb_bulk_transfer(handle_, s_.endpoint_in, out.data(), static_cast<int>(std::min<std::size_t>(out.size(), 64 * 1024)),
                                       &got, static_cast<unsigned>(ms));
    if (got > 0) return IoStatus::good(static_cast<std::size_t>(got));
    if (r == 0 || r == LIBUSB_ERROR_TIMEOUT) return IoStatus::fail(IoCode::Timeout, describe() + ": read timed out");
    return IoStatus::fail(code_of(r), describe() + ": bulk IN: " + libusb_strerror(r));
  }

  IoStatus drain(Deadline) override { return handle_ ? IoStatus::good() : IoStatus::fail(IoCode::NotOpen, describe() + ": not open"); }
  IoStatus flush() override { return handle_ ? IoStatus::good() : IoStatus::fail(IoCode::NotOpen, describe() + ": not open"); }
  bool is_open() const override { return handle_ != nullptr; }
  std::string describe() const override {
    return "usb:" + hex4(s_.vendor_id) + ":" + (s_.product_id ? hex4(*s_.product_id) : "\"" + s_.product_match + "\"");
  }
  using Transport::write;

private:
  void release() {
    if (handle_) {
      libusb_release_interface(handle_, s_.interface_number);
      libusb_close(handle_);
      handle_ = nullptr;
    }
    if (ctx_) {
      libusb_exit(ctx_);
      ctx_ = nullptr;
    }
  }
  UsbSelector s_;
  libusb_context* ctx_ = nullptr;
  libusb_device_handle* handle_ = nullptr;
};

}  // namespace

std::unique_ptr<Transport> make_usb_transport(UsbSelector selector) { return std::make_unique<UsbTransport>(std::move(selector)); }

std::vector<UsbDeviceInfo> list_usb_devices(std::string* error) {
  std::vector<UsbDeviceInfo> out;
  libusb_context* ctx = nullptr;
  if (const int r = libusb_init(&ctx); r != 0) {
    if (error) *error = std::string("libusb_init: ") + libusb_strerror(r);
    return out;
  }
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor dd{};
    if (libusb_get_device_descriptor(list[i], &dd) != 0) continue;
    UsbDeviceInfo d;
    d.bus = libusb_get_bus_number(list[i]);
    d.address = libusb_get_device_address(list[i]);
    d.vendor_id = dd.idVendor;
    d.product_id = dd.idProduct;
    libusb_device_handle* h = nullptr;
    if (libusb_open(list[i], &h) == 0) {
      d.manufacturer = string_descriptor(h, dd.iManufacturer);
      d.product = string_descriptor(h, dd.iProduct);
      d.serial_number = string_descriptor(h, dd.iSerialNumber);
      libusb_close(h);
    }
    out.push_back(std::move(d));
  }
  if (n >= 0) libusb_free_device_list(list, 1);
  else if (error) *error = "cannot list USB devices";
  libusb_exit(ctx);
  return out;
}

}  // namespace coverit::devices
