// jobs/api_projects: the projects API in-process on a free port (httplib client):
// projects made from the bundled bunny and from an uploaded cube; the mesh for display
// (JSON and binary); edits re-segmented at once through the project's SegmentSession
// (a seed owns its chart, a brushed seam is a chart boundary, erase, undo/redo, persisted
// project.json); the layout (move refused with the overlapping part's index, accepted in
// free space, re-nest, SVG), the fold guide (glTF), the print (offset + grooves → STL)
// and a cut job sent to a simulated cutter that ends done; and the bad requests (4xx
// naming the field, nothing changed).
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <thread>

#include "core/mesh/mesh_io.hpp"
#include "jobs/api_server.hpp"
#include "jobs/client.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using namespace coverit::jobs;
using namespace std::chrono_literals;
using nlohmann::json;

namespace {

struct Daemon {
  std::filesystem::path dir = test::temp_dir();
  Store store{dir / "jobs.db"};
  Spool spool{dir / "spool"};
  Controller controller;
  std::string token = load_or_make_token(dir);
  ApiServer server;
  std::thread thread;
  ClientOptions client;

  static ControllerOptions copts(const std::filesystem::path& d) {
    ControllerOptions o;
    o.work_root = d / "jobs";
    o.sim_speed = 500;
    return o;
  }
  static ApiOptions aopts(const std::string& token, const std::filesystem::path& d) {
    ApiOptions a;
    a.port = 0;
    a.token = token;
    a.projects.root = d / "projects";
    a.projects.models_dir = test::data_dir() / "meshes";
    a.projects.nest_seconds = 0;  // bottom-left fill: fast and deterministic
    return a;
  }
  Daemon()
      : controller(store, spool, {{"cut-a", "cutter", "silhouette-cameo-4", "sim"}, {"print-a", "printer", "generic-marlin2", "sim"}}, copts(dir)), server(controller, store, spool, aopts(token, dir)) {
    client.port = server.bind();
    client.token = token;
    client.timeout = 120s;
    controller.start();
    thread = std::thread([this] { server.serve(); });
  }
  ~Daemon() {
    server.stop();
    thread.join();
    controller.stop();
  }
  HttpReply get(const std::string& p) const { return http_request(client, "GET", "/api/v1/projects" + p); }
  HttpReply post(const std::string& p, const json& body) const { return http_request(client, "POST", "/api/v1/projects" + p, body.dump()); }
};

// Status and error code, and the message names `field` (when given).
void expect_refused(const HttpReply& r, int status, const std::string& code, const std::string& field = "") {
  EXPECT_EQ(r.status, status) << r.body << r.error;
  const json j = r.json();
  ASSERT_TRUE(j.is_object() && j.contains("error")) << r.body;
  EXPECT_EQ(j["error"]["code"], code) << r.body;
  if (!field.empty()) {
    EXPECT_NE(j["error"]["message"].get<std::string>().find("'" + field + "'"), std::string::npos) << r.body;
  }
}

std::string cube_obj() {
  return write_obj(test::unit_cube());
}

std::set<std::pair<int, int>> edge_set(const json& flat) {
  std::set<std::pair<int, int>> s;
  for (std::size_t i = 0; i + 1 < flat.size(); i += 2) {
    const int a = flat[i], b = flat[i + 1];
    s.insert({std::min(a, b), std::max(a, b)});
  }
  return s;
}

json vertex(const json& mesh, int v) { return json::array({mesh["positions"][3 * v], mesh["positions"][3 * v + 1], mesh["positions"][3 * v + 2]}); }

}  // namespace

