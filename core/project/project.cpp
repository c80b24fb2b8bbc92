#include "core/project/project.hpp"
#include "core/print/stand_up.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/error.hpp"
#include "core/common/json_integer.hpp"
#include "core/mesh/mesh_io.hpp"

namespace coverit {

using nlohmann::json;

namespace {

json vec(const Vec3& v) { return json::array({v.x, v.y, v.z}); }

std::string to_string(VisibilityMode v) {
  switch (v) {
    case VisibilityMode::Off: return "off";
    case VisibilityMode::Planes: return "planes";
    case VisibilityMode::AmbientOcclusion: return "ambient_occlusion";
  }
  return "off";
}

/// Strict reading with the field path in every error.
class Reader {
public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw UserError(file_, 0, path + ": " + what);
  }
  const json& object(const json& j, const std::string& path, std::initializer_list<const char*> allowed) const {
    if (!j.is_object()) fail(path, "must be an object");
    for (auto it = j.begin(); it != j.end(); ++it)
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return it.key() == a; }))
        fail(path.empty() ? it.key() : path + "." + it.key(), "unknown field");
    return j;
  }
  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "must be a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "must be finite");
    return v;
  }
  int integer(const json& j, const std::string& path) const {
    if (!j.is_number_integer()) fail(path, "must be an integer");
    if (!json_integer_in(j, std::numeric_limits<int>::min(), std::numeric_limits<int>::max())) fail(path, "out of range");
    return j.get<int>();
  }
  bool boolean(const json& j, const std::string& path) const {
    if (!j.is_boolean()) fail(path, "must be true or false");
    return j.get<bool>();
  }
  std::string string(const json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, "must be a string");
    return j.get<std::string>();
  }
  Vec3 point(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3) fail(path, "must be [x, y, z]");
    return {number(j[0], path + "[0]"), number(j[1], path + "[1]"), number(j[2], path + "[2]")};
  }
  const json& array(const json& j, const std::string& path) const {
    if (!j.is_array()) fail(path, "must be an array");
    return j;
  }

private:
  std::string file_;
};

std::size_t line_of(std::string_view text, std::size_t byte) {
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + std::min(byte, text.size()), '\n'));
}

}  // namespace

SegmentOptions segment_options_for(const Material& m, SegmentOptions base) {
  base.dev_tolerance = m.dev_tolerance;
  // Half of what the material forgives goes to the chart budget under plain LSCM; the
  // rest is left for the pipeline (ARAP, seam allowance, sewing).
  // Plain LSCM of a chart may stretch a little more than the material forgives: the
  // flattening's ARAP refinement takes it below (felt: 1.02 → charts up to 1.025).
  base.max_chart_stretch = 1.0 + 1.25 * std::max(0.0, m.stretch_limit - 1.0);
  return base;
}

std::string project_to_json(const Project& p) {
  json j;
  j["version"] = 1;
  json mesh{{"file", p.mesh_file}};
  if (p.size_mm) mesh["size_mm"] = *p.size_mm;
  if (!p.unit.empty()) mesh["unit"] = p.unit;
  if (!p.up.empty()) mesh["up"] = p.up;
  j["mesh"] = mesh;
  j["material"] = p.material;
  json ov = json::object();
  const MaterialOverrides& o = p.material_overrides;
  if (o.dev_tolerance) ov["dev_tolerance"] = *o.dev_tolerance;
  if (o.stretch_limit) ov["stretch_limit"] = *o.stretch_limit;
  if (o.thickness_mm) ov["thickness_mm"] = *o.thickness_mm;
  if (o.grain) ov["grain"] = to_string(*o.grain);
  if (o.one_sided) ov["one_sided"] = *o.one_sided;
  j["material_overrides"] = ov;
  json seg;
  json seeds = json::array();
  for (const SeedPoint& s : p.constraints.seeds) seeds.push_back(vec(s.point_mm));
  seg["seeds"] = seeds;
  json seams = json::array();
  for (const SeamPolyline& s : p.constraints.seams) {
    json pl = json::array();
    for (const Vec3& q : s.points_mm) pl.push_back(vec(q));
    seams.push_back(pl);
  }
  seg["seams"] = seams;
  json sm = json::array();
  for (const SmoothingRegion& r : p.constraints.smoothing) sm.push_back({{"centre", vec(r.centre_mm)}, {"radius_mm", r.radius_mm}});
  seg["smoothing"] = sm;
  json planes = json::array();
  for (const VisibilityPlane& pl : p.constraints.planes) planes.push_back({{"normal", vec(pl.normal)}});
  seg["planes"] = planes;
  const SegmentOptions& s = p.segment;
  seg["visibility"] = to_string(s.visibility);
  seg["weights"] = {{"dev", s.weight_dev},
                    {"compactness", s.weight_compactness},
                    {"smoothness", s.weight_smoothness},
                    {"visibility", s.weight_visibility}};
  seg["options"] = {{"smoothing_region_factor", s.smoothing_region_factor},
                    {"feature_angle_deg", s.feature_angle_deg},
                    {"initial_seeds", s.initial_seeds},
                    {"max_lloyd_iterations", s.max_lloyd_iterations},
                    {"lloyd_min_change", s.lloyd_min_change},
                    {"refit_growth_factor", s.refit_growth_factor},
                    {"merge", s.merge},
                    {"boundary_smoothing_passes", s.boundary_smoothing_passes},
                    {"min_chart_area_mm2", s.min_chart_area_mm2},
                    {"min_chart_area_fraction", s.min_chart_area_fraction},
                    {"max_disk_repairs", s.max_disk_repairs}};
  j["segment"] = seg;
  return j.dump(2) + "\n";
}

