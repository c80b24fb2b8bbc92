#include "devices/profile/cutter_profile.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

#include "core/common/error.hpp"
#include "devices/profile/xml_reader.hpp"

namespace coverit::devices {
namespace {

using detail::Reader;
using detail::is_standard_baud;
using tinyxml2::XMLElement;

Range read_range(const Reader& r, std::initializer_list<std::pair<const char*, std::string>> units) {
  r.allow({"min", "max", "default", "unit"});
  Range g;
  g.min = r.num("min", 0, 1e6);
  g.max = r.num("max", 0, 1e6);
  if (g.max < g.min) r.fail("max is below min", r.line_of("max"));
  g.default_value = r.num("default", g.min, g.max);
  g.unit = r.choice<std::string>("unit", units);
  return g;
}

constexpr std::initializer_list<std::pair<const char*, FlowControl>> kFlowNames = {
    {"none", FlowControl::None},      {"xonxoff", FlowControl::XonXoff}, {"rtscts", FlowControl::RtsCts},
    {"escb", FlowControl::EscB},      {"enq", FlowControl::Enq},         {"grbl-count", FlowControl::GrblCount}};

void read_transports(const Reader& r, CutterProfile& p, const std::string& file) {
  r.allow({});
  r.allow_children({"usb", "serial", "tcp"});
  for (const XMLElement* c = r.element()->FirstChildElement(); c; c = c->NextSiblingElement()) {
    Reader t(file, c);
    const std::string n = c->Name();
    if (n == "usb") {
      t.allow({"vendor-id", "product-id", "product-match", "interface", "endpoint-out", "endpoint-in", "printer-class"});
      UsbEndpoint u;
      auto vid = t.opt_hex("vendor-id", 1, 0xffff);
      if (!vid) t.fail("missing attribute 'vendor-id'");
      u.vendor_id = static_cast<std::uint16_t>(*vid);
      if (auto pid = t.opt_hex("product-id", 0, 0xffff)) u.product_id = static_cast<std::uint16_t>(*pid);
      u.product_match = t.opt_str("product-match").value_or("");
      if (!u.product_id && u.product_match.empty()) t.fail("needs 'product-id' or 'product-match'");
      u.interface_number = t.opt_integer("interface", 0, 31).value_or(0);
      u.endpoint_out = static_cast<std::uint8_t>(t.opt_hex("endpoint-out", 0x01, 0x0f).value_or(0x01));
      u.endpoint_in = static_cast<std::uint8_t>(t.opt_hex("endpoint-in", 0x81, 0x8f).value_or(0x82));
      u.printer_class = t.opt_bool("printer-class").value_or(false);
      p.usb = u;
    } else if (n == "serial") {
      t.allow({"baud", "data-bits", "parity", "stop-bits", "flow"});
      SerialSettings s;
      s.baud = t.integer("baud", 300, 4000000);
      if (!is_standard_baud(s.baud)) t.fail("attribute 'baud': " + std::to_string(s.baud) + " is not a standard rate", t.line_of("baud"));
      s.data_bits = t.opt_integer("data-bits", 7, 8).value_or(8);
      s.parity = t.choice<Parity>("parity", {{"none", Parity::None}, {"even", Parity::Even}, {"odd", Parity::Odd}}, Parity::None);
      s.stop_bits = t.opt_integer("stop-bits", 1, 2).value_or(1);
      s.flow = t.choice<FlowControl>("flow", {{"none", FlowControl::None}, {"xonxoff", FlowControl::XonXoff}, {"rtscts", FlowControl::RtsCts}});
      p.serial = s;
    } else {
      t.allow({"host", "port"});
      TcpSettings s;
      s.host = t.opt_str("host").value_or("");
      s.port = t.integer("port", 1, 65535);
      p.tcp = s;
    }
  }
  if (!p.usb && !p.serial && !p.tcp) r.fail("needs at least one of <usb>, <serial>, <tcp>");
}

std::string read_sequence(const Reader& r) {
  r.allow({});
  const std::string t = r.text();
  auto bytes = unescape_bytes(t);
  if (!bytes) r.fail("bad escape in '" + t + "' (use \\xNN, \\e, \\r, \\n, \\\\)");
  return *bytes;
}

}  // namespace

const Tool* CutterProfile::find_tool(std::string_view name) const {
  for (const Tool& t : tools)
    if (t.name == name) return &t;
  return nullptr;
}

std::string to_string(FlowControl f) {
  for (const auto& [n, v] : kFlowNames)
    if (v == f) return n;
  return "none";
}

std::optional<FlowControl> parse_flow_control(std::string_view s) {
  for (const auto& [n, v] : kFlowNames)
    if (s == n) return v;
  return std::nullopt;
}

std::optional<std::string> unescape_bytes(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c != '\\') {
      out += c;
      continue;
    }
    if (++i >= s.size()) return std::nullopt;
    switch (s[i]) {
      case 'e': out += '\x1b'; break;
      case 'r': out += '\r'; break;
      case 'n': out += '\n'; break;
      case '\\': out += '\\'; break;
      case 'x': {
        if (i + 2 >= s.size()) return std::nullopt;
        unsigned v = 0;
        auto [p, ec] = std::from_chars(s.data() + i + 1, s.data() + i + 3, v, 16);
        if (ec != std::errc() || p != s.data() + i + 3) return std::nullopt;
        out += static_cast<char>(v);
        i += 2;
        break;
      }
      default: return std::nullopt;
    }
  }
  return out;
}

