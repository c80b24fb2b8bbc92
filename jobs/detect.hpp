#pragma once
// Device detection for coveritd: what is plugged in (serial ports through libserialport,
// USB devices through libusb), which shipped profiles each one's USB id matches, which
// configured device it is, and whether each configured device's port is there now (the
// controller polls this to notice an unplug and a re-plug). Everything but
// enumerate_ports() is a pure function of an enumeration, so it is tested without hardware.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "devices/transport/enumerate.hpp"
#include "jobs/config.hpp"

namespace coverit::jobs {

/// One USB id a profile claims: vendor plus product id, or vendor plus a substring of the
/// USB product string (cutter profiles with product-match).
struct ProfileUsbId {
  std::string profile;                      ///< profile id
  std::string kind;                         ///< "cutter" or "printer"
  std::uint16_t vendor_id = 0;
  std::optional<std::uint16_t> product_id;  ///< absent: match product_match in the product string
  std::string product_match;
};

/// The USB ids of the profiles in both folders (empty path: the shipped folder). Throws
/// UserError on a bad profile, as the loaders do.
std::vector<ProfileUsbId> profile_usb_ids(const std::filesystem::path& cutter_profiles = {}, const std::filesystem::path& printer_profiles = {});

/// The profiles (ids, sorted, once each) a USB id matches.
std::vector<std::string> match_profiles(const std::vector<ProfileUsbId>& ids, std::uint16_t vendor_id, std::uint16_t product_id,
                                        const std::string& product);

struct Enumeration {
  std::vector<devices::SerialPortInfo> serial;
  std::vector<devices::UsbDeviceInfo> usb;
  std::string serial_error, usb_error;  ///< why a list could not be made (empty: fine)
};

/// Lists the serial ports and USB devices now (non-blocking system queries).
Enumeration enumerate_ports();

/// True when finding the device needs an enumeration (a serial number, or a USB port);
/// a path port is found by the path alone, tcp and sim ports are always there.
bool needs_enumeration(const DeviceConfig& d);

struct Presence {
  bool present = true;
  std::string port;  ///< where the device is now (the serial number's port; else as configured)
  std::string why;   ///< when absent: what was looked for
};

/// Whether a configured device's port is there: "sim" and "tcp:" always; with a serial
/// number, the serial port (or, for a "usb" port, the USB device) that has it; "usb" and
/// "usb:BUS:ADDR", a USB device matching the profile's ids (at that address); a path
/// ("/dev/ttyUSB0", a symlink, "file:PATH"), when it exists.
Presence locate(const DeviceConfig& d, const Enumeration& e, const std::vector<ProfileUsbId>& ids);

struct DetectedPort {
  std::string kind;  ///< "serial" or "usb"
  std::string port;  ///< "/dev/ttyUSB0", or "usb:BUS:ADDR"
  std::string description;
  std::optional<std::uint16_t> vendor_id, product_id;
  std::string serial_number, manufacturer, product;
  std::vector<std::string> profiles;  ///< profiles its USB id matches
  std::string device;                 ///< the configured device on it ("": none)
};

/// Every detected port with its matching profiles and configured device.
std::vector<DetectedPort> detect_ports(const Enumeration& e, const std::vector<DeviceConfig>& devices, const std::vector<ProfileUsbId>& ids);

nlohmann::json to_json(const DetectedPort& p);

/// "0b4d:1137".
std::string usb_id_text(std::uint16_t vendor_id, std::uint16_t product_id);

}  // namespace coverit::jobs
