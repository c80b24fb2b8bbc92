#include "devices/driver/driver.hpp"

#include <charconv>

#include "devices/protocol/numbers.hpp"

namespace coverit::devices {
namespace {

struct Entry {
  const char* protocol;
  std::unique_ptr<Driver> (*make)(const CutterProfile&);
};
constexpr Entry kDrivers[] = {{"hpgl", &make_hpgl_driver}, {"gpgl", &make_gpgl_driver}, {"grbl", &make_grbl_driver}};

std::string num(double v) {
  std::string s;
  append_fixed(s, v, 3);
  return s;
}

}  // namespace

std::string to_string(JobState s) {
  switch (s) {
    case JobState::Done: return "done";
    case JobState::Failed: return "failed";
    case JobState::Cancelled: return "cancelled";
  }
  return "failed";
}

std::unique_ptr<Driver> make_driver(const CutterProfile& profile) {
  for (const Entry& e : kDrivers)
    if (profile.protocol == e.protocol) return e.make(profile);
  return nullptr;
}

std::vector<std::string> driver_names() {
  std::vector<std::string> out;
  for (const Entry& e : kDrivers) out.emplace_back(e.protocol);
  return out;
}

std::string check_tool_path(const CutterProfile& p, const ToolPath& path) {
  if (!p.find_tool(path.tool)) {
    std::string names;
    for (const Tool& t : p.tools) names += (names.empty() ? "" : ", ") + t.name;
    return p.id + " has no tool '" + path.tool + "' (it has: " + names + ")";
  }
  if (path.speed && !p.speed.contains(*path.speed))
    return "speed " + num(*path.speed) + " " + p.speed.unit + " is outside " + p.id + "'s range " + num(p.speed.min) + ".." +
           num(p.speed.max) + " " + p.speed.unit;
  if (path.force && !p.force.contains(*path.force))
    return "force " + num(*path.force) + " " + p.force.unit + " is outside " + p.id + "'s range " + num(p.force.min) + ".." +
           num(p.force.max) + " " + p.force.unit;
  for (std::size_t i = 0; i < path.polylines.size(); ++i)
    for (const PointMm& q : path.polylines[i])
      if (!(q.x >= 0 && q.y >= 0 && q.x <= p.width_mm && q.y <= p.length_mm))
        return "polyline " + std::to_string(i + 1) + " leaves the cut area (point " + num(q.x) + ", " + num(q.y) + " mm; the area is " +
               num(p.width_mm) + " x " + num(p.length_mm) + " mm)";
  return {};
}

std::unique_ptr<Transport> make_transport_for(const CutterProfile& p, const std::string& spec, std::string* error) {
  auto err = [&](std::string m) -> std::unique_ptr<Transport> {
    if (error) *error = std::move(m);
    return nullptr;
  };
  LineSettings ls;
  if (p.serial) {
    ls.baud = p.serial->baud;
    ls.data_bits = p.serial->data_bits;
    ls.parity = p.serial->parity == Parity::Even ? 'E' : p.serial->parity == Parity::Odd ? 'O' : 'N';
    ls.stop_bits = p.serial->stop_bits;
    ls.rtscts = p.serial->flow == FlowControl::RtsCts;
  }
  if (spec.rfind("tcp:", 0) == 0) {
    const std::string rest = spec.substr(4);
    const std::size_t colon = rest.rfind(':');
    std::string host = rest.substr(0, colon);
    int port = p.tcp ? p.tcp->port : 9100;
    if (colon != std::string::npos) {
      auto v = parse_long(rest.substr(colon + 1));
      if (!v || *v <= 0 || *v > 65535) return err("bad TCP port in '" + spec + "'");
      port = static_cast<int>(*v);
    } else {
      host = rest;
    }
    if (host.empty()) host = p.tcp ? p.tcp->host : "";
    if (host.empty()) return err("no host in '" + spec + "'");
    return make_tcp_transport(host, port);
  }
  if (spec.rfind("file:", 0) == 0) return make_file_transport(spec.substr(5), true);
  if (spec.empty() || spec.rfind("usb", 0) == 0) {
    if (!p.usb) return err(p.id + " has no USB transport; give a port (" + p.id + "@/dev/ttyUSB0 or @tcp:HOST:PORT)");
    UsbSelector s;
    s.vendor_id = p.usb->vendor_id;
    s.product_id = p.usb->product_id;
    s.product_match = p.usb->product_match;
    s.interface_number = p.usb->interface_number;
    s.endpoint_out = p.usb->endpoint_out;
    s.endpoint_in = p.usb->endpoint_in;
    if (spec.size() > 4) {  // usb:BUS:ADDR
      const std::string rest = spec.substr(4);
      const std::size_t colon = rest.find(':');
      auto bus = parse_long(rest.substr(0, colon));
      auto addr = colon == std::string::npos ? std::nullopt : parse_long(rest.substr(colon + 1));
      if (!bus || !addr) return err("bad USB address '" + spec + "' (usb:BUS:ADDR)");
      s.bus = static_cast<int>(*bus);
      s.address = static_cast<int>(*addr);
    }
    return make_usb_transport(s);
  }
  // A path: /dev/usb/lpN is a printer-class node (file); /dev/pts/N and other links go
  // through termios; real serial ports through libserialport.
  if (spec.rfind("/dev/usb/lp", 0) == 0) return make_file_transport(spec, false);
  if (spec.rfind("/dev/pts/", 0) == 0 || spec.rfind("/dev/tty", 0) != 0) return make_termios_transport(spec, ls);
  return make_serialport_transport(spec, ls);
}

}  // namespace coverit::devices
