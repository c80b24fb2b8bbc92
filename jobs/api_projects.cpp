#include "jobs/api_projects.hpp"

#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <set>
#include <thread>
#include <atomic>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/common/units.hpp"
#include "core/export/drawing.hpp"
#include "core/export/gltf.hpp"
#include "core/flatten/charts.hpp"
#include "core/flatten/flatten.hpp"
#include "core/flatten/outline.hpp"
#include "core/guide/colour.hpp"
#include "core/guide/guide.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/nest/nest.hpp"
#include "core/print/groove.hpp"
#include "core/print/offset.hpp"
#include "core/print/seams.hpp"
#include "core/print/simplify.hpp"
#include "core/print/stand_up.hpp"
#include "core/project/pipeline.hpp"
#include "core/project/project.hpp"
#include "core/segment/segment_session.hpp"
#include "jobs/api_server.hpp"

namespace coverit::jobs {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path default_web_dir(const fs::path& executable) {
  std::error_code ec;
  const fs::path bin = fs::weakly_canonical(executable, ec).parent_path();
  for (const fs::path& d : {bin / ".." / "web", bin / ".." / "share" / "coverit" / "web"})
    if (fs::exists(d / "index.html", ec)) return fs::weakly_canonical(d, ec);
  return {};
}

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void reply(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump() + "\n", "application/json");
}

void reply_error(httplib::Response& res, int status, const std::string& code, const std::string& message, json extra = {}) {
  json e = {{"error", {{"code", code}, {"message", message}}}};
  if (extra.is_object())
    for (auto& [k, v] : extra.items()) e["error"][k] = v;
  reply(res, status, e);
}

/// A request the API refuses: status, code and a message naming the field.
struct Refused {
  int status = 400;
  std::string code = "bad_request";
  std::string message;
  json extra = json::object();
};

[[noreturn]] void refuse(const std::string& field, const std::string& what) {
  throw Refused{400, "bad_request", "field '" + field + "': " + what, json::object()};
}

json parse_body(const httplib::Request& req) {
  if (req.body.empty()) return json::object();
  json b = json::parse(req.body, nullptr, false);
  if (b.is_discarded()) throw Refused{400, "malformed_json", "the request body is not valid JSON", json::object()};
  if (!b.is_object()) throw Refused{400, "bad_request", "the request body must be a JSON object", json::object()};
  return b;
}

void only_fields(const json& o, const std::string& path, std::initializer_list<const char*> known) {
  for (const auto& [k, v] : o.items()) {
    (void)v;
    bool ok = false;
    for (const char* n : known) ok = ok || k == n;
    if (!ok) refuse(path.empty() ? k : path + "." + k, "unknown field");
  }
}

double number(const json& o, const std::string& key, const std::string& path, double lo, double hi, const char* what) {
  const std::string f = path.empty() ? key : path + "." + key;
  if (!o.contains(key)) refuse(f, std::string("missing (") + what + ")");
  const json& v = o[key];
  if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < lo || v.get<double>() > hi) refuse(f, what);
  return v.get<double>();
}

double number_or(const json& o, const std::string& key, const std::string& path, double lo, double hi, const char* what, double dflt) {
  return o.contains(key) ? number(o, key, path, lo, hi, what) : dflt;
}

Vec3 point(const json& v, const std::string& f) {
  if (!v.is_array() || v.size() != 3) refuse(f, "a point [x, y, z] in mm");
  Vec3 p;
  double* c[3] = {&p.x, &p.y, &p.z};
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) refuse(f, "a point [x, y, z] in mm (finite numbers)");
    *c[i] = v[i].get<double>();
  }
  return p;
}

Vec3 point_field(const json& o, const std::string& key, const std::string& path) {
  const std::string f = path.empty() ? key : path + "." + key;
  if (!o.contains(key)) refuse(f, "missing (a point [x, y, z] in mm)");
  return point(o[key], f);
}

std::size_t index_field(const json& o, const std::string& key, const std::string& path, std::size_t n, const char* what) {
  const std::string f = path.empty() ? key : path + "." + key;
  if (!o.contains(key) || !o[key].is_number_unsigned() || o[key].get<std::size_t>() >= n)
    refuse(f, std::string("the index of ") + what + " (0.." + (n ? std::to_string(n - 1) : std::string("none placed")) + ")");
  return o[key].get<std::size_t>();
}

std::string string_field(const json& o, const std::string& key, const std::string& path) {
  const std::string f = path.empty() ? key : path + "." + key;
  if (!o.contains(key) || !o[key].is_string() || o[key].get<std::string>().empty()) refuse(f, "a non-empty string");
  return o[key].get<std::string>();
}

std::string hex_colour(const Rgb8& c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

double seg_point_distance(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 ab = b - a;
  const double l2 = dot(ab, ab);
  const double t = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return norm(p - (a + ab * t));
}

bool safe_id(const std::string& s) {
  if (s.empty() || s.size() > 40) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || c == '-')) return false;
  return true;
}

// The layout of a project: its patches flattened, outlined and nested on the roll.
struct LayoutState {
  std::uint64_t revision = 0;  // of the charts it was made from
  Material material;
  FlattenResult flat;
  std::vector<PatchOutline> outlines;
  nest::Problem problem;
  nest::NestResult nesting;
  double sheet_width_mm = 500;
};

struct ProjectState {
  std::mutex mu;
  std::string id, name, model;
  std::int64_t created_ms = 0;
  fs::path dir;
  Project project;
  Mesh mesh;
  std::unique_ptr<SegmentSession> session;
  SegmentResult seg;
  std::vector<Rgb8> colours;  // per chart
  double seg_ms = 0;     // the last re-segmentation, colouring included, ms
  double colour_ms = 0;  // of which the colouring, ms
  std::uint64_t revision = 1;  // +1 on every change of the charts
  std::vector<Project> undo, redo;
  std::optional<LayoutState> layout;
  // The print runs on its own thread (tens of seconds on the bunny) and never holds `mu`
  // while it works; `print` is its state: idle, running (stage, fraction), done (the
  // summary), failed (error). Guarded by mu.
  json print = {{"state", "idle"}};
  std::thread print_thread;
  std::atomic<bool> print_cancel{false};

  ~ProjectState() {
    print_cancel = true;
    if (print_thread.joinable()) print_thread.join();
  }
};

Material project_material(const Project& p) {
  return apply_overrides(find_material(p.material), p.material_overrides, "project material");
}