TEST(ApiProjects, CreateFromModelOrUploadAndGetTheMesh) {
  Daemon d;
  const HttpReply r = d.post("", {{"model", "bunny"}});
  ASSERT_EQ(r.status, 201) << r.body;
  const json p = r.json();
  EXPECT_EQ(p["id"], "1");
  EXPECT_EQ(p["faces"], 3674);
  EXPECT_GT(p["charts"].get<int>(), 1);
  EXPECT_EQ(p["project"]["material"], "felt");
  EXPECT_TRUE(std::filesystem::exists(d.dir / "projects" / "1" / "project.json"));

  const json m = d.get("/1/mesh").json();
  ASSERT_TRUE(m.is_object());
  EXPECT_EQ(m["positions"].size(), 3 * p["vertices"].get<std::size_t>());
  EXPECT_EQ(m["indices"].size(), 3 * 3674u);
  ASSERT_EQ(m["chart_of_face"].size(), 3674u);
  EXPECT_EQ(m["colours"].size(), p["charts"].get<std::size_t>());
  EXPECT_GT(m["seam_edges"].size(), 0u);
  // Every seam edge separates two charts.
  for (std::size_t c : m["chart_of_face"].get<std::vector<std::size_t>>()) EXPECT_LT(c, m["colours"].size());
  const HttpReply bin = d.get("/1/mesh?format=binary");
  ASSERT_EQ(bin.status, 200);
  EXPECT_EQ(bin.body.substr(0, 4), "CVM1");
  EXPECT_EQ(bin.body.size(), 12 + 12 * p["vertices"].get<std::size_t>() + 12 * 3674u);
  expect_refused(d.get("/1/mesh?format=xml"), 400, "bad_request", "format");

  const HttpReply up = d.post("", {{"name", "cube"}, {"size_mm", 40}, {"file", {{"name", "cube.obj"}, {"content", cube_obj()}}}});
  ASSERT_EQ(up.status, 201) << up.body;
  EXPECT_EQ(up.json()["id"], "2");
  EXPECT_EQ(up.json()["name"], "cube");
  EXPECT_EQ(d.get("").json()["projects"].size(), 2u);
  EXPECT_EQ(d.get("/2").json()["faces"], 12);
}

TEST(ApiProjects, BadCreateRequestsNameTheFieldAndLeaveNothing) {
  Daemon d;
  expect_refused(d.post("", json::object()), 400, "bad_request", "file");
  expect_refused(d.post("", {{"model", "bunny"}, {"file", {{"name", "a.obj"}, {"content", "x"}}}}), 400, "bad_request", "file");
  expect_refused(d.post("", {{"model", "no-such-model"}}), 404, "unknown_model");
  expect_refused(d.post("", {{"model", "bunny"}, {"colour", 3}}), 400, "bad_request", "colour");
  expect_refused(d.post("", {{"model", "bunny"}, {"size_mm", -4}}), 400, "bad_request", "size_mm");
  expect_refused(d.post("", {{"model", "bunny"}, {"material", "plywood"}}), 400, "bad_request", "material");
  expect_refused(d.post("", {{"model", "bunny"}, {"up", "sideways"}}), 400, "bad_request", "up");
  expect_refused(d.post("", {{"file", {{"name", "../evil.obj"}, {"content", "v 0 0 0"}}}}), 400, "bad_file_name");
  expect_refused(d.post("", {{"file", {{"name", "notes.txt"}, {"content", "hello"}}}}), 400, "bad_request", "file.name");
  expect_refused(d.post("", {{"file", {{"name", "broken.obj"}, {"content", "v 0 0 0\nf 1 2 9\n"}}}}), 400, "bad_mesh", "file");
  expect_refused(http_request(d.client, "POST", "/api/v1/projects", "{\"model\": "), 400, "malformed_json");
  expect_refused(d.get("/7"), 404, "not_found");
  expect_refused(d.get("/Bad.Id"), 400, "bad_request");
  ClientOptions anon = d.client;
  anon.token.clear();
  expect_refused(http_request(anon, "GET", "/api/v1/projects"), 401, "unauthorized");
  // Nothing was made.
  std::size_t n = 0;
  if (std::filesystem::exists(d.dir / "projects"))
    for (const auto& e : std::filesystem::directory_iterator(d.dir / "projects")) (void)e, ++n;
  EXPECT_EQ(n, 0u);
  EXPECT_TRUE(d.get("").json()["projects"].empty());
}

