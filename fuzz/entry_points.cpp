#include "fuzz/entry_points.hpp"

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/material/material.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/nest/esicup.hpp"
#include "core/project/project.hpp"
#include "devices/plan/layout_input.hpp"
#include "devices/profile/cutter_profile.hpp"
#include "devices/profile/printer_profile.hpp"
#include "devices/protocol/gpgl.hpp"
#include "devices/protocol/grbl.hpp"
#include "devices/protocol/hpgl.hpp"
#include "devices/protocol/marlin.hpp"

namespace coverit::fuzz {

namespace {

void expect(bool ok, const std::string& what) {
  if (!ok) throw Violation(what);
}

// What a mesh reader promises when it accepts a file (core/mesh/mesh_io.hpp): faces,
// finite coordinates, every index a vertex.
void check_mesh(const MeshReadResult& r) {
  expect(!r.mesh.faces.empty(), "a reader accepted a file without faces");
  for (const Vec3& v : r.mesh.vertices)
    expect(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z), "a reader accepted a non-finite coordinate");
  for (const Triangle& t : r.mesh.faces)
    for (VertexIndex i : t) expect(i < r.mesh.vertices.size(), "a reader returned a face index out of range");
}

template <class Reader>
void mesh_target(std::string_view bytes, Reader read) {
  try {
    check_mesh(read(bytes));
  } catch (const UserError&) {
  }
}

void stl(std::string_view b) {
  mesh_target(b, [](std::string_view s) { return read_stl(s, "fuzz.stl"); });
}
void obj(std::string_view b) {
  mesh_target(b, [](std::string_view s) { return read_obj(s, "fuzz.obj"); });
}
void off(std::string_view b) {
  mesh_target(b, [](std::string_view s) { return read_off(s, "fuzz.off"); });
}
void ply(std::string_view b) {
  mesh_target(b, [](std::string_view s) { return read_ply(s, "fuzz.ply"); });
}
void threemf(std::string_view b) {
  mesh_target(b, [](std::string_view s) { return read_3mf(s, "fuzz.3mf"); });
}

// Every value the file gave is what the saved project says (plane normals excepted: they
// are normalised on loading).
void kept(const nlohmann::json& in, const nlohmann::json& out, const std::string& path) {
  if (path == "segment.planes") return;
  if (in.is_object()) {
    expect(out.is_object(), "project: " + path + " is no longer an object when saved");
    for (auto it = in.begin(); it != in.end(); ++it) {
      expect(out.contains(it.key()), "project: " + path + "." + it.key() + " was accepted but is not saved");
      kept(it.value(), out[it.key()], path.empty() ? it.key() : path + "." + it.key());
    }
  } else if (in.is_array()) {
    expect(out.is_array() && out.size() == in.size(), "project: " + path + " changed length when saved");
    for (std::size_t i = 0; i < in.size(); ++i) kept(in[i], out[i], path + "[" + std::to_string(i) + "]");
  } else {
    expect(in == out, "project: " + path + " was " + in.dump() + " in the file, " + out.dump() + " when saved");
  }
}

// The project file is saved and loaded losslessly (core/project/project.hpp): what was
// accepted is written with the values the file gave, and reads back to the same text.
void project(std::string_view b) {
  Project p;
  try {
    p = project_from_json(b, "fuzz.json");
  } catch (const UserError&) {
    return;
  }
  const std::string once = project_to_json(p);
  Project again;
  try {
    again = project_from_json(once, "fuzz-saved.json");
  } catch (const UserError& e) {
    throw Violation(std::string("a saved project does not load again: ") + e.what());
  }
  expect(project_to_json(again) == once, "a project changed in a save/load round trip");
  kept(nlohmann::json::parse(b.begin(), b.end()), nlohmann::json::parse(once), "");
}

void cutter_profile(std::string_view b) {
  try {
    (void)devices::parse_cutter_profile(b, "fuzz.xml");
  } catch (const UserError&) {
  }
}
void printer_profile(std::string_view b) {
  try {
    (void)devices::parse_printer_profile(b, "fuzz.xml");
  } catch (const UserError&) {
  }
}
void material(std::string_view b) {
  try {
    (void)parse_material_xml(b, "fuzz.xml");
  } catch (const UserError&) {
  }
}

void esicup(std::string_view b) {
  try {
    const nest::Problem p = nest::read_esicup(b, "fuzz.json");
    for (const auto& item : p.items)
      for (const auto& pt : item.shape) expect(std::isfinite(pt.x) && std::isfinite(pt.y), "esicup: a non-finite point was accepted");
  } catch (const UserError&) {
  }
}

void layout_json(std::string_view b) {
  try {
    for (const auto& sheet : devices::parse_layout(std::string(b), "fuzz.json")) {
      expect(sheet.outlines.size() == sheet.part_ids.size() && sheet.markings.size() == sheet.outlines.size() &&
                 sheet.labels.size() == sheet.outlines.size(),
             "layout: the per-part lists differ in length");
      for (const auto& o : sheet.outlines)
        for (const auto& pt : o) expect(std::isfinite(pt.x) && std::isfinite(pt.y), "layout: a non-finite point was accepted");
    }
  } catch (const UserError&) {
  }
}

// Device output arrives in pieces of any size: the first byte of the input picks the piece
// size, so that the decoders' line buffers are exercised across feeds.
template <class Decoder, class OnEvent>
void feed_in_pieces(std::string_view b, Decoder& d, OnEvent on_event) {
  if (b.empty()) return;
  const std::size_t piece = 1 + static_cast<unsigned char>(b[0]) % 64;
  b.remove_prefix(1);
  while (!b.empty()) {
    const std::size_t n = std::min(piece, b.size());
    for (const auto& e : d.feed(b.substr(0, n))) on_event(e);
    b.remove_prefix(n);
  }
}

// The device-side parser (used by the simulators) on the same bytes: every Ok or Error
// consumes at least one byte and no more than it was given.
template <class Parse, class Status>
void parse_commands(std::string_view b, Parse parse, Status incomplete) {
  for (int guard = 0; !b.empty(); ++guard) {
    const auto p = parse(b);
    if (p.status == incomplete) return;
    expect(p.consumed > 0 && p.consumed <= b.size(), "a command parser consumed nothing or more than its input");
    b.remove_prefix(p.consumed);
    expect(guard < 1 << 20, "a command parser does not advance");
  }
}

void hpgl_reply(std::string_view b) {
  devices::hpgl::ReplyDecoder d;
  feed_in_pieces(b, d, [](const devices::hpgl::Event& e) {
    // The decoder cuts an unterminated line once it is over 256 bytes (hpgl.hpp).
    expect(e.text.size() <= 257, "hpgl: a reply longer than the 256-byte line limit allows");
    if (e.kind != devices::hpgl::Event::Kind::Reply) return;
    if (const auto n = devices::hpgl::parse_number(e.text)) (void)devices::hpgl::error_text(*n);
    (void)devices::hpgl::parse_position(e.text);
  });
  parse_commands(b, devices::hpgl::parse_command, devices::hpgl::Parsed::Status::Incomplete);
}

void gpgl_reply(std::string_view b) {
  devices::gpgl::ReplyDecoder d;
  feed_in_pieces(b, d, [](const devices::gpgl::Event& e) {
    expect(e.text.size() <= 257, "gpgl: a reply longer than the 256-byte line limit allows");
    (void)devices::gpgl::to_string(e.status);
  });
  parse_commands(b, devices::gpgl::parse_command, devices::gpgl::Parsed::Status::Incomplete);
}

void grbl_reply(std::string_view b) {
  devices::grbl::ReplyDecoder d;
  feed_in_pieces(b, d, [](const devices::grbl::Event& e) {
    if (e.kind == devices::grbl::Event::Kind::Error) (void)devices::grbl::error_text(e.code);
    if (e.kind == devices::grbl::Event::Kind::Alarm) (void)devices::grbl::alarm_text(e.code);
  });
  // The device side reads the same bytes as G-code lines.
  std::string_view rest = b;
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    (void)devices::grbl::parse_line(rest.substr(0, nl));
    if (nl == std::string_view::npos) break;
    rest.remove_prefix(nl + 1);
  }
}

