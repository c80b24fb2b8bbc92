#include "devices/profile/printer_profile.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/common/error.hpp"
#include "devices/profile/xml_reader.hpp"

namespace coverit::devices {
namespace {

using detail::Reader;
using tinyxml2::XMLElement;

// G-code text of <start-gcode>/<end-gcode>: lines trimmed of the XML indentation.
std::string read_gcode_block(const Reader& r) {
  r.allow({});
  const std::string t = r.text();
  std::string out;
  std::istringstream in(t);
  for (std::string line; std::getline(in, line);) {
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    const auto e = line.find_last_not_of(" \t\r");
    out += line.substr(b, e - b + 1);
    out += '\n';
  }
  if (out.empty()) r.fail("is empty");
  return out;
}

PrinterMaterial read_material(const Reader& m, const PrinterProfile& p) {
  m.allow({"name", "layer-height-mm", "first-layer-height-mm", "perimeters", "top-layers", "bottom-layers", "infill-percent",
           "infill-pattern", "nozzle-c", "first-layer-nozzle-c", "bed-c", "first-layer-bed-c", "fan-percent", "print-speed-mm-s"});
  PrinterMaterial x;
  x.name = m.str("name");
  const double nozzle = p.extruder.nozzle_mm;
  // A layer thicker than 80 % of the nozzle does not bond; thinner than 2.5 % is not printable.
  x.layer_height_mm = m.num("layer-height-mm", 0.025, 0.8 * nozzle);
  x.first_layer_height_mm = m.opt_num("first-layer-height-mm", 0.025, 0.8 * nozzle).value_or(x.layer_height_mm);
  x.perimeters = m.integer("perimeters", 1, 20);
  x.top_layers = m.opt_integer("top-layers", 0, 100).value_or(5);
  x.bottom_layers = m.opt_integer("bottom-layers", 0, 100).value_or(4);
  x.infill_percent = m.num("infill-percent", 0, 100);
  x.infill_pattern = m.choice<std::string>("infill-pattern",
                                           {{"rectilinear", "rectilinear"}, {"grid", "grid"}, {"gyroid", "gyroid"},
                                            {"honeycomb", "honeycomb"}, {"cubic", "cubic"}, {"line", "line"}},
                                           std::string("gyroid"));
  x.nozzle_c = m.num("nozzle-c", 150, p.extruder.max_temp_c);
  x.first_layer_nozzle_c = m.opt_num("first-layer-nozzle-c", 150, p.extruder.max_temp_c).value_or(x.nozzle_c);
  const double bed_max = p.bed.max_temp_c > 0 ? p.bed.max_temp_c : 150;  // no heated bed: checked below
  x.bed_c = m.num("bed-c", 0, bed_max);
  x.first_layer_bed_c = m.opt_num("first-layer-bed-c", 0, bed_max).value_or(x.bed_c);
  x.fan_percent = m.opt_num("fan-percent", 0, 100).value_or(100);
  x.print_speed_mm_s = m.opt_num("print-speed-mm-s", 1, p.max_feed_mm_s).value_or(std::min(60.0, p.max_feed_mm_s));
  return x;
}

}  // namespace

const PrinterMaterial* PrinterProfile::find_material(std::string_view name) const {
  for (const PrinterMaterial& m : materials)
    if (m.name == name) return &m;
  return nullptr;
}

PrinterProfile parse_printer_profile(std::string_view xml, const std::string& file) {
  tinyxml2::XMLDocument doc;
  const XMLElement* root = detail::parse_root(doc, xml, file, "printer");
  Reader r(file, root);
  r.allow({"schema", "vendor", "model"});
  (void)r.integer("schema", 1, 1);
  PrinterProfile p;
  p.file = file;
  p.id = std::filesystem::path(file).stem().string();
  p.vendor = r.str("vendor");
  p.model = r.str("model");
  r.allow_children({"bed", "extruder", "serial", "usb", "firmware", "motion", "start-gcode", "end-gcode", "materials"}, {"usb"});
  auto need = [&](const char* name) {
    const XMLElement* e = root->FirstChildElement(name);
    if (!e) r.fail(std::string("missing element <") + name + ">");
    return Reader(file, e);
  };
  {
    Reader b = need("bed");
    b.allow({"shape", "width-mm", "depth-mm", "height-mm", "max-temp-c"});
    p.bed.shape = b.choice<BedShape>("shape", {{"rectangular", BedShape::Rectangular}, {"circular", BedShape::Circular}});
    p.bed.width_mm = b.num("width-mm", 20, 2000);
    p.bed.depth_mm = b.num("depth-mm", 20, 2000);
    p.bed.height_mm = b.num("height-mm", 10, 2000);
    if (p.bed.shape == BedShape::Circular && p.bed.width_mm != p.bed.depth_mm)
      b.fail("a circular bed has width-mm equal to depth-mm (its diameter)", b.line_of("depth-mm"));
    p.bed.max_temp_c = b.opt_num("max-temp-c", 0, 150).value_or(0);
  }
  {
    Reader e = need("extruder");
    e.allow({"nozzle-mm", "filament-mm", "max-temp-c"});
    p.extruder.nozzle_mm = e.num("nozzle-mm", 0.1, 2);
    p.extruder.filament_mm = e.num("filament-mm", 1, 3.5);
    if (p.extruder.filament_mm != 1.75 && p.extruder.filament_mm != 2.85 && p.extruder.filament_mm != 3)
      e.fail("attribute 'filament-mm': filament is 1.75, 2.85 or 3 mm", e.line_of("filament-mm"));
    p.extruder.max_temp_c = e.num("max-temp-c", 150, 500);
  }
  {
    Reader s = need("serial");
    s.allow({"baud", "dtr-reset", "boot-s"});
    p.serial.baud = s.integer("baud", 9600, 1000000);
    if (!detail::is_standard_baud(p.serial.baud))
      s.fail("attribute 'baud': " + std::to_string(p.serial.baud) + " is not a standard rate", s.line_of("baud"));
    p.serial.dtr_reset = s.opt_bool("dtr-reset").value_or(true);
    p.serial.boot_s = s.opt_num("boot-s", 0, 30).value_or(2);
  }
  for (const XMLElement* u = root->FirstChildElement("usb"); u; u = u->NextSiblingElement("usb")) {
    Reader ur(file, u);
    ur.allow({"vendor-id", "product-id"});
    const auto vid = ur.opt_hex("vendor-id", 1, 0xffff);
    if (!vid) ur.fail("missing attribute 'vendor-id'");
    const auto pid = ur.opt_hex("product-id", 0, 0xffff);
    if (!pid) ur.fail("missing attribute 'product-id'");
    p.usb.push_back({static_cast<std::uint16_t>(*vid), static_cast<std::uint16_t>(*pid)});
  }
  {
    Reader f = need("firmware");
    f.allow({"flavour", "command-buffer", "rx-buffer-bytes", "planner-blocks", "advanced-ok", "emergency-parser", "ok-after-resend",
             "keepalive-s"});
    f.allow_children({"capability"}, {"capability"});
    p.firmware.flavour = f.choice<std::string>("flavour", {{"marlin", "marlin"}, {"marlin2", "marlin2"}});
    p.firmware.command_buffer = f.integer("command-buffer", 1, 64);
    p.firmware.rx_buffer_bytes = f.integer("rx-buffer-bytes", 64, 8192);
    // MAX_CMD_SIZE is 96: a buffer smaller than one line cannot work.
    p.firmware.planner_blocks = f.integer("planner-blocks", 1, 128);
    p.firmware.advanced_ok = f.opt_bool("advanced-ok").value_or(false);
    p.firmware.emergency_parser = f.opt_bool("emergency-parser").value_or(false);
    p.firmware.ok_after_resend = f.opt_bool("ok-after-resend").value_or(true);
    p.firmware.keepalive_s = f.opt_num("keepalive-s", 0.5, 60).value_or(2);
    for (const XMLElement* c = f.element()->FirstChildElement(); c; c = c->NextSiblingElement()) {
      Reader cr(file, c);
      cr.allow({"name"});
      std::string n = cr.str("name");
      if (!std::all_of(n.begin(), n.end(), [](char ch) { return (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_'; }))
        cr.fail("attribute 'name': '" + n + "' is not an M115 capability name (A-Z, 0-9, _)", cr.line_of("name"));
      if (std::find(p.firmware.capabilities.begin(), p.firmware.capabilities.end(), n) != p.firmware.capabilities.end())
        cr.fail("capability '" + n + "' given twice", cr.line_of("name"));
      p.firmware.capabilities.push_back(n);
    }
  }
  {
    Reader m = need("motion");
    m.allow({"max-feed-mm-s"});
    p.max_feed_mm_s = m.num("max-feed-mm-s", 1, 2000);
  }
  p.start_gcode = read_gcode_block(need("start-gcode"));
  p.end_gcode = read_gcode_block(need("end-gcode"));
  {
    Reader ms = need("materials");
    ms.allow({});
    ms.allow_children({"material"}, {"material"});
    for (const XMLElement* c = ms.element()->FirstChildElement(); c; c = c->NextSiblingElement()) {
      Reader mr(file, c);
      PrinterMaterial x = read_material(mr, p);
      if (p.find_material(x.name)) mr.fail("material '" + x.name + "' given twice", mr.line_of("name"));
      if (x.bed_c > 0 && p.bed.max_temp_c == 0) mr.fail("bed-c needs a heated bed (bed max-temp-c)", mr.line_of("bed-c"));
      p.materials.push_back(x);
    }
    if (p.materials.empty()) ms.fail("needs at least one <material>");
  }
  return p;
}

PrinterProfile load_printer_profile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UserError(file.string(), 0, "cannot open profile");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_printer_profile(ss.str(), file.string());
}

std::vector<PrinterProfile> load_printer_profiles(const std::filesystem::path& dir) {
  std::vector<PrinterProfile> out;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw UserError(dir.string(), 0, "profile folder not found");
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".xml") out.push_back(load_printer_profile(e.path()));
  std::sort(out.begin(), out.end(), [](const PrinterProfile& a, const PrinterProfile& b) { return a.id < b.id; });
  return out;
}

std::filesystem::path default_printer_profile_dir() {
  if (const char* env = std::getenv("COVERIT_PROFILES"); env && *env) return std::filesystem::path(env) / "printers";
  // The source tree's; an installed program whose source tree is gone: the installed ones.
  const auto src = std::filesystem::path(COVERIT_SOURCE_DIR) / "firmware_profiles" / "printers";
  std::error_code ec;
  if (std::filesystem::is_directory(src, ec)) return src;
  return std::filesystem::path(COVERIT_INSTALLED_PROFILES) / "printers";
}

PrinterProfile find_printer_profile(const std::filesystem::path& dir, std::string_view id) {
  const auto file = dir / (std::string(id) + ".xml");
  std::error_code ec;
  if (std::filesystem::is_regular_file(file, ec)) return load_printer_profile(file);
  std::string known;
  if (std::filesystem::is_directory(dir, ec))
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".xml") known += (known.empty() ? "" : ", ") + e.path().stem().string();
  throw UserError("unknown printer profile '" + std::string(id) + "' (known: " + known + ")");
}

}  // namespace coverit::devices