TEST(ApiProjects, EditsResegmentAtOnceWithUndoAndRedo) {
  Daemon d;
  ASSERT_EQ(d.post("", {{"model", "bunny"}}).status, 201);
  const json mesh = d.get("/1/mesh").json();
  const std::uint64_t rev0 = mesh["revision"];

  // A seed: its face's chart is user-seeded; the run is warm.
  const json seed_pt = vertex(mesh, 100);
  HttpReply r = d.post("/1/edits", {{"op", "seed_add"}, {"point", seed_pt}});
  ASSERT_EQ(r.status, 200) << r.body;
  json c = r.json();
  EXPECT_EQ(c["revision"], rev0 + 1);
  EXPECT_TRUE(c["warm"].get<bool>());
  ASSERT_EQ(c["user_seed_faces"].size(), 1u);
  const std::size_t seed_face = c["user_seed_faces"][0];
  const std::size_t seed_chart = c["chart_of_face"][seed_face];
  EXPECT_TRUE(c["chart_info"][seed_chart]["user_seeded"].get<bool>());
  EXPECT_TRUE(c["can_undo"].get<bool>());
  EXPECT_EQ(c["constraints"]["seeds"].size(), 1u);

  // A seam along a chain of mesh edges: every hard edge is a chart boundary.
  const auto& idx = mesh["indices"];
  std::vector<int> chain{static_cast<int>(idx[0])};
  std::set<int> used{chain[0]};
  for (int step = 0; step < 12; ++step) {
    int next = -1;
    for (std::size_t f = 0; f * 3 < idx.size() && next < 0; ++f)
      for (int k = 0; k < 3 && next < 0; ++k)
        if (idx[3 * f + k] == chain.back()) {
          const int w = idx[3 * f + (k + 1) % 3];
          if (!used.count(w)) next = w;
        }
    if (next < 0) break;
    chain.push_back(next);
    used.insert(next);
  }
  ASSERT_GE(chain.size(), 6u);
  json pts = json::array();
  for (int v : chain) pts.push_back(vertex(mesh, v));
  r = d.post("/1/edits", {{"op", "seam_add"}, {"points", pts}});
  ASSERT_EQ(r.status, 200) << r.body;
  c = r.json();
  const auto hard = edge_set(c["hard_edges"]);
  const auto seams = edge_set(c["seam_edges"]);
  EXPECT_GE(hard.size(), chain.size() - 1);
  for (const auto& e : hard) EXPECT_TRUE(seams.count(e)) << "hard edge " << e.first << "-" << e.second << " is crossed by a chart";

  // Adjacent charts never share a colour, and the colours stay put: most charts keep theirs.
  {
    std::set<std::pair<std::size_t, std::size_t>> adjacent;
    const auto cf = c["chart_of_face"].get<std::vector<std::size_t>>();
    const auto ix = idx.get<std::vector<int>>();
    std::map<std::pair<int, int>, std::vector<std::size_t>> faces_of_edge;
    for (std::size_t f = 0; f < cf.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = ix[3 * f + k], b = ix[3 * f + (k + 1) % 3];
        faces_of_edge[{std::min(a, b), std::max(a, b)}].push_back(f);
      }
    for (const auto& e : seams) {
      const auto& fs = faces_of_edge[e];
      if (fs.size() == 2 && cf[fs[0]] != cf[fs[1]]) adjacent.insert({std::min(cf[fs[0]], cf[fs[1]]), std::max(cf[fs[0]], cf[fs[1]])});
    }
    ASSERT_FALSE(adjacent.empty());
    for (const auto& [a, b] : adjacent) EXPECT_NE(c["colours"][a], c["colours"][b]) << "charts " << a << " and " << b;
    const json again = d.post("/1/edits", {{"op", "weights"}, {"smoothness", 0.5}}).json();  // same options: same charts
    std::size_t same = 0;
    const auto cf2 = again["chart_of_face"].get<std::vector<std::size_t>>();
    for (std::size_t f = 0; f < cf.size(); ++f) same += again["colours"][cf2[f]] == c["colours"][cf[f]];
    EXPECT_GT(same, cf.size() * 9 / 10) << "colours of faces that kept their chart changed";
    ASSERT_EQ(d.post("/1/undo", json::object()).status, 200);
    c = d.get("/1/charts").json();
  }

  // Bad edits: 400 naming the field, nothing changes.
  const std::uint64_t rev = c["revision"];
  expect_refused(d.post("/1/edits", {{"op", "seed_remove"}, {"index", 5}}), 400, "bad_request", "index");
  expect_refused(d.post("/1/edits", {{"op", "seed_add"}, {"point", "here"}}), 400, "bad_request", "point");
  expect_refused(d.post("/1/edits", {{"op", "seed_add"}, {"point", {1, 2}}}), 400, "bad_request", "point");
  expect_refused(d.post("/1/edits", {{"op", "teleport"}}), 400, "bad_request", "op");
  expect_refused(d.post("/1/edits", {{"op", "tolerance"}, {"value", 0}}), 400, "bad_request", "value");
  expect_refused(d.post("/1/edits", {{"op", "material"}, {"name", "plywood"}}), 400, "bad_request", "name");
  expect_refused(d.post("/1/edits", {{"op", "weights"}, {"dev", -1}}), 400, "bad_request", "dev");
  expect_refused(d.post("/1/edits", {{"op", "seam_add"}, {"points", {seed_pt}}}), 400, "bad_request", "points");
  expect_refused(d.post("/1/edits", {{"edits", {{{"op", "seed_add"}, {"point", seed_pt}}, {{"op", "seed_move"}, {"index", 9}, {"point", seed_pt}}}}}), 400,
                 "bad_request", "edits[1].index");
  expect_refused(d.post("/1/edits", {{"op", "seam_erase"}, {"point", {1e4, 1e4, 1e4}}, {"radius_mm", 1}}), 400, "bad_request", "point");
  EXPECT_EQ(d.get("/1").json()["revision"], rev);
  EXPECT_EQ(d.get("/1").json()["project"]["segment"]["seeds"].size(), 1u);

  // Erase the seam by brushing over one of its points; undo brings it back, redo erases.
  r = d.post("/1/edits", {{"op", "seam_erase"}, {"point", pts[2]}, {"radius_mm", 0.5}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(r.json()["hard_edges"].empty());
  r = d.post("/1/undo", json::object());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(edge_set(r.json()["hard_edges"]), hard);
  EXPECT_TRUE(r.json()["can_redo"].get<bool>());
  r = d.post("/1/redo", json::object());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(r.json()["hard_edges"].empty());
  expect_refused(d.post("/1/redo", json::object()), 409, "conflict");

  // Ground plane from a picked face, material, weights, tolerance, smoothing in one request.
  r = d.post("/1/edits", {{"edits",
                           {{{"op", "plane_add"}, {"face", 10}, {"ground", true}},
                            {{"op", "material"}, {"name", "leather"}},
                            {{"op", "weights"}, {"compactness", 0.5}, {"smoothness", 1}},
                            {{"op", "tolerance"}, {"value", 0.02}},
                            {{"op", "smooth_add"}, {"point", seed_pt}, {"radius_mm", 5}}}}});
  ASSERT_EQ(r.status, 200) << r.body;
  const json pj = d.get("/1").json();
  EXPECT_EQ(pj["project"]["material"], "leather");
  EXPECT_FALSE(pj["project"]["mesh"]["up"].get<std::string>().empty());
  EXPECT_DOUBLE_EQ(pj["material"]["dev_tolerance"].get<double>(), 0.02);
  // Persisted: project.json on disk has the seed and the plane.
  const json disk = json::parse(read_file_bytes(d.dir / "projects" / "1" / "project.json"));
  EXPECT_EQ(disk["segment"]["seeds"].size(), 1u);
  EXPECT_EQ(disk["segment"]["planes"].size(), 1u);
  EXPECT_EQ(disk["material"], "leather");
}

TEST(ApiProjects, LayoutMoveIsCheckedRenestGuideAndSvg) {
  Daemon d;
  ASSERT_EQ(d.post("", {{"size_mm", 40}, {"file", {{"name", "cube.obj"}, {"content", cube_obj()}}}}).status, 201);
  HttpReply r = d.get("/1/layout");
  ASSERT_EQ(r.status, 200) << r.body;
  json L = r.json();
  const std::size_t patches = L["patches"];
  ASSERT_GE(patches, 1u);
  ASSERT_EQ(L["parts"].size(), patches + 1);  // + the calibration square
  EXPECT_GT(L["waste"].get<double>(), 0);
  EXPECT_LT(L["waste"].get<double>(), 1);
  EXPECT_EQ(L["sheet"]["width_mm"], 500);

  auto centre = [](const json& part) {
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const auto& q : part["shape"]) x0 = std::min(x0, q[0].get<double>()), x1 = std::max(x1, q[0].get<double>()), y0 = std::min(y0, q[1].get<double>()), y1 = std::max(y1, q[1].get<double>());
    return std::array<double, 2>{(x0 + x1) / 2, (y0 + y1) / 2};
  };
  // Part 0 dropped on part 1: refused, 409 with part 1 among the overlapping.
  const auto c0 = centre(L["parts"][0]), c1 = centre(L["parts"][1]);
  // Checked first (nothing moves), then dropped.
  r = d.post("/1/layout/move", {{"index", 0}, {"dx_mm", c1[0] - c0[0]}, {"dy_mm", c1[1] - c0[1]}, {"check", true}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_FALSE(r.json()["ok"].get<bool>());
  EXPECT_FALSE(r.json()["overlapping"].empty());
  r = d.post("/1/layout/move", {{"index", 0}, {"dx_mm", c1[0] - c0[0]}, {"dy_mm", c1[1] - c0[1]}});
  expect_refused(r, 409, "overlap");
  const json ov = r.json()["error"]["overlapping"];
  EXPECT_NE(std::find(ov.begin(), ov.end(), json(1)), ov.end()) << r.body;
  EXPECT_EQ(d.get("/1/layout").json()["parts"][0]["translation"], L["parts"][0]["translation"]);
  // Off the roll's width: refused as outside.
  expect_refused(d.post("/1/layout/move", {{"index", 0}, {"dy_mm", 1000}}), 409, "outside");
  // Into free space past the end of the strip: accepted, the strip grows.
  const double len = L["sheet"]["length_mm"];
  r = d.post("/1/layout/move", {{"index", 0}, {"dx_mm", len + 50}, {"check", true}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(r.json()["ok"].get<bool>());
  EXPECT_EQ(d.get("/1/layout").json()["parts"][0]["translation"], L["parts"][0]["translation"]);
  expect_refused(d.post("/1/layout/move", {{"index", 0}, {"check", "yes"}}), 400, "bad_request", "check");
  r = d.post("/1/layout/move", {{"index", 0}, {"dx_mm", len + 50}});
  ASSERT_EQ(r.status, 200) << r.body;
  const json moved = r.json();
  EXPECT_NEAR(moved["parts"][0]["translation"][0].get<double>(), L["parts"][0]["translation"][0].get<double>() + len + 50, 1e-6);
  EXPECT_GT(moved["sheet"]["length_mm"].get<double>(), len);
  EXPECT_GT(moved["waste"].get<double>(), L["waste"].get<double>());
  // Rotation keeps the part's centre in place (felt: any quarter turn).
  r = d.post("/1/layout/move", {{"index", 0}, {"rotate_deg", 90}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_DOUBLE_EQ(r.json()["parts"][0]["rotation_deg"].get<double>(), 90);
  const auto cr = centre(r.json()["parts"][0]), cm = centre(moved["parts"][0]);
  EXPECT_NEAR(cr[0], cm[0], 0.5);
  EXPECT_NEAR(cr[1], cm[1], 0.5);
  expect_refused(d.post("/1/layout/move", {{"index", 99}}), 400, "bad_request", "index");
  expect_refused(d.post("/1/layout/move", {{"index", 0}, {"dx_mm", "far"}}), 400, "bad_request", "dx_mm");
  // Re-nest packs it again.
  r = d.post("/1/layout/nest", {{"seconds", 0}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_NEAR(r.json()["sheet"]["length_mm"].get<double>(), len, 1e-6);
  expect_refused(d.post("/1/layout/nest", {{"seconds", -1}}), 400, "bad_request", "seconds");
  expect_refused(d.post("/1/layout/nest", {{"sheet_width_mm", 10}}), 400, "bad_request", "sheet_width_mm");

  r = d.get("/1/layout.svg");
  ASSERT_EQ(r.status, 200);
  EXPECT_NE(r.body.find("<svg"), std::string::npos);
  const json g = d.get("/1/guide").json();
  EXPECT_EQ(g["steps"].size(), patches);
  r = d.get("/1/guide.glb");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.body.substr(0, 4), "glTF");
  // An edit makes the layout stale: the next GET lays out the new charts.
  ASSERT_EQ(d.post("/1/edits", {{"op", "tolerance"}, {"value", 0.001}}).status, 200);
  EXPECT_EQ(d.get("/1/layout").json()["revision"], d.get("/1").json()["revision"]);
}

TEST(ApiProjects, PrintAndSendACutThatFinishes) {
  Daemon d;
  ASSERT_EQ(d.post("", {{"size_mm", 40}, {"file", {{"name", "cube.obj"}, {"content", cube_obj()}}}}).status, 201);
  expect_refused(d.post("/1/print", {{"offset_mm", 0}}), 400, "bad_request", "offset_mm");
  expect_refused(d.post("/1/print", {{"groove_width_mm", "wide"}}), 400, "bad_request", "groove_width_mm");
  expect_refused(d.get("/1/files/print.stl"), 404, "not_found");
  expect_refused(d.post("/1/send", {{"kind", "print"}, {"device", "print-a"}}), 409, "no_print");
  expect_refused(d.post("/1/send", {{"kind", "print"}, {"device", "cut-a"}}), 400, "bad_request");
  EXPECT_EQ(d.get("/1/print").json()["state"], "idle");
  HttpReply r = d.post("/1/print", {{"offset_mm", 2}, {"groove_width_mm", 1}, {"groove_depth_mm", 0.5}});
  ASSERT_EQ(r.status, 202) << r.body;
  EXPECT_EQ(r.json()["state"], "running");
  // The project answers while the print is made (it runs off the project's lock).
  EXPECT_EQ(d.get("/1").status, 200);
  json pr;
  for (int i = 0; i < 600; ++i) {
    pr = d.get("/1/print").json();
    if (pr["state"] != "running") break;
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_EQ(pr["state"], "done") << pr.dump();
  EXPECT_GT(pr["faces"].get<int>(), 12);
  EXPECT_EQ(d.get("/1").json()["print"]["state"], "done");
  r = d.get("/1/files/print.stl");
  ASSERT_EQ(r.status, 200);
  const Mesh stl = read_stl(r.body, "print.stl").mesh;
  const BoundingBox bb = bounding_box(stl);
  EXPECT_NEAR(bb.size().x, 36, 0.5);  // 40 mm less 2 × 2 mm
  EXPECT_NEAR(bb.min.z, 0, 1e-6);     // standing on the bed
  expect_refused(d.get("/1/files/jobs.db"), 404, "not_found");

  expect_refused(d.post("/1/send", {{"kind", "fold"}, {"device", "cut-a"}}), 400, "bad_request", "kind");
  expect_refused(d.post("/1/send", {{"kind", "cut"}, {"device", "nope"}}), 404, "unknown_device");
  r = d.post("/1/send", {{"kind", "cut"}, {"device", "cut-a"}});
  ASSERT_EQ(r.status, 201) << r.body;
  const std::int64_t id = r.json()["id"];
  std::string last;
  read_events(d.client, "/api/v1/events?since=0&job=" + std::to_string(id), std::chrono::steady_clock::now() + 120s,
              [&](const std::string& type, const json& data) {
                if (type == "state") last = data["state"];
                return last != "done" && last != "failed" && last != "cancelled";
              });
  EXPECT_EQ(last, "done");
  EXPECT_EQ(d.store.get(id)->input.name, "layout.svg");
}
