// jobs/detect: the shipped profiles' USB ids, matching an enumeration of serial ports and
// USB devices (given here, no hardware) to profiles and to configured devices, and
// whether a configured device's port is present (by serial number, USB id, or path).
#include <gtest/gtest.h>

#include <fstream>

#include "core/common/error.hpp"

#include "jobs/config.hpp"
#include "jobs/detect.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using namespace coverit::jobs;

namespace {

devices::SerialPortInfo serial(std::string name, std::uint16_t vid, std::uint16_t pid, std::string sn, std::string product = "") {
  devices::SerialPortInfo s;
  s.name = std::move(name);
  s.description = product.empty() ? "USB serial" : product;
  s.usb_vendor_id = vid;
  s.usb_product_id = pid;
  s.serial_number = std::move(sn);
  s.product = std::move(product);
  return s;
}

devices::UsbDeviceInfo usb(int bus, int addr, std::uint16_t vid, std::uint16_t pid, std::string product, std::string sn = "") {
  devices::UsbDeviceInfo u;
  u.bus = bus;
  u.address = addr;
  u.vendor_id = vid;
  u.product_id = pid;
  u.product = std::move(product);
  u.serial_number = std::move(sn);
  return u;
}

}  // namespace

TEST(Detect, ShippedProfilesCarryUsbIds) {
  const auto ids = profile_usb_ids();
  auto find = [&](const std::string& profile) {
    std::vector<ProfileUsbId> out;
    for (const auto& i : ids)
      if (i.profile == profile) out.push_back(i);
    return out;
  };
  ASSERT_EQ(find("silhouette-cameo-4").size(), 1u);
  EXPECT_EQ(find("silhouette-cameo-4")[0].vendor_id, 0x0b4d);
  EXPECT_EQ(find("silhouette-cameo-4")[0].product_id, 0x1137);
  EXPECT_EQ(find("silhouette-cameo-4")[0].kind, "cutter");
  ASSERT_EQ(find("prusa-mk3s").size(), 1u);
  EXPECT_EQ(find("prusa-mk3s")[0].vendor_id, 0x2c99);
  EXPECT_EQ(find("prusa-mk3s")[0].kind, "printer");
  EXPECT_GE(find("generic-marlin2").size(), 2u);
  EXPECT_TRUE(find("generic-hpgl-serial").empty());  // a plain RS-232 cutter has no USB id
}

TEST(Detect, UsbIdsMatchProfilesByProductIdOrProductString) {
  const auto ids = profile_usb_ids();
  EXPECT_EQ(match_profiles(ids, 0x0b4d, 0x1137, ""), std::vector<std::string>{"silhouette-cameo-4"});
  EXPECT_EQ(match_profiles(ids, 0x2c99, 0x0002, ""), std::vector<std::string>{"prusa-mk3s"});
  // Graphtec: by product string (both CE6000 profiles), not by id.
  EXPECT_EQ(match_profiles(ids, 0x0b4d, 0x1234, "CE6000-60 PLUS"), (std::vector<std::string>{"graphtec-ce6000-gpgl", "graphtec-ce6000-hpgl"}));
  EXPECT_TRUE(match_profiles(ids, 0x0b4d, 0x1234, "").empty());
  EXPECT_TRUE(match_profiles(ids, 0x1d6b, 0x0002, "root hub").empty());
  // A CH340 is on an Ender-3 and on generic Marlin boards.
  EXPECT_EQ(match_profiles(ids, 0x1a86, 0x7523, ""), (std::vector<std::string>{"creality-ender3", "generic-marlin2"}));
}

TEST(Detect, PortsAreMatchedToConfiguredDevices) {
  const auto ids = profile_usb_ids();
  Enumeration e;
  e.serial = {serial("/dev/ttyACM0", 0x2c99, 0x0002, "CZPX1"), serial("/dev/ttyUSB3", 0x1a86, 0x7523, "")};
  e.usb = {usb(1, 7, 0x0b4d, 0x1137, "CAMEO 4", "SN4"), usb(1, 1, 0x1d6b, 0x0002, "root hub")};
  const std::vector<DeviceConfig> devs = {{"printer-a", "printer", "prusa-mk3s", "/dev/ttyACM5", "CZPX1"},
                                          {"printer-b", "printer", "creality-ender3", "/dev/ttyUSB3"},
                                          {"cutter-a", "cutter", "silhouette-cameo-4", "usb"},
                                          {"cutter-b", "cutter", "silhouette-cameo-4", "sim"}};
  const auto ports = detect_ports(e, devs, ids);
  ASSERT_EQ(ports.size(), 4u);
  EXPECT_EQ(ports[0].kind, "serial");
  EXPECT_EQ(ports[0].profiles, std::vector<std::string>{"prusa-mk3s"});
  EXPECT_EQ(ports[0].device, "printer-a");  // by serial number, though the configured path differs
  EXPECT_EQ(ports[1].device, "printer-b");  // by path
  EXPECT_EQ(ports[2].kind, "usb");
  EXPECT_EQ(ports[2].port, "usb:1:7");
  EXPECT_EQ(ports[2].device, "cutter-a");
  EXPECT_EQ(ports[3].device, "");
  EXPECT_TRUE(ports[3].profiles.empty());
  const auto j = to_json(ports[2]);
  EXPECT_EQ(j["usb_id"], "0b4d:1137");
  EXPECT_EQ(j["serial_number"], "SN4");
}