// Colours that stay put across edits: a chart keeps the colour of the previous chart it
// shares most faces with (largest charts first, each old colour once) unless a
// neighbour already has it; the others take the fresh colouring's colour, or else the
// candidate farthest (CIEDE2000) from their coloured neighbours.
std::vector<Rgb8> stable_colours(const Adjacency& adj, const std::vector<Rgb8>& fresh, const SegmentResult& now,
                                 const SegmentResult& before, const std::vector<Rgb8>& before_colours) {
  const std::size_t k = fresh.size();
  if (before.chart_of_face.size() != now.chart_of_face.size() || before_colours.empty()) return fresh;
  const std::size_t ko = before_colours.size();
  std::vector<std::map<std::uint32_t, std::size_t>> overlap(k);
  for (std::size_t f = 0; f < now.chart_of_face.size(); ++f)
    if (before.chart_of_face[f] < ko) ++overlap[now.chart_of_face[f]][before.chart_of_face[f]];
  std::vector<std::size_t> order(k);
  for (std::size_t i = 0; i < k; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return now.charts[a].faces > now.charts[b].faces; });
  std::vector<Rgb8> out(k);
  std::vector<char> done(k, 0), claimed(ko, 0);
  auto clashes = [&](std::size_t c, const Rgb8& col) {
    for (int n : adj[c])
      if (done[static_cast<std::size_t>(n)] && out[static_cast<std::size_t>(n)] == col) return true;
    return false;
  };
  for (std::size_t c : order) {
    std::uint32_t best = 0;
    std::size_t most = 0;
    for (const auto& [o, n] : overlap[c])
      if (n > most) most = n, best = o;
    if (most > 0 && !claimed[best] && !clashes(c, before_colours[best])) {
      out[c] = before_colours[best];
      claimed[best] = 1;
      done[c] = 1;
    }
  }
  std::vector<Rgb8> candidates = fresh;
  candidates.insert(candidates.end(), before_colours.begin(), before_colours.end());
  for (std::size_t c : order) {
    if (done[c]) continue;
    Rgb8 pick = fresh[c];
    if (clashes(c, pick)) {
      double best = -1;
      for (const Rgb8& cand : candidates) {
        double m = 1e9;
        for (int n : adj[c])
          if (done[static_cast<std::size_t>(n)]) m = std::min(m, ciede2000(srgb_to_lab(cand), srgb_to_lab(out[static_cast<std::size_t>(n)])));
        if (m > best) best = m, pick = cand;
      }
    }
    out[c] = pick;
    done[c] = 1;
  }
  return out;
}

// Re-segments s with project p (warm through the session); on success p becomes the
// project. Throws Refused (400) for a UserError of the segmentation, leaving s as it was.
void resegment(ProjectState& s, const Project& p) {
  const auto t0 = std::chrono::steady_clock::now();
  SegmentResult r;
  try {
    const Material m = project_material(p);
    r = s.session->segment(p.constraints, segment_options_for(m, p.segment));
  } catch (const UserError& e) {
    throw Refused{400, "bad_request", e.what(), json::object()};
  }
  const FaceGraph& g = s.session->context().graph;
  Adjacency adj(r.charts.size());
  for (std::size_t f = 0; f < g.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t o = g.neighbour[f][static_cast<std::size_t>(k)];
      if (o == kNoFace || o <= f) continue;
      const int a = static_cast<int>(r.chart_of_face[f]), b = static_cast<int>(r.chart_of_face[o]);
      if (a == b) continue;
      if (std::find(adj[a].begin(), adj[a].end(), b) == adj[a].end()) adj[a].push_back(b), adj[b].push_back(a);
    }
  const auto t1 = std::chrono::steady_clock::now();
  // A coarser palette than the guide's (5 levels: ~70 candidates, their ΔE table in a few
  // ms instead of ~100 ms): the colours are recomputed after every edit.
  ColourOptions co;
  co.levels = 5;
  co.max_rounds = 200;
  s.colours = stable_colours(adj, colour_graph(adj, co).colour, r, s.seg, s.colours);
  s.colour_ms = ms_since(t1);
  s.seg = std::move(r);
  s.project = p;
  s.seg_ms = ms_since(t0);
  ++s.revision;
  s.layout.reset();
}

json project_json(const ProjectState& s) {
  json p = json::parse(project_to_json(s.project));
  const Material m = project_material(s.project);
  return {{"id", s.id},
          {"name", s.name},
          {"model", s.model},
          {"created_ms", s.created_ms},
          {"revision", s.revision},
          {"faces", s.mesh.num_faces()},
          {"vertices", s.mesh.num_vertices()},
          {"charts", s.seg.charts.size()},
          {"can_undo", !s.undo.empty()},
          {"can_redo", !s.redo.empty()},
          {"material", {{"name", m.name}, {"dev_tolerance", m.dev_tolerance}, {"thickness_mm", m.thickness_mm}, {"stretch_limit", m.stretch_limit}}},
          {"project", p},
          {"print", s.print}};
}

// Charts, colours, seam edges and hard edges: what the 3D view redraws after an edit.
json charts_json(const ProjectState& s) {
  const FaceGraph& g = s.session->context().graph;
  const Mesh& m = s.mesh;
  json seams = json::array(), hard = json::array();
  const std::vector<char> hard_flag = hard_edges(m, g, s.project.constraints.seams, s.project.segment.feature_angle_deg);
  for (std::size_t f = 0; f < g.num_faces(); ++f)
    for (std::size_t k = 0; k < 3; ++k) {
      const std::uint32_t o = g.neighbour[f][k];
      if (o != kNoFace && o < f) continue;  // each interior edge once
      const std::uint32_t a = m.faces[f][k], b = m.faces[f][(k + 1) % 3];
      if (o == kNoFace || s.seg.chart_of_face[f] != s.seg.chart_of_face[o]) seams.push_back(a), seams.push_back(b);
      if (hard_flag[3 * f + k]) hard.push_back(a), hard.push_back(b);
    }
  json colours = json::array();
  for (const Rgb8& c : s.colours) colours.push_back(hex_colour(c));
  json charts = json::array();
  for (const ChartInfo& c : s.seg.charts)
    charts.push_back({{"id", c.id}, {"faces", c.faces}, {"area_mm2", c.area_mm2}, {"user_seeded", c.user_seeded}, {"dev_error", c.dev_error}});
  return {{"revision", s.revision},
          {"charts", s.seg.charts.size()},
          {"ms", s.seg_ms},
          {"timings_ms", {{"segment", s.seg.stats.time_ms}, {"colour", s.colour_ms}, {"lscm", s.seg.stats.lscm_ms}}},
          {"lscm_solves", s.seg.stats.lscm_solves},
          {"warm", s.seg.stats.warm_start},
          {"can_undo", !s.undo.empty()},
          {"can_redo", !s.redo.empty()},
          {"chart_of_face", s.seg.chart_of_face},
          {"colours", colours},
          {"chart_info", charts},
          {"seam_edges", seams},
          {"hard_edges", hard},
          {"user_seed_faces", s.seg.user_seed_faces},
          {"constraints", json::parse(project_to_json(s.project))["segment"]},
          {"area_weighted_dev_error", s.seg.area_weighted_dev_error}};
}