void marlin_reply(std::string_view b) {
  devices::marlin::ReplyDecoder d;
  feed_in_pieces(b, d, [](const devices::marlin::Reply& r) {
    if (r.kind == devices::marlin::ReplyKind::Firmware) (void)devices::marlin::firmware_field(r.text, "FIRMWARE_NAME");
  });
  std::string_view rest = b;
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    const std::string_view line = rest.substr(0, nl);
    (void)devices::marlin::strip_comment(line);
    (void)devices::marlin::firmware_field(line, "FIRMWARE_NAME");
    if (nl == std::string_view::npos) break;
    rest.remove_prefix(nl + 1);
  }
}

}  // namespace

const std::vector<Target>& targets() {
  static const std::vector<Target> all = {
      {"stl_ascii", stl},   {"stl_binary", stl},           {"obj", obj},
      {"off", off},         {"ply", ply},                  {"threemf", threemf},
      {"project", project}, {"cutter_profile", cutter_profile}, {"printer_profile", printer_profile},
      {"material", material}, {"esicup", esicup},          {"layout_json", layout_json},
      {"hpgl_reply", hpgl_reply}, {"gpgl_reply", gpgl_reply}, {"grbl_reply", grbl_reply},
      {"marlin_reply", marlin_reply},
  };
  return all;
}

const Target* find_target(std::string_view name) {
  for (const Target& t : targets())
    if (name == t.name) return &t;
  return nullptr;
}

}  // namespace coverit::fuzz