TEST(Detect, PresenceBySerialNumberUsbIdOrPath) {
  const auto ids = profile_usb_ids();
  const auto dir = test::temp_dir();
  Enumeration e;
  e.serial = {serial("/dev/ttyACM2", 0x2c99, 0x0002, "CZPX1")};
  e.usb = {usb(2, 9, 0x0b4d, 0x1137, "CAMEO 4")};
  // Serial number: found on whatever port it is now.
  const DeviceConfig by_sn{"p", "printer", "prusa-mk3s", "/dev/ttyACM0", "CZPX1"};
  Presence p = locate(by_sn, e, ids);
  EXPECT_TRUE(p.present);
  EXPECT_EQ(p.port, "/dev/ttyACM2");
  EXPECT_FALSE(locate({"p", "printer", "prusa-mk3s", "/dev/ttyACM0", "OTHER"}, e, ids).present);
  // USB: a device matching the profile (at the address when given).
  EXPECT_TRUE(locate({"c", "cutter", "silhouette-cameo-4", "usb"}, e, ids).present);
  EXPECT_TRUE(locate({"c", "cutter", "silhouette-cameo-4", "usb:2:9"}, e, ids).present);
  EXPECT_FALSE(locate({"c", "cutter", "silhouette-cameo-4", "usb:2:10"}, e, ids).present);
  const Presence none = locate({"c", "cutter", "silhouette-cameo-3", "usb"}, e, ids);
  EXPECT_FALSE(none.present);
  EXPECT_NE(none.why.find("silhouette-cameo-3"), std::string::npos);
  // A path: present while it exists; a dangling symlink is absent.
  const auto node = dir / "node";
  std::ofstream(node) << "";
  const auto link = dir / "ttyLINK";
  std::filesystem::create_symlink(node, link);
  EXPECT_TRUE(locate({"x", "cutter", "generic-hpgl-serial", link.string()}, {}, ids).present);
  std::filesystem::remove(node);
  const Presence gone = locate({"x", "cutter", "generic-hpgl-serial", link.string()}, {}, ids);
  EXPECT_FALSE(gone.present);
  EXPECT_NE(gone.why.find(link.string()), std::string::npos);
  // Simulators and network cutters are always there.
  EXPECT_TRUE(locate({"s", "cutter", "generic-hpgl-serial", "sim"}, {}, ids).present);
  EXPECT_TRUE(locate({"t", "cutter", "generic-hpgl-serial", "tcp:10.0.0.9:9100"}, {}, ids).present);
  EXPECT_FALSE(needs_enumeration({"x", "cutter", "generic-hpgl-serial", "/dev/ttyUSB0"}));
  EXPECT_TRUE(needs_enumeration(by_sn));
}

TEST(Detect, ConfigTakesSerialNumberAndPollInterval) {
  const auto c = parse_config(R"({"port_poll_ms": 250, "devices": {"p": {"profile": "prusa-mk3s", "port": "/dev/ttyACM0", "serial_number": "CZPX1"}}})", "c.json");
  EXPECT_EQ(c.port_poll_ms, 250);
  ASSERT_EQ(c.devices.size(), 1u);
  EXPECT_EQ(c.devices[0].serial_number, "CZPX1");
  EXPECT_THROW(parse_config(R"({"port_poll_ms": -1, "devices": {}})", "c.json"), UserError);
  EXPECT_THROW(parse_config(R"({"port_poll_ms": 1e400, "devices": {}})", "c.json"), UserError);  // no double holds it
  EXPECT_THROW(parse_config(R"({"devices": {"p": {"profile": "prusa-mk3s", "port": "/dev/ttyACM0", "serial_number": 5}}})", "c.json"), UserError);
}