// One edit applied to p (a copy of the project); `path` names the edit in errors.
void apply_edit(Project& p, const json& e, const std::string& path, const ProjectState& s) {
  if (!e.is_object()) refuse(path, "an edit object {\"op\": ...}");
  const std::string op = string_field(e, "op", path);
  SegmentConstraints& c = p.constraints;
  if (op == "seed_add") {
    only_fields(e, path, {"op", "point"});
    c.seeds.push_back({point_field(e, "point", path)});
  } else if (op == "seed_remove") {
    only_fields(e, path, {"op", "index"});
    c.seeds.erase(c.seeds.begin() + static_cast<std::ptrdiff_t>(index_field(e, "index", path, c.seeds.size(), "a seed")));
  } else if (op == "seed_move") {
    only_fields(e, path, {"op", "index", "point"});
    const std::size_t i = index_field(e, "index", path, c.seeds.size(), "a seed");
    c.seeds[i].point_mm = point_field(e, "point", path);
  } else if (op == "seam_add") {
    only_fields(e, path, {"op", "points"});
    const std::string f = path.empty() ? "points" : path + ".points";
    if (!e.contains("points") || !e["points"].is_array() || e["points"].size() < 2) refuse(f, "at least 2 points [x, y, z] in mm");
    SeamPolyline sp;
    for (std::size_t i = 0; i < e["points"].size(); ++i) sp.points_mm.push_back(point(e["points"][i], f + "[" + std::to_string(i) + "]"));
    c.seams.push_back(std::move(sp));
  } else if (op == "seam_remove") {
    only_fields(e, path, {"op", "index"});
    c.seams.erase(c.seams.begin() + static_cast<std::ptrdiff_t>(index_field(e, "index", path, c.seams.size(), "a seam")));
  } else if (op == "seam_erase") {
    only_fields(e, path, {"op", "point", "radius_mm"});
    const Vec3 q = point_field(e, "point", path);
    const double r = number(e, "radius_mm", path, 0, 1e6, "a radius in mm, ≥ 0");
    const std::size_t before = c.seams.size();
    std::erase_if(c.seams, [&](const SeamPolyline& sp) {
      for (std::size_t i = 0; i + 1 < sp.points_mm.size(); ++i)
        if (seg_point_distance(sp.points_mm[i], sp.points_mm[i + 1], q) <= r) return true;
      return sp.points_mm.size() == 1 && norm(sp.points_mm[0] - q) <= r;
    });
    if (c.seams.size() == before) refuse(path.empty() ? "point" : path + ".point", "no user seam passes within radius_mm of it");
  } else if (op == "smooth_add") {
    only_fields(e, path, {"op", "point", "radius_mm"});
    c.smoothing.push_back({point_field(e, "point", path), number(e, "radius_mm", path, 1e-6, 1e6, "a brush radius in mm, > 0")});
  } else if (op == "smooth_remove") {
    only_fields(e, path, {"op", "index"});
    c.smoothing.erase(c.smoothing.begin() + static_cast<std::ptrdiff_t>(index_field(e, "index", path, c.smoothing.size(), "a smoothing region")));
  } else if (op == "plane_add") {
    only_fields(e, path, {"op", "normal", "face", "ground"});
    Vec3 n;
    if (e.contains("face")) {
      const std::size_t f = index_field(e, "face", path, s.mesh.num_faces(), "a face");
      n = s.session->context().graph.normal[f];  // the picked face looks at the plane
    } else {
      n = point_field(e, "normal", path);
    }
    const double l = norm(n);
    if (!(l > 1e-9)) refuse(path.empty() ? "normal" : path + ".normal", "a non-zero direction");
    n = n * (1.0 / l);
    c.planes.push_back({n});
    if (e.value("ground", false)) {
      // The model stands on it: up is the axis nearest −normal.
      const double ax[3] = {-n.x, -n.y, -n.z};
      int best = 0;
      for (int i = 1; i < 3; ++i)
        if (std::abs(ax[i]) > std::abs(ax[best])) best = i;
      p.up = std::string(ax[best] >= 0 ? "+" : "-") + "xyz"[best];
    }
  } else if (op == "plane_remove") {
    only_fields(e, path, {"op", "index"});
    c.planes.erase(c.planes.begin() + static_cast<std::ptrdiff_t>(index_field(e, "index", path, c.planes.size(), "a plane")));
  } else if (op == "material") {
    only_fields(e, path, {"op", "name"});
    const std::string name = string_field(e, "name", path);
    const auto names = material_names();
    if (std::find(names.begin(), names.end(), name) == names.end())
      refuse(path.empty() ? "name" : path + ".name", "'" + name + "' is not a material preset (GET /api/v1/materials)");
    p.material = name;
  } else if (op == "weights") {
    only_fields(e, path, {"op", "dev", "compactness", "smoothness", "visibility"});
    SegmentOptions& o = p.segment;
    o.weight_dev = number_or(e, "dev", path, 0, 100, "a weight 0..100", o.weight_dev);
    o.weight_compactness = number_or(e, "compactness", path, 0, 100, "a weight 0..100", o.weight_compactness);
    o.weight_smoothness = number_or(e, "smoothness", path, 0, 100, "a weight 0..100", o.weight_smoothness);
    o.weight_visibility = number_or(e, "visibility", path, 0, 100, "a weight 0..100", o.weight_visibility);
  } else if (op == "tolerance") {
    only_fields(e, path, {"op", "value"});
    p.material_overrides.dev_tolerance = number(e, "value", path, 1e-6, 1, "the developability tolerance, 0 < τ ≤ 1");
  } else if (op == "clear") {
    only_fields(e, path, {"op"});
    c = {};
  } else {
    refuse(path.empty() ? "op" : path + ".op",
           "'" + op + "' is not seed_add, seed_remove, seed_move, seam_add, seam_remove, seam_erase, smooth_add, "
           "smooth_remove, plane_add, plane_remove, material, weights, tolerance or clear");
  }
}

