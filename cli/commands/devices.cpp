// coverit devices [--json]: serial ports and USB devices, matched to cutter profiles.
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands/commands.hpp"
#include "devices/profile/cutter_profile.hpp"
#include "devices/transport/enumerate.hpp"

namespace coverit::cli {
namespace {

struct DevicesArgs {
  bool json = false;
  std::string profiles;
};

std::string hex4(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof b, "%04x", v & 0xffff);
  return b;
}

std::vector<std::string> matches(const std::vector<devices::CutterProfile>& ps, std::uint16_t vid, std::uint16_t pid, const std::string& product) {
  std::vector<std::string> out;
  for (const auto& p : ps) {
    if (!p.usb || p.usb->vendor_id != vid) continue;
    if (p.usb->product_id ? *p.usb->product_id == pid : (!product.empty() && product.find(p.usb->product_match) != std::string::npos))
      out.push_back(p.id);
  }
  return out;
}

void run_devices(const DevicesArgs& a) {
  const auto dir = a.profiles.empty() ? devices::default_cutter_profile_dir() : std::filesystem::path(a.profiles);
  const auto profiles = devices::load_cutter_profiles(dir);
  std::string serr, uerr;
  const auto ports = devices::list_serial_ports(&serr);
  const auto usb = devices::list_usb_devices(&uerr);
  nlohmann::json j;
  j["serial"] = nlohmann::json::array();
  for (const auto& p : ports) {
    nlohmann::json e{{"port", p.name}, {"description", p.description}};
    if (p.usb_vendor_id) {
      e["usb_id"] = hex4(*p.usb_vendor_id) + ":" + hex4(*p.usb_product_id);
      e["profiles"] = matches(profiles, *p.usb_vendor_id, *p.usb_product_id, p.description);
    }
    j["serial"].push_back(e);
  }
  j["usb"] = nlohmann::json::array();
  for (const auto& d : usb) {
    j["usb"].push_back({{"bus", d.bus}, {"address", d.address}, {"usb_id", hex4(d.vendor_id) + ":" + hex4(d.product_id)},
                        {"manufacturer", d.manufacturer}, {"product", d.product},
                        {"profiles", matches(profiles, d.vendor_id, d.product_id, d.product)}});
  }
  if (!serr.empty()) j["serial_error"] = serr;
  if (!uerr.empty()) j["usb_error"] = uerr;
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << "Serial ports:\n";
  if (ports.empty()) std::cout << "  (none" << (serr.empty() ? "" : ": " + serr) << ")\n";
  for (const auto& e : j["serial"])
    std::cout << "  " << e["port"].get<std::string>() << "  " << e["description"].get<std::string>()
              << (e.contains("profiles") && !e["profiles"].empty() ? "  -> " + e["profiles"].dump() : "") << "\n";
  std::cout << "USB devices:\n";
  if (usb.empty()) std::cout << "  (none" << (uerr.empty() ? "" : ": " + uerr) << ")\n";
  for (const auto& e : j["usb"]) {
    if (e["profiles"].empty()) continue;
    std::cout << "  usb:" << e["bus"].get<int>() << ":" << e["address"].get<int>() << "  " << e["usb_id"].get<std::string>() << "  "
              << e["product"].get<std::string>() << "  -> " << e["profiles"].dump() << "\n";
  }
  std::size_t other = 0;
  for (const auto& e : j["usb"]) other += e["profiles"].empty();
  std::cout << "  (" << other << " other USB devices; --json lists all)\n";
}

}  // namespace

void register_devices(CLI::App& app, GlobalOptions&) {
  auto args = std::make_shared<DevicesArgs>();
  CLI::App* sub = app.add_subcommand("devices", "List serial ports and USB devices and the cutter profiles they match");
  sub->add_flag("--json", args->json, "Print one JSON object");
  sub->add_option("--profiles", args->profiles, "Folder of cutter profiles");
  sub->callback([args] { run_devices(*args); });
}

}  // namespace coverit::cli
