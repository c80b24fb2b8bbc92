// coverit devices [--json]: serial ports and USB devices, matched to the cutter and printer profiles;
// coverit devices --daemon [--json]: the devices coveritd runs and their status.
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands/commands.hpp"
#include "devices/profile/cutter_profile.hpp"
#include "devices/transport/enumerate.hpp"
#include "jobs/detect.hpp"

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

void run_devices(const DevicesArgs& a) {
  // The USB ids of the cutter profiles (--profiles or the shipped ones) and the shipped printers.
  const auto ids = jobs::profile_usb_ids(a.profiles.empty() ? devices::default_cutter_profile_dir() : std::filesystem::path(a.profiles));
  auto matches = [&](std::uint16_t vid, std::uint16_t pid, const std::string& product) { return jobs::match_profiles(ids, vid, pid, product); };
  std::string serr, uerr;
  const auto ports = devices::list_serial_ports(&serr);
  const auto usb = devices::list_usb_devices(&uerr);
  nlohmann::json j;
  j["serial"] = nlohmann::json::array();
  for (const auto& p : ports) {
    nlohmann::json e{{"port", p.name}, {"description", p.description}, {"serial_number", p.serial_number}};
    if (p.usb_vendor_id) {
      e["usb_id"] = hex4(*p.usb_vendor_id) + ":" + hex4(*p.usb_product_id);
      e["profiles"] = matches(*p.usb_vendor_id, *p.usb_product_id, p.product.empty() ? p.description : p.product);
    }
    j["serial"].push_back(e);
  }
  j["usb"] = nlohmann::json::array();
  for (const auto& d : usb) {
    j["usb"].push_back({{"bus", d.bus}, {"address", d.address}, {"usb_id", hex4(d.vendor_id) + ":" + hex4(d.product_id)},
                        {"manufacturer", d.manufacturer}, {"product", d.product}, {"serial_number", d.serial_number},
                        {"profiles", matches(d.vendor_id, d.product_id, d.product)}});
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
  CLI::App* sub = app.add_subcommand("devices", "List serial ports and USB devices and the cutter and printer profiles they match (--daemon: coveritd's devices)");
  sub->add_flag("--json", args->json, "Print one JSON object");
  sub->add_option("--profiles", args->profiles, "Folder of cutter profiles");
  auto daemon = std::make_shared<bool>(false);
  sub->add_flag("--daemon", *daemon, "List coveritd's configured devices: status (idle, busy, paused, unplugged), port, profile, job, queued");
  auto run_daemon = add_daemon_devices_options(*sub);
  sub->callback([args, daemon, run_daemon] {
    if (*daemon) run_daemon(args->json);
    else run_devices(*args);
  });
}

}  // namespace coverit::cli