// Flattens and nests the current charts (the layout of revision s.revision).
void make_layout(ProjectState& s, double seconds, double sheet_width_mm) {
  LayoutState L;
  L.revision = s.revision;
  L.sheet_width_mm = sheet_width_mm;
  try {
    L.material = project_material(s.project);
    std::vector<int> fc(s.seg.chart_of_face.begin(), s.seg.chart_of_face.end());
    const Charts charts{s.mesh, std::move(fc)};
    FlattenOptions fo;
    fo.material = L.material;
    L.flat = flatten(charts, fo);
    L.outlines = patch_outlines(L.flat, {});
    CoverOptions co;
    co.sheet_width_mm = sheet_width_mm;
    L.problem = nest_problem(L.outlines, L.material, co);
    nest::NestOptions no;
    no.seconds = seconds;
    no.threads = 1;
    no.bottom_left_only = seconds <= 0;
    L.nesting = nest::nest(L.problem, no);
  } catch (const UserError& e) {
    throw Refused{422, "layout_failed", e.what(), json::object()};
  }
  s.layout = std::move(L);
}

nest::Point rotate(const nest::Point& p, double deg) {
  const double a = deg * std::numbers::pi / 180, c = std::cos(a), sn = std::sin(a);
  return {c * p.x - sn * p.y, sn * p.x + c * p.y};
}

nest::Point item_centre(const nest::Polygon& shape) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& q : shape) x0 = std::min(x0, q.x), y0 = std::min(y0, q.y), x1 = std::max(x1, q.x), y1 = std::max(y1, q.y);
  return {(x0 + x1) / 2, (y0 + y1) / 2};
}

json layout_json(const ProjectState& s) {
  const LayoutState& L = *s.layout;
  json parts = json::array();
  auto place = [](const nest::Placement& pl, const Vec2& v) {
    nest::Point q{pl.mirrored ? -v.x : v.x, v.y};
    q = rotate(q, pl.rotation_deg);
    return json::array({q.x + pl.translation.x, q.y + pl.translation.y});
  };
  for (std::size_t i = 0; i < L.nesting.layout.placements.size(); ++i) {
    const nest::Placement& pl = L.nesting.layout.placements[i];
    json part = {{"index", i}, {"item", pl.item}, {"rotation_deg", pl.rotation_deg}, {"mirrored", pl.mirrored},
                 {"translation", {pl.translation.x, pl.translation.y}}};
    json shape = json::array();
    for (const nest::Point& q : nest::placed_shape(L.problem, pl)) shape.push_back({q.x, q.y});
    part["shape"] = shape;
    if (pl.item < L.outlines.size()) {
      const PatchOutline& q = L.outlines[pl.item];
      json cut = json::array();
      for (const Vec2& v : q.cut) cut.push_back(place(pl, v));
      const Patch& patch = L.flat.patches[static_cast<std::size_t>(q.patch)];
      const std::size_t chart = patch.source_chart >= 0 ? static_cast<std::size_t>(patch.source_chart) : 0;
      part["kind"] = "patch";
      part["patch"] = q.patch;
      part["chart"] = patch.source_chart;
      part["label"] = std::to_string(q.patch);
      part["label_pos"] = place(pl, q.label_pos);
      part["label_height_mm"] = q.label_height_mm;
      part["colour"] = chart < s.colours.size() ? hex_colour(s.colours[chart]) : "#999999";
      part["cut"] = cut;
      part["area_mm2"] = std::abs(polygon_area(q.cut));
    } else {
      part["kind"] = "calibration";
      part["label"] = "50 mm";
      part["cut"] = shape;
    }
    parts.push_back(std::move(part));
  }
  return {{"revision", L.revision},
          {"stale", L.revision != s.revision},
          {"sheet", {{"width_mm", L.sheet_width_mm}, {"length_mm", L.nesting.strip_length_mm}}},
          {"density", L.nesting.density},
          {"waste", 1.0 - L.nesting.density},
          {"valid", L.nesting.valid},
          {"spacing_mm", L.problem.spacing_mm},
          {"margin_mm", L.problem.margin_mm},
          {"patches", L.outlines.size()},
          {"parts", parts}};
}

}  // namespace

struct ProjectsApi::Impl {
  Controller& controller;
  const Spool& spool;
  ProjectsOptions options;
  std::mutex mu;  // guards `open` and the creation of ids
  std::map<std::string, std::shared_ptr<ProjectState>> open;

  Impl(Controller& c, const Spool& s, ProjectsOptions o) : controller(c), spool(s), options(std::move(o)) {}

  // Loads the mesh and segments (cold) a project whose dir, project and meta are set.
  void start(ProjectState& s) {
    LoadOptions lo;
    lo.size_mm = s.project.size_mm;
    if (!s.project.unit.empty()) lo.unit = parse_length_unit(s.project.unit);
    s.mesh = load_mesh(resolve_mesh_path(s.project, s.dir / "project.json"), lo).mesh;
    if (s.mesh.faces.empty()) throw UserError(s.project.mesh_file, 0, "the mesh has no faces");
    s.session = std::make_unique<SegmentSession>(s.mesh);
    const Project p = s.project;
    resegment(s, p);
    s.revision = 1;
  }

  void save(const ProjectState& s) {
    save_project(s.project, s.dir / "project.json");
    const json meta = {{"id", s.id}, {"name", s.name}, {"model", s.model}, {"created_ms", s.created_ms}};
    write_file_atomically(s.dir / "meta.json", meta.dump(2) + "\n");
  }

  std::shared_ptr<ProjectState> get(const std::string& id) {
    if (!safe_id(id)) throw Refused{400, "bad_request", "a project id is lower-case letters, digits and '-'", json::object()};
    std::lock_guard lock(mu);
    if (auto it = open.find(id); it != open.end()) return it->second;
    const fs::path dir = options.root / id;
    std::error_code ec;
    if (!fs::exists(dir / "project.json", ec)) throw Refused{404, "not_found", "no project '" + id + "'", json::object()};
    auto s = std::make_shared<ProjectState>();
    s->id = id;
    s->dir = dir;
    try {
      const json meta = json::parse(read_file_bytes(dir / "meta.json"));
      s->name = meta.value("name", id);
      s->model = meta.value("model", "");
      s->created_ms = meta.value("created_ms", std::int64_t{0});
      s->project = load_project(dir / "project.json");
      start(*s);
    } catch (const std::exception& e) {
      throw Refused{500, "project_unreadable", "project '" + id + "': " + e.what(), json::object()};
    }
    open[id] = s;
    return s;
  }