CutterProfile parse_cutter_profile(std::string_view xml, const std::string& file) {
  tinyxml2::XMLDocument doc;
  const XMLElement* root = detail::parse_root(doc, xml, file, "cutter");
  Reader r(file, root);
  r.allow({"schema", "vendor", "model", "protocol"});
  const int schema = r.integer("schema", 1, 1);
  (void)schema;
  CutterProfile p;
  p.file = file;
  p.id = std::filesystem::path(file).stem().string();
  p.vendor = r.str("vendor");
  p.model = r.str("model");
  p.protocol = r.choice<std::string>("protocol", {{"hpgl", "hpgl"}, {"gpgl", "gpgl"}, {"grbl", "grbl"}});
  r.allow_children({"transports", "units", "area", "speed", "force", "tools", "buffer", "init", "end", "quirks", "grbl"});

  auto need = [&](const char* name) {
    const XMLElement* e = root->FirstChildElement(name);
    if (!e) r.fail(std::string("missing element <") + name + ">");
    return Reader(file, e);
  };
  read_transports(need("transports"), p, file);
  {
    Reader u = need("units");
    u.allow({"per-mm"});
    p.units_per_mm = u.num("per-mm", 1, 1000);
  }
  {
    Reader a = need("area");
    a.allow({"width-mm", "length-mm"});
    p.width_mm = a.num("width-mm", 10, 5000);
    p.length_mm = a.num("length-mm", 10, 100000);
  }
  p.speed = read_range(need("speed"), {{"cm/s", "cm/s"}, {"mm/s", "mm/s"}, {"mm/min", "mm/min"}, {"level", "level"}});
  p.force = read_range(need("force"), {{"g", "g"}, {"level", "level"}});
  {
    Reader t = need("tools");
    t.allow({});
    t.allow_children({"tool"}, {"tool"});
    for (const XMLElement* c = t.element()->FirstChildElement(); c; c = c->NextSiblingElement()) {
      Reader tr(file, c);
      tr.allow({"name", "kind", "slot", "blade-offset-mm"});
      Tool tool;
      tool.name = tr.str("name");
      tool.cuts = tr.choice<bool>("kind", {{"knife", true}, {"pen", false}});
      tool.slot = tr.opt_integer("slot", 0, 8).value_or(1);
      tool.blade_offset_mm = tr.opt_num("blade-offset-mm", 0, 2).value_or(0);
      if (!tool.cuts && tool.blade_offset_mm != 0) tr.fail("a pen has no blade offset", tr.line_of("blade-offset-mm"));
      if (p.find_tool(tool.name)) tr.fail("tool '" + tool.name + "' given twice", tr.line_of("name"));
      p.tools.push_back(tool);
    }
    if (p.tools.empty()) t.fail("needs at least one <tool>");
  }
  {
    Reader b = need("buffer");
    b.allow({"bytes", "fill", "xoff-at", "xon-at", "planner-blocks"});
    p.buffer.bytes = static_cast<std::size_t>(b.integer("bytes", 64, 16 * 1024 * 1024));
    p.buffer.fill = b.choice<FlowControl>("fill", kFlowNames);
    const long cap = static_cast<long>(p.buffer.bytes);
    if (p.buffer.fill == FlowControl::XonXoff) {
      p.buffer.xoff_at = static_cast<std::size_t>(b.opt_integer("xoff-at", 1, cap).value_or(cap / 2));
      p.buffer.xon_at = static_cast<std::size_t>(b.opt_integer("xon-at", 0, cap).value_or(cap / 4));
      if (p.buffer.xon_at >= p.buffer.xoff_at) b.fail("xon-at must be below xoff-at", b.line_of("xon-at"));
    } else if (b.attr("xoff-at") || b.attr("xon-at")) {
      b.fail("xoff-at/xon-at only apply to fill=\"xonxoff\"", b.line_of(b.attr("xoff-at") ? "xoff-at" : "xon-at"));
    }
    p.buffer.planner_blocks = b.opt_integer("planner-blocks", 1, 64).value_or(p.protocol == "grbl" ? 15 : 1);
    if (p.buffer.fill == FlowControl::GrblCount && p.protocol != "grbl") b.fail("fill=\"grbl-count\" needs protocol=\"grbl\"", b.line_of("fill"));
    if (p.buffer.fill == FlowControl::EscB && p.protocol != "hpgl") b.fail("fill=\"escb\" needs protocol=\"hpgl\"", b.line_of("fill"));
    if (p.buffer.fill == FlowControl::Enq && p.protocol != "gpgl") b.fail("fill=\"enq\" needs protocol=\"gpgl\"", b.line_of("fill"));
    if (p.buffer.fill == FlowControl::XonXoff && !p.serial) b.fail("fill=\"xonxoff\" needs a <serial> transport", b.line_of("fill"));
  }
  if (const XMLElement* e = root->FirstChildElement("init")) p.init = read_sequence(Reader(file, e));
  if (const XMLElement* e = root->FirstChildElement("end")) p.end = read_sequence(Reader(file, e));
  if (const XMLElement* e = root->FirstChildElement("quirks")) {
    Reader q(file, e);
    q.allow({"swap-axes", "yx-order", "holds-last-command", "invert-y"});
    p.quirks.swap_axes = q.opt_bool("swap-axes").value_or(false);
    p.quirks.yx_order = q.opt_bool("yx-order").value_or(false);
    p.quirks.holds_last_command = q.opt_bool("holds-last-command").value_or(false);
    p.quirks.invert_y = q.opt_bool("invert-y").value_or(false);
  }
  if (const XMLElement* e = root->FirstChildElement("grbl")) {
    Reader g(file, e);
    if (p.protocol != "grbl") g.fail("only for protocol=\"grbl\"");
    g.allow({"tool-control", "z-up-mm", "z-down-mm", "dwell-ms"});
    p.grbl.z_axis = g.choice<bool>("tool-control", {{"z", true}, {"spindle", false}});
    p.grbl.z_up_mm = g.opt_num("z-up-mm", -100, 100).value_or(3);
    p.grbl.z_down_mm = g.opt_num("z-down-mm", -100, 100).value_or(-0.5);
    if (p.grbl.z_down_mm >= p.grbl.z_up_mm) g.fail("z-down-mm must be below z-up-mm", g.line_of("z-down-mm"));
    p.grbl.dwell_ms = g.opt_integer("dwell-ms", 0, 10000).value_or(0);
  }
  return p;
}