Project project_from_json(std::string_view text, const std::string& file) {
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    throw UserError(file, line_of(text, e.byte), std::string("malformed JSON: ") + e.what());
  } catch (const json::exception& e) {  // out_of_range: a number no double holds (1e400)
    throw UserError(file, 0, std::string("malformed JSON: ") + e.what());
  }
  const Reader r(file);
  r.object(j, "", {"version", "mesh", "material", "material_overrides", "segment"});
  Project p;
  if (j.contains("version") && r.integer(j["version"], "version") != 1) r.fail("version", "must be 1");
  if (!j.contains("mesh")) r.fail("mesh", "is missing");
  const json& mesh = r.object(j["mesh"], "mesh", {"file", "size_mm", "unit", "up"});
  if (!mesh.contains("file")) r.fail("mesh.file", "is missing");
  p.mesh_file = r.string(mesh["file"], "mesh.file");
  if (mesh.contains("size_mm")) {
    p.size_mm = r.number(mesh["size_mm"], "mesh.size_mm");
    if (!(*p.size_mm > 0)) r.fail("mesh.size_mm", "must be > 0");
  }
  if (mesh.contains("unit")) {
    p.unit = r.string(mesh["unit"], "mesh.unit");
    if (!parse_length_unit(p.unit)) r.fail("mesh.unit", "'" + p.unit + "' is not mm, cm, m or inch");
  }
  if (mesh.contains("up")) {
    p.up = r.string(mesh["up"], "mesh.up");
    if (!parse_up_direction(p.up)) r.fail("mesh.up", "'" + p.up + "' is not +x, -x, +y, -y, +z or -z");
  }
  if (j.contains("material")) p.material = r.string(j["material"], "material");
  if (j.contains("material_overrides")) {
    const json& o = r.object(j["material_overrides"], "material_overrides",
                             {"dev_tolerance", "stretch_limit", "thickness_mm", "grain", "one_sided"});
    MaterialOverrides& mo = p.material_overrides;
    if (o.contains("dev_tolerance")) mo.dev_tolerance = r.number(o["dev_tolerance"], "material_overrides.dev_tolerance");
    if (o.contains("stretch_limit")) mo.stretch_limit = r.number(o["stretch_limit"], "material_overrides.stretch_limit");
    if (o.contains("thickness_mm")) mo.thickness_mm = r.number(o["thickness_mm"], "material_overrides.thickness_mm");
    if (o.contains("grain")) {
      const std::string g = r.string(o["grain"], "material_overrides.grain");
      mo.grain = parse_grain(g);
      if (!mo.grain) r.fail("material_overrides.grain", "'" + g + "' is not none, lengthwise or nap");
    }
    if (o.contains("one_sided")) mo.one_sided = r.boolean(o["one_sided"], "material_overrides.one_sided");
    apply_overrides(Material{}, mo, file + ": material_overrides");
  }
  if (j.contains("segment")) {
    const json& s = r.object(j["segment"], "segment",
                             {"seeds", "seams", "smoothing", "planes", "visibility", "weights", "options"});
    if (s.contains("seeds")) {
      const json& a = r.array(s["seeds"], "segment.seeds");
      for (std::size_t i = 0; i < a.size(); ++i)
        p.constraints.seeds.push_back({r.point(a[i], "segment.seeds[" + std::to_string(i) + "]")});
    }
    if (s.contains("seams")) {
      const json& a = r.array(s["seams"], "segment.seams");
      for (std::size_t i = 0; i < a.size(); ++i) {
        const std::string path = "segment.seams[" + std::to_string(i) + "]";
        const json& pl = r.array(a[i], path);
        if (pl.size() < 2) r.fail(path, "needs at least two points");
        SeamPolyline seam;
        for (std::size_t k = 0; k < pl.size(); ++k) seam.points_mm.push_back(r.point(pl[k], path + "[" + std::to_string(k) + "]"));
        p.constraints.seams.push_back(std::move(seam));
      }
    }
    if (s.contains("smoothing")) {
      const json& a = r.array(s["smoothing"], "segment.smoothing");
      for (std::size_t i = 0; i < a.size(); ++i) {
        const std::string path = "segment.smoothing[" + std::to_string(i) + "]";
        const json& o = r.object(a[i], path, {"centre", "radius_mm"});
        if (!o.contains("centre") || !o.contains("radius_mm")) r.fail(path, "needs centre and radius_mm");
        SmoothingRegion reg{r.point(o["centre"], path + ".centre"), r.number(o["radius_mm"], path + ".radius_mm")};
        if (!(reg.radius_mm > 0)) r.fail(path + ".radius_mm", "must be > 0");
        p.constraints.smoothing.push_back(reg);
      }
    }
    if (s.contains("planes")) {
      const json& a = r.array(s["planes"], "segment.planes");
      for (std::size_t i = 0; i < a.size(); ++i) {
        const std::string path = "segment.planes[" + std::to_string(i) + "]";
        const json& o = r.object(a[i], path, {"normal"});
        if (!o.contains("normal")) r.fail(path + ".normal", "is missing");
        const Vec3 n = r.point(o["normal"], path + ".normal");
        if (!(norm(n) > 0)) r.fail(path + ".normal", "must not be zero");
        // A normal saved by us is unit already: kept bit for bit, as renormalising it can
        // move its last digit, and save → load → save must give the same file.
        p.constraints.planes.push_back({std::abs(norm(n) - 1) <= 1e-12 ? n : normalized(n)});
      }
    }
    SegmentOptions& so = p.segment;
    if (s.contains("visibility")) {
      const std::string v = r.string(s["visibility"], "segment.visibility");
      if (v == "off") so.visibility = VisibilityMode::Off;
      else if (v == "planes") so.visibility = VisibilityMode::Planes;
      else if (v == "ambient_occlusion") so.visibility = VisibilityMode::AmbientOcclusion;
      else r.fail("segment.visibility", "'" + v + "' is not off, planes or ambient_occlusion");
    }
    if (s.contains("weights")) {
      const json& w = r.object(s["weights"], "segment.weights", {"dev", "compactness", "smoothness", "visibility"});
      if (w.contains("dev")) so.weight_dev = r.number(w["dev"], "segment.weights.dev");
      if (w.contains("compactness")) so.weight_compactness = r.number(w["compactness"], "segment.weights.compactness");
      if (w.contains("smoothness")) so.weight_smoothness = r.number(w["smoothness"], "segment.weights.smoothness");
      if (w.contains("visibility")) so.weight_visibility = r.number(w["visibility"], "segment.weights.visibility");
    }
    if (s.contains("options")) {
      const json& o = r.object(s["options"], "segment.options",
                               {"smoothing_region_factor", "feature_angle_deg", "initial_seeds", "max_lloyd_iterations",
                                "lloyd_min_change", "refit_growth_factor", "merge", "boundary_smoothing_passes",
                                "min_chart_area_mm2", "min_chart_area_fraction", "max_disk_repairs"});
      auto num = [&](const char* k, double& out) {
        if (o.contains(k)) out = r.number(o[k], std::string("segment.options.") + k);
      };
      auto integer = [&](const char* k, int& out) {
        if (o.contains(k)) out = r.integer(o[k], std::string("segment.options.") + k);
      };
      num("smoothing_region_factor", so.smoothing_region_factor);
      num("feature_angle_deg", so.feature_angle_deg);
      integer("initial_seeds", so.initial_seeds);
      integer("max_lloyd_iterations", so.max_lloyd_iterations);
      num("lloyd_min_change", so.lloyd_min_change);
      num("refit_growth_factor", so.refit_growth_factor);
      if (o.contains("merge")) so.merge = r.boolean(o["merge"], "segment.options.merge");
      integer("boundary_smoothing_passes", so.boundary_smoothing_passes);
      num("min_chart_area_mm2", so.min_chart_area_mm2);
      num("min_chart_area_fraction", so.min_chart_area_fraction);
      integer("max_disk_repairs", so.max_disk_repairs);
    }
    try {
      validate_options(so);
    } catch (const UserError& e) {
      throw UserError(file, 0, std::string("segment: ") + e.what());
    }
  }
  return p;
}

void save_project(const Project& p, const std::filesystem::path& file) {
  write_file_atomically(file, project_to_json(p));
}

Project load_project(const std::filesystem::path& file) {
  return project_from_json(read_file_bytes(file), file.string());
}

std::filesystem::path resolve_mesh_path(const Project& p, const std::filesystem::path& project_file) {
  const std::filesystem::path m(p.mesh_file);
  if (m.is_absolute()) return m;
  return project_file.parent_path() / m;
}

}  // namespace coverit