  std::string next_id() {
    std::error_code ec;
    long best = 0;
    if (fs::exists(options.root, ec))
      for (const auto& e : fs::directory_iterator(options.root, ec)) {
        const std::string n = e.path().filename().string();
        if (!n.empty() && std::all_of(n.begin(), n.end(), [](char c) { return c >= '0' && c <= '9'; }) && n.size() < 12)
          best = std::max(best, std::stol(n));
      }
    for (const auto& [k, v] : open) {
      (void)v;
      if (std::all_of(k.begin(), k.end(), [](char c) { return c >= '0' && c <= '9'; })) best = std::max(best, std::stol(k));
    }
    return std::to_string(best + 1);
  }

  json create(const json& b) {
    only_fields(b, "", {"name", "model", "file", "size_mm", "unit", "up", "material"});
    const bool has_file = b.contains("file"), has_model = b.contains("model");
    if (has_file == has_model) refuse("file", "give either 'file' ({\"name\", \"content\" | \"content_base64\"}) or 'model' (a bundled model name)");
    Project p;
    std::string file_name, bytes, model;
    if (has_model) {
      model = string_field(b, "model", "");
      if (!safe_id(model)) refuse("model", "a bundled model name (lower-case letters, digits, '-')");
      fs::path found;
      std::error_code ec;
      for (const char* ext : {".obj", ".stl", ".off", ".ply", ".3mf"})
        if (found.empty() && !options.models_dir.empty() && fs::exists(options.models_dir / (model + ext), ec)) found = options.models_dir / (model + ext);
      if (found.empty()) throw Refused{404, "unknown_model", "no bundled model '" + model + "' in " + options.models_dir.string(), json::object()};
      file_name = "mesh" + found.extension().string();
      bytes = read_file_bytes(found);
      p.size_mm = options.model_size_mm;
    } else {
      const json& f = b["file"];
      if (!f.is_object() || !f.contains("name") || !f["name"].is_string())
        refuse("file", "{\"name\": FILE, \"content\": TEXT} or {\"name\", \"content_base64\"}");
      only_fields(f, "file", {"name", "content", "content_base64"});
      const std::string name = f["name"].get<std::string>();
      if (!is_safe_upload_name(name)) throw Refused{400, "bad_file_name", "field 'file.name': '" + name + "' is not a plain file name", json::object()};
      const std::string ext = fs::path(name).extension().string();
      static const std::set<std::string> exts = {".obj", ".stl", ".off", ".ply", ".3mf", ".OBJ", ".STL", ".OFF", ".PLY", ".3MF"};
      if (!exts.count(ext)) refuse("file.name", "a mesh file (.obj, .stl, .off, .ply, .3mf)");
      if (f.contains("content") && f["content"].is_string()) bytes = f["content"].get<std::string>();
      else if (f.contains("content_base64") && f["content_base64"].is_string()) {
        if (!decode_base64(f["content_base64"].get<std::string>(), bytes)) refuse("file.content_base64", "not base64");
      } else {
        refuse("file", "needs 'content' (text) or 'content_base64'");
      }
      std::string lower = ext;
      for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      file_name = "mesh" + lower;
      model = name;
    }
    if (b.contains("size_mm")) p.size_mm = number(b, "size_mm", "", 1e-3, 1e5, "the largest extent in mm, > 0");
    if (b.contains("unit")) {
      p.unit = string_field(b, "unit", "");
      if (!parse_length_unit(p.unit)) refuse("unit", "mm, cm, m or inch");
    }
    if (b.contains("up")) {
      p.up = string_field(b, "up", "");
      if (!parse_up_direction(p.up)) refuse("up", "+x, -x, +y, -y, +z or -z");
    }
    if (b.contains("material")) {
      p.material = string_field(b, "material", "");
      const auto names = material_names();
      if (std::find(names.begin(), names.end(), p.material) == names.end()) refuse("material", "'" + p.material + "' is not a material preset");
    }
    p.mesh_file = file_name;

    auto s = std::make_shared<ProjectState>();
    {
      std::lock_guard lock(mu);
      s->id = next_id();
      s->dir = options.root / s->id;
      fs::create_directories(s->dir);
      open[s->id] = s;  // reserves the id
    }
    std::lock_guard lock(s->mu);
    s->name = b.contains("name") && b["name"].is_string() ? b["name"].get<std::string>() : (has_model ? model : fs::path(model).stem().string());
    s->model = model;
    s->created_ms = now_ms();
    s->project = p;
    try {
      write_file_atomically(s->dir / file_name, bytes);
      start(*s);
      save(*s);
    } catch (...) {
      std::lock_guard l2(mu);
      open.erase(s->id);
      std::error_code ec;
      fs::remove_all(s->dir, ec);
      try {
        throw;
      } catch (const UserError& e) {
        throw Refused{400, "bad_mesh", std::string("field '") + (has_model ? "model" : "file") + "': " + e.what(), json::object()};
      }
    }
    return project_json(*s);
  }

  json list() {
    json out = json::array();
    std::error_code ec;
    std::vector<std::pair<long, json>> rows;
    if (fs::exists(options.root, ec))
      for (const auto& e : fs::directory_iterator(options.root, ec)) {
        if (!fs::exists(e.path() / "meta.json", ec)) continue;
        try {
          json m = json::parse(read_file_bytes(e.path() / "meta.json"));
          const std::string id = m.value("id", "");
          rows.push_back({std::all_of(id.begin(), id.end(), ::isdigit) && !id.empty() && id.size() < 12 ? std::stol(id) : 0, m});
        } catch (const std::exception&) {
        }
      }
    std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (auto& r : rows) out.push_back(r.second);
    return out;
  }

  // The change of one POST edits request: every edit applied to a copy, then one run.
  json edit(ProjectState& s, const json& b) {
    Project p = s.project;
    if (b.contains("edits")) {
      only_fields(b, "", {"edits"});
      if (!b["edits"].is_array() || b["edits"].empty()) refuse("edits", "a non-empty array of edits");
      for (std::size_t i = 0; i < b["edits"].size(); ++i) apply_edit(p, b["edits"][i], "edits[" + std::to_string(i) + "]", s);
    } else {
      apply_edit(p, b, "", s);
    }
    Project before = s.project;
    resegment(s, p);
    s.undo.push_back(std::move(before));
    if (s.undo.size() > options.max_history) s.undo.erase(s.undo.begin());
    s.redo.clear();
    save(s);
    return charts_json(s);
  }

