#include "jobs/detect.hpp"

#include <algorithm>
#include <cstdio>

#include "devices/profile/cutter_profile.hpp"
#include "devices/profile/printer_profile.hpp"

namespace coverit::jobs {

namespace fs = std::filesystem;

std::string usb_id_text(std::uint16_t vendor_id, std::uint16_t product_id) {
  char b[16];
  std::snprintf(b, sizeof b, "%04x:%04x", static_cast<unsigned>(vendor_id), static_cast<unsigned>(product_id));
  return b;
}

std::vector<ProfileUsbId> profile_usb_ids(const fs::path& cutter_profiles, const fs::path& printer_profiles) {
  std::vector<ProfileUsbId> out;
  for (const auto& p : devices::load_cutter_profiles(cutter_profiles.empty() ? devices::default_cutter_profile_dir() : cutter_profiles))
    if (p.usb) out.push_back({p.id, "cutter", p.usb->vendor_id, p.usb->product_id, p.usb->product_match});
  for (const auto& p : devices::load_printer_profiles(printer_profiles.empty() ? devices::default_printer_profile_dir() : printer_profiles))
    for (const auto& u : p.usb) out.push_back({p.id, "printer", u.vendor_id, u.product_id, ""});
  return out;
}

std::vector<std::string> match_profiles(const std::vector<ProfileUsbId>& ids, std::uint16_t vendor_id, std::uint16_t product_id,
                                        const std::string& product) {
  std::vector<std::string> out;
  for (const auto& i : ids) {
    if (i.vendor_id != vendor_id) continue;
    const bool ok = i.product_id ? *i.product_id == product_id : (!i.product_match.empty() && product.find(i.product_match) != std::string::npos);
    if (ok) out.push_back(i.profile);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Enumeration enumerate_ports() {
  Enumeration e;
  e.serial = devices::list_serial_ports(&e.serial_error);
  e.usb = devices::list_usb_devices(&e.usb_error);
  return e;
}

namespace {

bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

bool is_usb_port(const std::string& port) { return port == "usb" || starts_with(port, "usb:"); }

// "usb:BUS:ADDR" → bus, address; false for plain "usb" or a malformed one.
bool usb_address(const std::string& port, int& bus, int& addr) {
  if (!starts_with(port, "usb:")) return false;
  return std::sscanf(port.c_str() + 4, "%d:%d", &bus, &addr) == 2;
}

bool has(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

// The same file: equal paths, or both resolving to one node (a symlink to a tty).
bool same_path(const std::string& a, const std::string& b) {
  if (a == b) return true;
  std::error_code e1, e2;
  const fs::path ca = fs::canonical(a, e1), cb = fs::canonical(b, e2);
  return !e1 && !e2 && ca == cb;
}

}  // namespace

bool needs_enumeration(const DeviceConfig& d) { return !d.simulated() && (!d.serial_number.empty() || is_usb_port(d.port)); }

Presence locate(const DeviceConfig& d, const Enumeration& e, const std::vector<ProfileUsbId>& ids) {
  Presence p;
  p.port = d.port;
  if (d.simulated() || starts_with(d.port, "tcp:")) return p;
  if (!d.serial_number.empty()) {
    if (!is_usb_port(d.port)) {
      for (const auto& s : e.serial)
        if (s.serial_number == d.serial_number) {
          p.port = s.name;
          return p;
        }
    } else {
      for (const auto& u : e.usb)
        if (u.serial_number == d.serial_number && has(match_profiles(ids, u.vendor_id, u.product_id, u.product), d.profile)) {
          p.port = "usb:" + std::to_string(u.bus) + ":" + std::to_string(u.address);
          return p;
        }
    }
    p.present = false;
    p.why = "no port with USB serial number '" + d.serial_number + "'";
    return p;
  }
  if (is_usb_port(d.port)) {
    int bus = 0, addr = 0;
    const bool at = usb_address(d.port, bus, addr);
    for (const auto& u : e.usb) {
      if (at && (u.bus != bus || u.address != addr)) continue;
      if (has(match_profiles(ids, u.vendor_id, u.product_id, u.product), d.profile)) return p;
    }
    p.present = false;
    p.why = "no USB device matching profile '" + d.profile + "'" + (at ? " at " + d.port : "");
    return p;
  }
  const std::string path = starts_with(d.port, "file:") ? d.port.substr(5) : d.port;
  std::error_code ec;
  if (!fs::exists(path, ec)) {  // follows a symlink: a dangling link is an absent port
    p.present = false;
    p.why = "no " + path;
  }
  return p;
}

std::vector<DetectedPort> detect_ports(const Enumeration& e, const std::vector<DeviceConfig>& devices, const std::vector<ProfileUsbId>& ids) {
  std::vector<DetectedPort> out;
  for (const auto& s : e.serial) {
    DetectedPort p;
    p.kind = "serial";
    p.port = s.name;
    p.description = s.description;
    p.vendor_id = s.usb_vendor_id;
    p.product_id = s.usb_product_id;
    p.serial_number = s.serial_number;
    p.manufacturer = s.manufacturer;
    p.product = s.product;
    if (s.usb_vendor_id && s.usb_product_id) p.profiles = match_profiles(ids, *s.usb_vendor_id, *s.usb_product_id, s.product.empty() ? s.description : s.product);
    for (const auto& d : devices) {
      if (d.simulated() || is_usb_port(d.port)) continue;
      if ((!d.serial_number.empty() && d.serial_number == s.serial_number) || (d.serial_number.empty() && same_path(d.port, s.name))) {
        p.device = d.name;
        break;
      }
    }
    out.push_back(std::move(p));
  }
  for (const auto& u : e.usb) {
    DetectedPort p;
    p.kind = "usb";
    p.port = "usb:" + std::to_string(u.bus) + ":" + std::to_string(u.address);
    p.vendor_id = u.vendor_id;
    p.product_id = u.product_id;
    p.serial_number = u.serial_number;
    p.manufacturer = u.manufacturer;
    p.product = u.product;
    p.description = u.product;
    p.profiles = match_profiles(ids, u.vendor_id, u.product_id, u.product);
    for (const auto& d : devices) {
      if (d.simulated() || !is_usb_port(d.port) || !has(p.profiles, d.profile)) continue;
      if (!d.serial_number.empty() && d.serial_number != u.serial_number) continue;
      int bus = 0, addr = 0;
      if (usb_address(d.port, bus, addr) && (bus != u.bus || addr != u.address)) continue;
      p.device = d.name;
      break;
    }
    out.push_back(std::move(p));
  }
  return out;
}

nlohmann::json to_json(const DetectedPort& p) {
  nlohmann::json j{{"kind", p.kind},
                   {"port", p.port},
                   {"description", p.description},
                   {"serial_number", p.serial_number},
                   {"manufacturer", p.manufacturer},
                   {"product", p.product},
                   {"profiles", p.profiles},
                   {"device", p.device}};
  j["usb_id"] = p.vendor_id && p.product_id ? nlohmann::json(usb_id_text(*p.vendor_id, *p.product_id)) : nlohmann::json(nullptr);
  return j;
}

}  // namespace coverit::jobs