CutterProfile load_cutter_profile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UserError(file.string(), 0, "cannot open profile");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_cutter_profile(ss.str(), file.string());
}

std::vector<CutterProfile> load_cutter_profiles(const std::filesystem::path& dir) {
  std::vector<CutterProfile> out;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw UserError(dir.string(), 0, "profile folder not found");
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".xml") out.push_back(load_cutter_profile(e.path()));
  std::sort(out.begin(), out.end(), [](const CutterProfile& a, const CutterProfile& b) { return a.id < b.id; });
  return out;
}

std::filesystem::path default_cutter_profile_dir() {
  if (const char* env = std::getenv("COVERIT_PROFILES"); env && *env) return std::filesystem::path(env) / "cutters";
  // The source tree's; an installed program whose source tree is gone: the installed ones.
  const auto src = std::filesystem::path(COVERIT_SOURCE_DIR) / "firmware_profiles" / "cutters";
  std::error_code ec;
  if (std::filesystem::is_directory(src, ec)) return src;
  return std::filesystem::path(COVERIT_INSTALLED_PROFILES) / "cutters";
}

CutterProfile find_cutter_profile(const std::filesystem::path& dir, std::string_view id) {
  const auto file = dir / (std::string(id) + ".xml");
  std::error_code ec;
  if (std::filesystem::is_regular_file(file, ec)) return load_cutter_profile(file);
  std::string known;
  if (std::filesystem::is_directory(dir, ec))
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".xml") known += (known.empty() ? "" : ", ") + e.path().stem().string();
  throw UserError("unknown device profile '" + std::string(id) + "' (known: " + known + ")");
}

PointMm to_device_axes(const CutterProfile& p, PointMm q) {
  if (p.quirks.invert_y) q.y = p.length_mm - q.y;
  if (p.quirks.swap_axes) std::swap(q.x, q.y);
  return q;
}

PointMm from_device_axes(const CutterProfile& p, PointMm q) {
  if (p.quirks.swap_axes) std::swap(q.x, q.y);
  if (p.quirks.invert_y) q.y = p.length_mm - q.y;
  return q;
}

}  // namespace coverit::devices