  json step(ProjectState& s, bool undo) {
    auto& from = undo ? s.undo : s.redo;
    auto& to = undo ? s.redo : s.undo;
    if (from.empty()) throw Refused{409, "conflict", undo ? "nothing to undo" : "nothing to redo", json::object()};
    Project p = from.back();
    Project cur = s.project;
    resegment(s, p);
    from.pop_back();
    to.push_back(std::move(cur));
    save(s);
    return charts_json(s);
  }

  LayoutState& layout(ProjectState& s) {
    if (!s.layout || s.layout->revision != s.revision) make_layout(s, options.nest_seconds, s.layout ? s.layout->sheet_width_mm : 500);
    return *s.layout;
  }

  json move(ProjectState& s, const json& b) {
    only_fields(b, "", {"index", "dx_mm", "dy_mm", "rotate_deg", "check"});
    if (b.contains("check") && !b["check"].is_boolean()) refuse("check", "true (only check the move) or false");
    const bool check_only = b.value("check", false);
    LayoutState& L = layout(s);
    const std::size_t i = index_field(b, "index", "", L.nesting.layout.placements.size(), "a placed part");
    const double dx = number_or(b, "dx_mm", "", -1e6, 1e6, "a distance in mm", 0);
    const double dy = number_or(b, "dy_mm", "", -1e6, 1e6, "a distance in mm", 0);
    const double dr = number_or(b, "rotate_deg", "", -3600, 3600, "an angle in degrees (counter-clockwise)", 0);
    const nest::Placement& old = L.nesting.layout.placements[i];
    const nest::Point c = item_centre(L.problem.items[old.item].shape);
    auto mc = [&](double deg) {
      nest::Point q{old.mirrored ? -c.x : c.x, c.y};
      return rotate(q, deg);
    };
    double rot = std::fmod(old.rotation_deg + dr, 360.0);
    if (rot < 0) rot += 360;
    if (std::abs(rot - 360) < 1e-9) rot = 0;
    const nest::Point c_old = mc(old.rotation_deg), c_new = mc(rot);
    const nest::Point t{old.translation.x + c_old.x + dx - c_new.x, old.translation.y + c_old.y + dy - c_new.y};
    nest::EditResult er;
    try {
      er = nest::move_part(L.problem, L.nesting, i, t, rot);
    } catch (const UserError& e) {
      throw Refused{400, "bad_request", std::string("field 'rotate_deg': ") + e.what(), json::object()};
    }
    if (!er.accepted || check_only) {
      if (er.accepted) return {{"ok", true}, {"overlapping", json::array()}, {"outside", false}};
      nest::Layout cand = L.nesting.layout;
      cand.placements[i].translation = t;
      cand.placements[i].rotation_deg = rot;
      json overlapping = json::array();
      for (std::size_t j = 0; j < cand.placements.size(); ++j) {
        if (j == i) continue;
        nest::Layout two;
        two.placements = {cand.placements[i], cand.placements[j]};
        if (nest::check_layout(L.problem, two).overlaps > 0) overlapping.push_back(j);
      }
      nest::Layout one;
      one.placements = {cand.placements[i]};
      const bool outside = nest::check_layout(L.problem, one).outside > 0;
      if (check_only) return {{"ok", false}, {"overlapping", overlapping}, {"outside", outside}, {"problems", er.problems}};
      throw Refused{409, overlapping.empty() ? "outside" : "overlap",
                    overlapping.empty() ? "the part would leave the sheet (margin " + std::to_string(L.problem.margin_mm) + " mm)"
                                        : "the part would overlap " + std::to_string(overlapping.size()) + " other part(s)",
                    {{"overlapping", overlapping}, {"outside", outside}, {"problems", er.problems}}};
    }
    L.nesting = std::move(er.result);
    return layout_json(s);
  }

  struct PrintRequest {
    OffsetOptions off;
    EtchOptions etch;
    double simplify_faces = 0;
    std::vector<std::uint32_t> chart_of_face;
    std::string up;
    std::uint64_t revision = 0;
  };

  // Checks the options and starts the print on the project's thread → 202.
  json start_print(ProjectState& s, const json& b) {
    only_fields(b, "", {"offset_mm", "simplify_faces", "groove_width_mm", "groove_depth_mm", "voxel_mm"});
    if (s.print.value("state", "") == "running") throw Refused{409, "conflict", "a print of this project is being made", json::object()};
    const Material m = project_material(s.project);
    PrintRequest q;
    q.off.thickness_mm = number_or(b, "offset_mm", "", 0.01, 50, "the offset (material thickness) in mm, 0.01..50", m.thickness_mm);
    q.off.voxel_mm = number_or(b, "voxel_mm", "", 0, 50, "the offset grid spacing in mm (0 = automatic)", 0);
    q.simplify_faces = number_or(b, "simplify_faces", "", 0, 1e7, "a face count (0 = no simplification)", 0);
    q.etch.width_mm = number_or(b, "groove_width_mm", "", 0.05, 20, "the groove width in mm, > 0", 0.8);
    q.etch.depth_mm = number_or(b, "groove_depth_mm", "", 0, 20, "the groove depth in mm (0 = no grooves)", 0.6);
    q.chart_of_face = s.seg.chart_of_face;
    q.up = s.project.up.empty() ? "+z" : s.project.up;
    q.revision = s.revision;
    if (s.print_thread.joinable()) s.print_thread.join();  // the previous one has ended
    s.print_cancel = false;
    s.print = {{"state", "running"}, {"stage", "offset"}, {"fraction", 0.0}, {"revision", s.revision}, {"started_ms", now_ms()}};
    ProjectState* ps = &s;  // the thread is joined before the state goes
    s.print_thread = std::thread([ps, q = std::move(q)]() mutable { run_print(*ps, std::move(q)); });
    return s.print;
  }

