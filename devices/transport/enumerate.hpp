#pragma once
// What is plugged in: serial ports (libserialport) and USB devices (libusb).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace coverit::devices {

struct SerialPortInfo {
  std::string name;         ///< /dev/ttyUSB0
  std::string description;  ///< libserialport's description
  std::optional<std::uint16_t> usb_vendor_id, usb_product_id;
  std::string serial_number;  ///< USB serial number (empty: none, or not a USB port)
  std::string manufacturer;   ///< USB manufacturer string (empty: unknown)
  std::string product;        ///< USB product string (empty: unknown)
};

struct UsbDeviceInfo {
  int bus = 0;
  int address = 0;
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  std::string manufacturer;  ///< empty when the strings cannot be read (permissions)
  std::string product;
  std::string serial_number;  ///< empty when absent or unreadable
};

/// Empty (with the reason in *error) when the ports cannot be listed.
std::vector<SerialPortInfo> list_serial_ports(std::string* error = nullptr);
std::vector<UsbDeviceInfo> list_usb_devices(std::string* error = nullptr);

}  // namespace coverit::devices
