// Writes the seed corpora of the fuzz targets with Cover-it's own writers and encoders:
//   make_seeds OUT_DIR SOURCE_DIR
// OUT_DIR/<target>/NAME for every target of fuzz/entry_points.hpp and api. Meshes come
// from the mesh writers, projects from project_to_json, device traffic from the codecs'
// encoders plus the replies the firmware sends (the codecs' own constants); profiles and
// materials are the shipped XML files; fuzz/seeds/<target>/ adds small hand-made seeds.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/mesh/mesh_io.hpp"
#include "core/project/project.hpp"
#include "devices/protocol/gpgl.hpp"
#include "devices/protocol/grbl.hpp"
#include "devices/protocol/hpgl.hpp"
#include "devices/protocol/marlin.hpp"
#include "fuzz/api_harness.hpp"

namespace fs = std::filesystem;
using namespace coverit;

namespace {

fs::path out_root;

void put(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path dir = out_root / target;
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

void copy_dir(const fs::path& from, const std::string& target, const std::string& ext) {
  std::error_code ec;
  if (!fs::is_directory(from, ec)) return;
  for (const auto& e : fs::directory_iterator(from))
    if (e.is_regular_file() && (ext.empty() || e.path().extension() == ext)) {
      fs::create_directories(out_root / target);
      fs::copy_file(e.path(), out_root / target / e.path().filename(), fs::copy_options::overwrite_existing);
    }
}

Mesh tetrahedron() {
  Mesh m;
  m.vertices = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 10}};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  return m;
}