  // The print itself (off the lock): offset, simplification, grooves, written standing up.
  static void run_print(ProjectState& s, PrintRequest q) {
    const auto t0 = std::chrono::steady_clock::now();
    ProgressFn progress = [&s](std::string_view stage, double f) {
      std::lock_guard lock(s.mu);
      s.print["stage"] = std::string(stage);
      s.print["fraction"] = f;
      return !s.print_cancel.load();
    };
    json out;
    std::vector<std::string> diag;
    try {
      q.off.progress = progress;
      OffsetResult o = inward_offset(s.mesh, q.off);
      for (const auto& d : o.diagnostics) diag.push_back(d);
      out["offset_faces"] = o.mesh.num_faces();
      out["offset_ok"] = o.ok();
      Mesh printed = o.mesh;
      if (q.simplify_faces >= 4 && q.simplify_faces < static_cast<double>(printed.num_faces())) {
        progress("simplify", 0);
        SimplifyOptions so;
        so.target_faces = static_cast<std::size_t>(q.simplify_faces);
        so.check_self_intersections = false;
        so.progress = progress;
        const SimplifyResult sr = simplify(printed, so);
        printed = sr.mesh;
        out["simplified_faces"] = printed.num_faces();
        out["simplify_error_mm"] = sr.estimated_error_mm;
      }
      out["grooves"] = nullptr;
      if (q.etch.depth_mm > 0 && o.ok()) {
        SeamTransferOptions st;
        st.offset_mm = q.off.thickness_mm;
        st.progress = progress;
        const SeamTransferResult seams = transfer_seams(s.mesh, chart_seams(s.mesh, q.chart_of_face), printed, st);
        q.etch.progress = progress;
        EtchResult er = etch_grooves(printed, seams.seams, q.etch);
        for (const auto& d : er.diagnostics) diag.push_back(d);
        if (er.ok()) {
          printed = er.mesh;
          out["grooves"] = {{"width_mm", q.etch.width_mm}, {"depth_mm", q.etch.depth_mm}, {"seam_length_mm", er.seam_length_mm}};
        } else {
          diag.push_back("the etched print failed its check: written without grooves");
        }
      }
      if (printed.faces.empty()) throw UserError("print", 0, "the offset left no surface (offset too thick for the model?)");
      const Mesh standing = stand_up(printed, parse_up_direction(q.up).value());
      save_mesh(standing, s.dir / "print.stl");
      save_mesh(standing, s.dir / "print.3mf");
      out["state"] = "done";
      out["faces"] = standing.num_faces();
      out["offset_mm"] = q.off.thickness_mm;
      out["files"] = {"print.stl", "print.3mf"};
      out["diagnostics"] = diag;
      out["ms"] = ms_since(t0);
      out["revision"] = q.revision;
    } catch (const Cancelled&) {
      out = {{"state", "failed"}, {"error", "cancelled"}, {"revision", q.revision}};
    } catch (const std::exception& e) {
      out = {{"state", "failed"}, {"error", e.what()}, {"revision", q.revision}};
    }
    std::lock_guard lock(s.mu);
    s.print = out;
  }

  std::string layout_svg(ProjectState& s) {
    LayoutState& L = layout(s);
    return write_svg(nested_layout(L.outlines, L.nesting, L.sheet_width_mm).drawing);
  }

  json send(ProjectState& s, const json& b) {
    only_fields(b, "", {"kind", "device", "options"});
    const std::string kind = string_field(b, "kind", "");
    if (kind != "cut" && kind != "print") refuse("kind", "cut or print");
    Job job;
    job.kind = kind == "cut" ? JobKind::Cut : JobKind::Print;
    job.device = string_field(b, "device", "");
    if (b.contains("options")) {
      if (!b["options"].is_object()) refuse("options", "an object");
      job.options = b["options"];
    }
    if (const OpResult c = controller.check(job, true); !c.ok()) throw Refused{c.http, c.code, c.message, json::object()};
    std::string name, bytes;
    if (kind == "cut") {
      name = "layout.svg";
      bytes = layout_svg(s);
    } else {
      std::error_code ec;
      if (!fs::exists(s.dir / "print.stl", ec)) throw Refused{409, "no_print", "make the print first (POST .../print)", json::object()};
      name = "print.stl";
      bytes = read_file_bytes(s.dir / "print.stl");
    }
    job.input = spool.put(name, bytes);
    OpResult r = controller.submit(job);
    if (!r.ok()) throw Refused{r.http, r.code, r.message, json::object()};
    return to_json(r.job);
  }
};

ProjectsApi::ProjectsApi(Controller& controller, const Spool& spool, ProjectsOptions options)
    : impl_(std::make_unique<Impl>(controller, spool, std::move(options))) {}

ProjectsApi::~ProjectsApi() = default;

