#include "jobs/config.hpp"

#include <cmath>
#include <cstdlib>
#include <set>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "devices/profile/cutter_profile.hpp"
#include "devices/profile/printer_profile.hpp"

namespace coverit::jobs {

namespace {

bool has_profile_id(const std::vector<std::string>& ids, const std::string& id) {
  for (const auto& i : ids)
    if (i == id) return true;
  return false;
}

}  // namespace

DaemonConfig parse_config(const std::string& text, const std::string& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range: a number no double holds (1e400)
    throw UserError(file, 0, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw UserError(file, 0, "the configuration must be a JSON object");
  DaemonConfig c;
  auto field = [&](const char* name) -> const nlohmann::json* { return j.contains(name) ? &j[name] : nullptr; };
  const std::set<std::string> known = {"port", "bind", "data_dir", "dry_run", "sim_speed", "max_body_mb", "prepare_threads",
                                       "port_poll_ms", "cutter_profiles", "printer_profiles", "devices", "sim_faults"};
  for (const auto& [k, v] : j.items())
    if (!known.count(k)) throw UserError(file, 0, "unknown field '" + k + "'");
  if (auto* p = field("port")) {
    if (!p->is_number_integer() || p->get<long>() < 0 || p->get<long>() > 65535) throw UserError(file, 0, "field 'port': an integer 0..65535");
    c.port = p->get<int>();
  }
  if (auto* p = field("bind")) {
    if (!p->is_string()) throw UserError(file, 0, "field 'bind': a string (an IP address)");
    c.bind = p->get<std::string>();
  }
  if (auto* p = field("data_dir")) {
    if (!p->is_string() || p->get<std::string>().empty()) throw UserError(file, 0, "field 'data_dir': a folder name");
    c.data_dir = p->get<std::string>();
  }
  if (auto* p = field("dry_run")) {
    if (!p->is_boolean()) throw UserError(file, 0, "field 'dry_run': true or false");
    c.dry_run = p->get<bool>();
  }
  if (auto* p = field("sim_speed")) {
    if (!p->is_number() || !(p->get<double>() > 0) || !std::isfinite(p->get<double>())) throw UserError(file, 0, "field 'sim_speed': a number > 0");
    c.sim_speed = p->get<double>();
  }
  if (auto* p = field("max_body_mb")) {
    if (!p->is_number() || !(p->get<double>() > 0) || !std::isfinite(p->get<double>())) throw UserError(file, 0, "field 'max_body_mb': a number > 0");
    c.max_body_mb = p->get<double>();
  }
  if (auto* p = field("prepare_threads")) {
    if (!p->is_number_integer() || p->get<long>() < 0 || p->get<long>() > 256) throw UserError(file, 0, "field 'prepare_threads': an integer 0..256");
    c.prepare_threads = p->get<unsigned>();
  }
  if (auto* p = field("port_poll_ms")) {
    if (!p->is_number() || !(p->get<double>() >= 0) || !(p->get<double>() <= 3600000))
      throw UserError(file, 0, "field 'port_poll_ms': a number of ms 0..3600000 (0: no unplug detection)");
    c.port_poll_ms = p->get<double>();
  }
  if (auto* p = field("sim_faults")) c.sim_faults = parse_sim_faults(*p, file);
  if (auto* p = field("cutter_profiles")) {
    if (!p->is_string()) throw UserError(file, 0, "field 'cutter_profiles': a folder name");
    c.cutter_profiles = p->get<std::string>();
  }
  if (auto* p = field("printer_profiles")) {
    if (!p->is_string()) throw UserError(file, 0, "field 'printer_profiles': a folder name");
    c.printer_profiles = p->get<std::string>();
  }
  const nlohmann::json* devs = field("devices");
  if (!devs || !devs->is_object()) throw UserError(file, 0, "field 'devices': an object of device name -> {profile, port} or \"sim:PROFILE\"");
  std::vector<std::string> cutters, printers;
  for (const auto& p : devices::load_cutter_profiles(c.cutter_profiles.empty() ? devices::default_cutter_profile_dir() : c.cutter_profiles))
    cutters.push_back(p.id);
  for (const auto& p : devices::load_printer_profiles(c.printer_profiles.empty() ? devices::default_printer_profile_dir() : c.printer_profiles))
    printers.push_back(p.id);
  for (const auto& [name, v] : devs->items()) {
    const std::string where = "field 'devices." + name + "'";
    if (name.empty() || name.size() > 64 || name.find_first_of("/\\ \t\n") != std::string::npos)
      throw UserError(file, 0, where + ": a device name is 1..64 characters without '/', '\\' or spaces");
    DeviceConfig d;
    d.name = name;
    if (v.is_string()) {
      const std::string s = v.get<std::string>();
      if (s.rfind("sim:", 0) == 0) {
        d.profile = s.substr(4);
        d.port = "sim";
      } else if (const auto at = s.find('@'); at != std::string::npos) {
        d.profile = s.substr(0, at);
        d.port = s.substr(at + 1);
      } else {
        throw UserError(file, 0, where + ": give \"PROFILE@PORT\", \"sim:PROFILE\" or {\"profile\", \"port\"}");
      }
    } else if (v.is_object()) {
      if (!v.contains("profile") || !v["profile"].is_string()) throw UserError(file, 0, where + ".profile: a profile id");
      d.profile = v["profile"].get<std::string>();
      if (v.contains("port")) {
        if (!v["port"].is_string()) throw UserError(file, 0, where + ".port: a port (\"/dev/ttyUSB0\", \"tcp:HOST:PORT\", \"sim\")");
        d.port = v["port"].get<std::string>();
      }
      if (v.contains("serial_number")) {
        if (!v["serial_number"].is_string() || v["serial_number"].get<std::string>().empty())
          throw UserError(file, 0, where + ".serial_number: the USB serial number of the device's port (a non-empty string)");
        d.serial_number = v["serial_number"].get<std::string>();
      }
      for (const auto& [k, x] : v.items()) {
        (void)x;
        if (k != "profile" && k != "port" && k != "serial_number") throw UserError(file, 0, where + ": unknown field '" + k + "'");
      }
    } else {
      throw UserError(file, 0, where + ": an object {profile, port} or a string");
    }
    if (has_profile_id(cutters, d.profile)) d.kind = "cutter";
    else if (has_profile_id(printers, d.profile)) d.kind = "printer";
    else throw UserError(file, 0, where + ": no cutter or printer profile '" + d.profile + "'");
    if (d.kind == "printer" && d.port.empty()) throw UserError(file, 0, where + ".port: a printer needs a port (or \"sim\")");
    c.devices.push_back(std::move(d));
  }
  return c;
}

DaemonConfig load_config(const std::filesystem::path& file) { return parse_config(read_file_bytes(file), file.string()); }

std::filesystem::path default_data_dir() {
  if (const char* x = std::getenv("XDG_DATA_HOME"); x && *x) return std::filesystem::path(x) / "coveritd";
  if (const char* h = std::getenv("HOME"); h && *h) return std::filesystem::path(h) / ".local/share/coveritd";
  return "coveritd-data";
}

}  // namespace coverit::jobs