Mesh cube() {
  Mesh m;
  for (int i = 0; i < 8; ++i) m.vertices.push_back({double(i & 1) * 20.5, double((i >> 1) & 1) * 20.5, double((i >> 2) & 1) * -3.25});
  m.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
             {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

// Replies start with one byte that sets the piece size the decoder is fed in.
std::string replies(char piece, const std::string& s) { return std::string(1, piece) + s; }

std::string http(const std::string& method, const std::string& path, const std::string& body = "") {
  std::string r = method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " + std::string(fuzz::kApiToken) + "\r\n";
  if (!body.empty() || method == "POST") r += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  return r + "\r\n" + body;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_seeds OUT_DIR SOURCE_DIR\n");
    return 2;
  }
  out_root = argv[1];
  const fs::path src = argv[2];

  int n = 0;
  for (const Mesh& m : {tetrahedron(), cube()}) {
    const std::string k = std::to_string(n++);
    put("stl_ascii", k + ".stl", write_stl_ascii(m));
    put("stl_binary", k + ".stl", write_stl_binary(m));
    put("obj", k + ".obj", write_obj(m));
    put("off", k + ".off", write_off(m));
    put("ply", k + "-ascii.ply", write_ply_ascii(m));
    put("ply", k + "-binary.ply", write_ply_binary(m));
    put("threemf", k + ".3mf", write_3mf(m));
  }

  Project p;
  put("project", "default.json", project_to_json(p));
  p.mesh_file = "models/cat.stl";
  p.size_mm = 120;
  p.unit = "cm";
  p.up = "-y";
  p.material = "leather";
  p.material_overrides.dev_tolerance = 0.02;
  p.material_overrides.grain = Grain::Lengthwise;
  p.material_overrides.one_sided = true;
  p.constraints.seeds = {{{1, 2, 3}}, {{-4.5, 0, 1e-3}}};
  p.constraints.seams = {{{{0, 0, 0}, {1, 1, 1}, {2, 0, 1}}}};
  p.constraints.smoothing = {{{0, 0, 5}, 2.5}};
  p.constraints.planes = {{{0, 0, -1}}};
  p.segment.visibility = VisibilityMode::Planes;
  put("project", "full.json", project_to_json(p));

  copy_dir(src / "firmware_profiles/cutters", "cutter_profile", ".xml");
  copy_dir(src / "firmware_profiles/printers", "printer_profile", ".xml");
  copy_dir(src / "firmware_profiles/materials", "material", ".xml");
  {
    std::error_code ec;
    if (fs::exists(src / "tests/devices/layout_20.json", ec)) {
      fs::create_directories(out_root / "layout_json");
      fs::copy_file(src / "tests/devices/layout_20.json", out_root / "layout_json/layout_20.json", fs::copy_options::overwrite_existing);
    }
  }

  namespace hpgl = devices::hpgl;
  const std::string hpgl_host = hpgl::encode(std::vector<hpgl::Command>{
      {hpgl::Op::IN, {}}, {hpgl::Op::SP, {1}}, {hpgl::Op::VS, {20}}, {hpgl::Op::FS, {3}}, hpgl::pen_up({0, 0}),
      hpgl::pen_down({{400, 0}, {400, 400}, {0, 400}}), {hpgl::Op::OA, {}}, {hpgl::Op::OE, {}}, {hpgl::Op::EscB, {}}});
  put("hpgl_reply", "host.bin", replies('\x05', hpgl_host));
  put("hpgl_reply", "replies.bin", replies('\x03', std::string("1024\r0\r400,400,1\r0,0,10000,8000\r") + hpgl::kXoff + hpgl::kXon + "7\r"));

  namespace gpgl = devices::gpgl;
  const std::string gpgl_host = gpgl::encode(std::vector<gpgl::Command>{
      {gpgl::Op::Init, {}}, {gpgl::Op::Status, {}}, {gpgl::Op::Speed, {5}}, {gpgl::Op::Force, {10}}, {gpgl::Op::Move, {0, 0}},
      {gpgl::Op::Draw, {100, 0, 100, 100, 0, 100}}, {gpgl::Op::Home, {}}, {gpgl::Op::Firmware, {}}});
  put("gpgl_reply", "host.bin", replies('\x04', gpgl_host));
  put("gpgl_reply", "replies.bin", replies('\x02', std::string("0\x03" "1\x03" "2\x03" "3\x03" "CAMEO 4 V1.10\x03" " 100, 200\x03")));

  namespace grbl = devices::grbl;
  std::string grbl_host = grbl::encode({"G21", {}, {}, {}, {}, {}, {}}) + grbl::encode({"G90", {}, {}, {}, {}, {}, {}}) +
                          grbl::encode({"G0", 1.5, 2, {}, {}, {}, {}}) + grbl::encode({"G1", 10, 20.125, -1, 600, {}, {}}) +
                          grbl::encode({"M3", {}, {}, {}, {}, 1000, {}}) + grbl::encode({"G4", {}, {}, {}, {}, {}, 0.5});
  put("grbl_reply", "host.bin", replies('\x07', grbl_host + "; comment\n(comment) G0 X1\n"));
  put("grbl_reply", "replies.bin",
      replies('\x06', "Grbl 1.1h ['$' for help]\r\nok\r\nerror:20\r\n<Idle|MPos:0.000,1.500,-2.000|Bf:15,128|FS:0,0>\r\n"
                      "<Run|MPos:10.000,20.000,0.000|Bf:3,64>\r\nALARM:2\r\n[MSG:Reset to continue]\r\nok\n"));

  namespace marlin = devices::marlin;
  put("marlin_reply", "host.bin", replies('\x09', marlin::numbered_line(1, "M110 N0") + marlin::numbered_line(2, "G28") +
                                                      marlin::numbered_line(3, "G1 X10 Y10 E0.5 F1200 ; move")));
  put("marlin_reply", "replies.bin",
      replies('\x08', "start\nFIRMWARE_NAME:Marlin 2.1.2 (Sep 1 2023) SOURCE_CODE_URL:github.com/MarlinFirmware/Marlin PROTOCOL_VERSION:1.0 "
                      "MACHINE_TYPE:Ender-3 EXTRUDER_COUNT:1\nCap:AUTOREPORT_TEMP:1\nCap:EEPROM:0\nok N12 P15 B3\n"
                      "T:210.0 /210.0 B:60.0 /60.0 @:127 B@:0\nok T:20.1 /0.0 B:19.8 /0.0 @:0 B@:0\necho:busy: processing\n"
                      "Resend: 3\nrs 4\nwait\nError:" + std::string(marlin::kErrChecksum) + "7\nError:" + std::string(marlin::kErrLineNo) +
                      "8\necho:" + std::string(marlin::kUnknownCommand) + "M999\"\nError:" + std::string(marlin::kErrKilled) + "\n"));

  // The API: every route, with the token, a valid job with an inline mesh and one in base64.
  const std::string obj = write_obj(tetrahedron());
  std::string obj_json;
  for (char c : obj) obj_json += c == '\n' ? std::string("\\n") : std::string(1, c);
  put("api", "health.http", "GET /api/v1/health HTTP/1.1\r\nHost: x\r\n\r\n");
  put("api", "devices.http", http("GET", "/api/v1/devices") );
  put("api", "device.http", http("GET", "/api/v1/devices/cutter"));
  put("api", "jobs.http", http("GET", "/api/v1/jobs"));
  put("api", "job.http", http("GET", "/api/v1/jobs/1"));
  put("api", "submit.http", http("POST", "/api/v1/jobs",
                                 "{\"kind\":\"prepare\",\"priority\":5,\"options\":{\"material\":\"felt\"},\"file\":{\"name\":\"t.obj\",\"content\":\"" + obj_json + "\"}}"));
  put("api", "submit_cut.http", http("POST", "/api/v1/jobs",
                                     "{\"kind\":\"cut\",\"device\":\"cutter\",\"file\":{\"name\":\"a.svg\",\"content_base64\":\"PHN2Zy8+\"}}"));
  put("api", "submit_print.http",
      http("POST", "/api/v1/jobs", "{\"kind\":\"print\",\"device\":\"printer\",\"file\":{\"name\":\"p.stl\",\"content\":\"solid x\\nendsolid x\\n\"}}"));
  put("api", "cancel.http", http("POST", "/api/v1/jobs/1/cancel"));
  put("api", "restart.http", http("POST", "/api/v1/jobs/1/restart"));
  put("api", "artifacts.http", http("GET", "/api/v1/jobs/1/artifacts"));
  put("api", "artifact.http", http("GET", "/api/v1/jobs/1/artifacts/p.stl"));
  put("api", "depends.http", http("POST", "/api/v1/jobs", "{\"kind\":\"cut\",\"device\":\"cutter\",\"depends_on\":1}"));
  put("api", "pause.http", http("POST", "/api/v1/jobs/1/pause"));
  put("api", "resume.http", http("POST", "/api/v1/jobs/1/resume"));
  put("api", "events.http", http("GET", "/api/v1/events?since=0&job=1"));

  // Hand-made seeds kept with the sources.
  std::error_code ec;
  if (fs::is_directory(src / "fuzz/seeds", ec))
    for (const auto& d : fs::directory_iterator(src / "fuzz/seeds"))
      if (d.is_directory()) copy_dir(d.path(), d.path().filename().string(), "");
  return 0;
}