void ProjectsApi::register_routes(httplib::Server& srv) {
  Impl& I = *impl_;
  using Req = httplib::Request;
  using Res = httplib::Response;
  // Runs a handler, mapping Refused to its status and other faults to 500.
  auto guard = [](Res& res, auto&& fn) {
    try {
      fn();
    } catch (const Refused& r) {
      reply_error(res, r.status, r.code, r.message, r.extra);
    } catch (const UserError& e) {
      reply_error(res, 400, "bad_request", e.what());
    } catch (const std::exception& e) {
      reply_error(res, 500, "internal", e.what());
    }
  };
  // A handler on one project, under its lock.
  auto on_project = [&I, guard](auto fn) {
    return [&I, guard, fn](const Req& req, Res& res) {
      guard(res, [&] {
        auto s = I.get(req.matches[1]);
        std::lock_guard lock(s->mu);
        fn(*s, req, res);
      });
    };
  };

  srv.Get("/api/v1/materials", [guard](const Req&, Res& res) {
    guard(res, [&] {
      json out = json::array();
      for (const std::string& n : material_names()) {
        const Material m = find_material(n);
        out.push_back({{"name", n}, {"dev_tolerance", m.dev_tolerance}, {"thickness_mm", m.thickness_mm}, {"stretch_limit", m.stretch_limit}});
      }
      reply(res, 200, {{"materials", out}});
    });
  });
  srv.Get("/api/v1/projects", [&I, guard](const Req&, Res& res) { guard(res, [&] { reply(res, 200, {{"projects", I.list()}}); }); });
  srv.Post("/api/v1/projects", [&I, guard](const Req& req, Res& res) { guard(res, [&] { reply(res, 201, I.create(parse_body(req))); }); });
  srv.Get(R"(/api/v1/projects/([^/]+))", on_project([](ProjectState& s, const Req&, Res& res) { reply(res, 200, project_json(s)); }));
  srv.Get(R"(/api/v1/projects/([^/]+)/mesh)", on_project([](ProjectState& s, const Req& req, Res& res) {
    const std::string fmt = req.has_param("format") ? req.get_param_value("format") : "json";
    if (fmt == "binary") {
      // "CVM1", u32 vertices, u32 faces, f32 xyz per vertex, u32 abc per face (little endian).
      std::string out = "CVM1";
      auto u32 = [&](std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
      u32(static_cast<std::uint32_t>(s.mesh.num_vertices()));
      u32(static_cast<std::uint32_t>(s.mesh.num_faces()));
      for (const Vec3& v : s.mesh.vertices)
        for (double c : {v.x, v.y, v.z}) {
          const float f = static_cast<float>(c);
          out.append(reinterpret_cast<const char*>(&f), 4);
        }
      for (const Triangle& t : s.mesh.faces)
        for (VertexIndex i : t) u32(static_cast<std::uint32_t>(i));
      res.set_content(out, "application/octet-stream");
      return;
    }
    if (fmt != "json") throw Refused{400, "bad_request", "parameter 'format': json or binary", json::object()};
    json pos = json::array(), idx = json::array();
    for (const Vec3& v : s.mesh.vertices) pos.push_back(v.x), pos.push_back(v.y), pos.push_back(v.z);
    for (const Triangle& t : s.mesh.faces) idx.push_back(t[0]), idx.push_back(t[1]), idx.push_back(t[2]);
    json j = charts_json(s);
    j["positions"] = pos;
    j["indices"] = idx;
    j["up"] = s.project.up.empty() ? "+z" : s.project.up;
    reply(res, 200, j);
  }));
  srv.Get(R"(/api/v1/projects/([^/]+)/charts)", on_project([](ProjectState& s, const Req&, Res& res) { reply(res, 200, charts_json(s)); }));
  srv.Post(R"(/api/v1/projects/([^/]+)/edits)", on_project([&I](ProjectState& s, const Req& req, Res& res) { reply(res, 200, I.edit(s, parse_body(req))); }));
  srv.Post(R"(/api/v1/projects/([^/]+)/(undo|redo))", on_project([&I](ProjectState& s, const Req& req, Res& res) {
    reply(res, 200, I.step(s, req.matches[2] == "undo"));
  }));
  srv.Get(R"(/api/v1/projects/([^/]+)/layout)", on_project([&I](ProjectState& s, const Req& req, Res& res) {
    if (req.has_param("sheet_width_mm")) {
      char* end = nullptr;
      const std::string v = req.get_param_value("sheet_width_mm");
      const double w = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end || !(w >= 60 && w <= 5000)) throw Refused{400, "bad_request", "parameter 'sheet_width_mm': 60..5000 mm", json::object()};
      if (!s.layout || s.layout->sheet_width_mm != w || s.layout->revision != s.revision) make_layout(s, I.options.nest_seconds, w);
    }
    I.layout(s);
    reply(res, 200, layout_json(s));
  }));
  srv.Post(R"(/api/v1/projects/([^/]+)/layout/move)", on_project([&I](ProjectState& s, const Req& req, Res& res) { reply(res, 200, I.move(s, parse_body(req))); }));
  srv.Post(R"(/api/v1/projects/([^/]+)/layout/nest)", on_project([&I](ProjectState& s, const Req& req, Res& res) {
    const json b = parse_body(req);
    only_fields(b, "", {"seconds", "sheet_width_mm"});
    const double secs = number_or(b, "seconds", "", 0, 60, "the nesting time budget in s, 0..60 (0 = bottom-left fill only)", 2);
    const double w = number_or(b, "sheet_width_mm", "", 60, 5000, "the roll width in mm, 60..5000", s.layout ? s.layout->sheet_width_mm : 500);
    make_layout(s, secs, w);
    reply(res, 200, layout_json(s));
  }));
  srv.Get(R"(/api/v1/projects/([^/]+)/layout\.svg)", on_project([&I](ProjectState& s, const Req&, Res& res) {
    res.set_content(I.layout_svg(s), "image/svg+xml");
  }));
  srv.Get(R"(/api/v1/projects/([^/]+)/guide)", on_project([&I](ProjectState& s, const Req&, Res& res) {
    LayoutState& L = I.layout(s);
    const Guide g = make_guide(s.mesh, L.flat);
    json steps = json::array();
    for (const AssemblyStep& st : g.steps) {
      const Patch& p = L.flat.patches[static_cast<std::size_t>(st.patch)];
      const std::size_t c = p.source_chart >= 0 ? static_cast<std::size_t>(p.source_chart) : 0;
      steps.push_back({{"patch", st.patch}, {"chart", p.source_chart}, {"colour", c < s.colours.size() ? hex_colour(s.colours[c]) : "#999999"}});
    }
    reply(res, 200, {{"seconds_per_patch", GltfGuideOptions{}.seconds_per_patch}, {"steps", steps}, {"patches", L.flat.patches.size()}, {"revision", L.revision}});
  }));
  srv.Get(R"(/api/v1/projects/([^/]+)/guide\.glb)", on_project([&I](ProjectState& s, const Req& req, Res& res) {
    LayoutState& L = I.layout(s);
    const Guide g = make_guide(s.mesh, L.flat);
    GltfGuideOptions go;
    go.include_model = req.has_param("model") && req.get_param_value("model") == "1";
    const std::string glb = write_guide_glb(s.mesh, L.flat, g, go);
    write_file_atomically(s.dir / "guide.glb", glb);
    res.set_content(glb, "model/gltf-binary");
  }));
  srv.Post(R"(/api/v1/projects/([^/]+)/print)", on_project([&I](ProjectState& s, const Req& req, Res& res) { reply(res, 202, I.start_print(s, parse_body(req))); }));
  srv.Get(R"(/api/v1/projects/([^/]+)/print)", on_project([](ProjectState& s, const Req&, Res& res) { reply(res, 200, s.print); }));
  srv.Get(R"(/api/v1/projects/([^/]+)/files/([^/]+))", on_project([](ProjectState& s, const Req& req, Res& res) {
    const std::string name = req.matches[2];
    static const std::set<std::string> allowed = {"print.stl", "print.3mf", "guide.glb", "project.json"};
    std::error_code ec;
    if (!allowed.count(name) || !fs::exists(s.dir / name, ec))
      throw Refused{404, "not_found", "project " + s.id + " has no file '" + name + "' (print.stl and print.3mf after POST print)", json::object()};
    res.set_header("Content-Disposition", "attachment; filename=\"" + name + "\"");
    res.set_content(read_file_bytes(s.dir / name), "application/octet-stream");
  }));
  srv.Post(R"(/api/v1/projects/([^/]+)/send)", on_project([&I](ProjectState& s, const Req& req, Res& res) { reply(res, 201, I.send(s, parse_body(req))); }));

  std::error_code ec;
  if (!I.options.web_dir.empty() && fs::exists(I.options.web_dir / "index.html", ec)) srv.set_mount_point("/", I.options.web_dir.string());
}

}  // namespace coverit::jobs
