#include "core/project/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <unordered_set>

#include "core/common/error.hpp"
#include "core/flatten/charts.hpp"
#include "core/mesh/validate.hpp"
#include "core/print/seams.hpp"

namespace coverit {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void check(const CoverOptions& o) {
  if (!(o.glue_mm >= 0) || !std::isfinite(o.glue_mm)) throw UserError("cover options", 0, "glue_mm must be ≥ 0 mm");
  if (!(o.allowance_mm >= 0) || !std::isfinite(o.allowance_mm))
    throw UserError("cover options", 0, "allowance_mm must be ≥ 0 mm");
  if (!(o.sheet_width_mm > 0) || !std::isfinite(o.sheet_width_mm))
    throw UserError("cover options", 0, "sheet_width_mm must be > 0 mm");
  if (!(o.offset_voxel_mm >= 0)) throw UserError("cover options", 0, "offset_voxel_mm must be ≥ 0 mm");
  if (!(o.groove_width_mm > 0) || !std::isfinite(o.groove_width_mm))
    throw UserError("cover options", 0, "groove_width_mm must be > 0 mm");
  if (!(o.groove_depth_mm >= 0) || !std::isfinite(o.groove_depth_mm))
    throw UserError("cover options", 0, "groove_depth_mm must be ≥ 0 mm (0 = no grooves)");
  if (!(o.nest_seconds >= 0)) throw UserError("cover options", 0, "nest_seconds must be ≥ 0 s");
  if (!(o.spacing_mm >= 0) || !(o.margin_mm >= 0))
    throw UserError("cover options", 0, "spacing_mm and margin_mm must be ≥ 0 mm");
  if (!(o.nest_simplify_mm > 0)) throw UserError("cover options", 0, "nest_simplify_mm must be > 0 mm");
  if (!(o.nest_notch_mm >= 0)) throw UserError("cover options", 0, "nest_notch_mm must be ≥ 0 mm");
  if (o.resegment_rounds < 0 || o.resegment_rounds > 10)
    throw UserError("cover options", 0, "resegment_rounds must be 0 to 10");
}

// Douglas–Peucker on a closed polygon: keeps points farther than tol from the chords.
std::vector<Vec2> simplify_closed(const std::vector<Vec2>& p, double tol) {
  const std::size_t n = p.size();
  if (n < 8) return p;
  // Split at the point farthest from point 0, simplify both open chains.
  std::size_t far = 0;
  double best = -1;
  for (std::size_t i = 1; i < n; ++i) {
    const double d = (p[i] - p[0]).x * (p[i] - p[0]).x + (p[i] - p[0]).y * (p[i] - p[0]).y;
    if (d > best) best = d, far = i;
  }
  std::vector<char> keep(n, 0);
  keep[0] = keep[far] = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, far}, {far, n}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    const Vec2 A = p[a], B = p[b % n];
    const Vec2 ab = B - A;
    const double len = std::sqrt(ab.x * ab.x + ab.y * ab.y);
    double worst = -1;
    std::size_t wi = a;
    for (std::size_t i = a + 1; i < b; ++i) {
      const Vec2 ap = p[i] - A;
      const double d = len > 0 ? std::abs(ab.x * ap.y - ab.y * ap.x) / len : std::sqrt(ap.x * ap.x + ap.y * ap.y);
      if (d > worst) worst = d, wi = i;
    }
    if (worst > tol) {
      keep[wi] = 1;
      stack.push_back({a, wi});
      stack.push_back({wi, b});
    }
  }
  std::vector<Vec2> r;
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) r.push_back(p[i]);
  return r.size() >= 3 ? r : p;
}

// Fills the polygon's notches up to `depth` deep: a reflex corner goes when it is at most
// `depth` from the chord of its neighbours and no other corner lies in the triangle it
// cuts off (then no edge crosses the chord), so the result contains the polygon. Patch
// outlines follow mesh edges; their zigzag notches are too small for any other part,
// and each reflex corner multiplies the convex pieces the nester's no-fit polygons use.
std::vector<Vec2> fill_notches(std::vector<Vec2> p, double depth) {
  if (p.size() < 4 || !(depth > 0)) return p;
  if (polygon_area(p) < 0) std::reverse(p.begin(), p.end());
  auto cross = [](const Vec2& a, const Vec2& b, const Vec2& c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); };
  for (bool changed = true; changed && p.size() > 3;) {
    changed = false;
    for (std::size_t i = 0; i < p.size() && p.size() > 3;) {
      const std::size_t n = p.size();
      const Vec2& a = p[(i + n - 1) % n];
      const Vec2& v = p[i];
      const Vec2& b = p[(i + 1) % n];
      const double turn = cross(a, v, b);
      const double chord = std::hypot(b.x - a.x, b.y - a.y);
      bool fill = turn < 0 && chord > 0 && -turn / chord <= depth;
      for (std::size_t j = 0; fill && j < n; ++j) {
        if (j == i || j == (i + 1) % n || j == (i + n - 1) % n) continue;
        const Vec2& q = p[j];
        // In the closed triangle (a, b, v) (counter-clockwise as v is reflex).
        if (cross(a, b, q) >= 0 && cross(b, v, q) >= 0 && cross(v, a, q) >= 0) fill = false;
      }
      if (fill) {
        p.erase(p.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
      } else {
        ++i;
      }
    }
  }
  return p;
}

// Nests the outlines (and the 50 mm calibration square) on the roll.
void nest_outlines(CoverResult& r, const CoverOptions& o) {
  const nest::Problem pb = nest_problem(r.outlines, r.material, o);
  nest::NestOptions no;
  no.seconds = o.nest_seconds;
  no.progress = o.progress;
  r.nesting = nest::nest(pb, no);
  for (const std::string& d : r.nesting->diagnostics) r.diagnostics.push_back("nest: " + d);
  r.layout = nested_layout(r.outlines, *r.nesting, o.sheet_width_mm);
}

}  // namespace

double polygon_area(const std::vector<Vec2>& p) {
  double a = 0;
  for (std::size_t i = 0, n = p.size(); i < n; ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % n];
    a += u.x * v.y - v.x * u.y;
  }
  return 0.5 * a;
}

nest::Problem nest_problem(const std::vector<PatchOutline>& outlines, const Material& material, const CoverOptions& o) {
  nest::Problem pb;
  pb.name = "patches";
  pb.container.width_mm = o.sheet_width_mm;
  pb.spacing_mm = o.spacing_mm;
  pb.margin_mm = o.margin_mm;
  // Any rotation: quarter turns (continuous rotation multiplies the no-fit polygons the
  // nester computes before its time budget applies).
  nest::Rotations rot = material.any_rotation() ? nest::Rotations::step(90)
                                                 : nest::Rotations::list(material.grain_rotations_deg);
  for (const PatchOutline& q : outlines) {
    // Simplify, then grow by the tolerance: the nested shape contains the cut line.
    const std::vector<Vec2> hull =
        offset_polygon(simplify_closed(fill_notches(q.cut, o.nest_notch_mm), o.nest_simplify_mm), o.nest_simplify_mm);
    nest::Item it;
    it.id = "patch " + std::to_string(q.patch);
    for (const Vec2& v : hull) it.shape.push_back({v.x, v.y});
    it.rotations = rot;
    it.mirror = o.mirror && material.mirror_allowed();
    pb.items.push_back(std::move(it));
  }
  nest::Item square;
  square.id = "calibration square";
  square.shape = {{0, 0}, {50, 0}, {50, 50}, {0, 50}};
  pb.items.push_back(square);
  return pb;
}

GridLayout nested_layout(const std::vector<PatchOutline>& outlines, const nest::NestResult& nesting, double sheet_width_mm) {
  std::vector<PatchTransform> placed;
  for (const nest::Placement& p : nesting.layout.placements) {
    PatchTransform t;
    t.outline = p.item < outlines.size() ? static_cast<int>(p.item) : -1;
    t.rotation_deg = p.rotation_deg;
    t.mirrored = p.mirrored;
    t.translation = {p.translation.x, p.translation.y};
    placed.push_back(t);
  }
  return placed_layout(outlines, placed, nesting.strip_length_mm, sheet_width_mm);
}

CoverResult run_cover(const Mesh& mesh, const Project& project, const CoverOptions& o) {
  check(o);
  CoverResult r;
  r.material = apply_overrides(find_material(project.material), project.material_overrides, "project material");

  // Charts.
  report_progress(o.progress, "segment", 0);
  auto t = std::chrono::steady_clock::now();
  PrepareOptions po;
  po.ambient_occlusion = project.segment.visibility == VisibilityMode::AmbientOcclusion;
  const SegmentContext ctx = prepare_segmentation(mesh, po);
  r.segmentation = segment(ctx, project.constraints, segment_options_for(r.material, project.segment), o.progress);
  r.timings.segment_ms = ms_since(t);

  // Patches.
  report_progress(o.progress, "flatten", 0);
  t = std::chrono::steady_clock::now();
  std::vector<int> face_chart(r.segmentation.chart_of_face.begin(), r.segmentation.chart_of_face.end());
  const Charts charts{mesh, std::move(face_chart)};
  FlattenOptions fo;
  fo.material = r.material;
  fo.progress = o.progress;
  r.flattening = flatten(charts, fo);
  r.timings.flatten_ms = ms_since(t);
  auto report_splits = [&r] {
    for (const ChartSplit& s : r.flattening.splits)
      r.diagnostics.push_back("chart " + std::to_string(s.source_chart) + " split by flattening: " + s.reason);
  };
  report_splits();

  // Splits back to segmentation: every cut flattening had to make becomes a hard seam, so
  // the charts grow around it (smoother boundaries than a cut drawn through a chart, and
  // segmentation may find fewer charts than a split followed by merges).
  Resegmentation& rs = r.resegmentation;
  rs.patches_before = rs.patches_after = r.flattening.patches.size();
  rs.splits_before = rs.splits_after = r.flattening.splits.size();
  SegmentConstraints cons = project.constraints;
  std::unordered_set<std::uint64_t> fed;
  for (int round = 0; round < o.resegment_rounds && !r.flattening.splits.empty(); ++round) {
    std::size_t added = 0;
    for (const ChartSplit& s : r.flattening.splits)
      for (const auto& e : s.proposed_seam) {
        if (e[0] >= mesh.vertices.size() || e[1] >= mesh.vertices.size() || e[0] == e[1]) continue;
        const std::uint64_t key = (std::uint64_t{std::min(e[0], e[1])} << 32) | std::max(e[0], e[1]);
        if (!fed.insert(key).second) continue;
        cons.seams.push_back(SeamPolyline{{mesh.vertices[e[0]], mesh.vertices[e[1]]}});
        ++added;
      }
    if (added == 0) break;
    rs.seam_edges += added;
    ++rs.rounds;
    report_progress(o.progress, "segment", 0);
    t = std::chrono::steady_clock::now();
    SegmentResult seg = segment(ctx, cons, segment_options_for(r.material, project.segment), o.progress);
    r.timings.segment_ms += ms_since(t);
    report_progress(o.progress, "flatten", 0);
    t = std::chrono::steady_clock::now();
    std::vector<int> fc(seg.chart_of_face.begin(), seg.chart_of_face.end());
    FlattenResult flat = flatten(Charts{mesh, std::move(fc)}, fo);
    r.timings.flatten_ms += ms_since(t);
    const bool fewer = flat.patches.size() < r.flattening.patches.size() ||
                       (flat.patches.size() == r.flattening.patches.size() && flat.splits.size() < r.flattening.splits.size());
    const bool no_worse = flat.invalid_patches <= r.flattening.invalid_patches &&
                          flat.max_length_mismatch <= std::max(fo.max_seam_mismatch, r.flattening.max_length_mismatch);
    r.diagnostics.push_back("re-segmented with " + std::to_string(added) + " seam edges from flattening's splits: " +
                            std::to_string(flat.patches.size()) + " patches (" + std::to_string(flat.splits.size()) +
                            " splits) against " + std::to_string(r.flattening.patches.size()) + " (" +
                            std::to_string(r.flattening.splits.size()) + "), " +
                            (fewer && no_worse ? "kept" : "not kept"));
    if (!(fewer && no_worse)) break;
    rs.accepted = true;
    r.segmentation = std::move(seg);
    r.flattening = std::move(flat);
    rs.patches_after = r.flattening.patches.size();
    rs.splits_after = r.flattening.splits.size();
    report_splits();
  }

  // Layout.
  report_progress(o.progress, "layout", 0);
  t = std::chrono::steady_clock::now();
  OutlineOptions oo;
  oo.seam_allowance_mm = o.allowance_mm;
  r.outlines = patch_outlines(r.flattening, oo);
  if (o.nest_seconds > 0) {
    nest_outlines(r, o);
  } else {
    GridLayoutOptions go;
    go.sheet_width_mm = o.sheet_width_mm;
    r.layout = grid_layout(r.outlines, go);
  }
  double patch_area = 0;
  for (const PatchOutline& p : r.outlines) patch_area += std::abs(polygon_area(p.cut));
  const double sheet = r.layout.drawing.width_mm * r.layout.drawing.height_mm;
  r.layout_utilization = sheet > 0 ? patch_area / sheet : 0;
  r.timings.layout_ms = ms_since(t);

  // Print.
  if (o.make_print) {
    report_progress(o.progress, "print", 0);
    t = std::chrono::steady_clock::now();
    ValidateOptions vo;
    vo.self_intersections = false;
    const MeshReport mr = validate(mesh, vo);
    if (!mr.closed || !mr.manifold) {
      r.diagnostics.push_back("no print: the mesh is " + std::string(!mr.closed ? "open" : "non-manifold") +
                              ", so it has no inside to offset (repair or close it first)");
    } else {
      OffsetOptions off;
      off.thickness_mm = r.material.thickness_mm + o.glue_mm;
      off.voxel_mm = o.offset_voxel_mm;
      off.progress = o.progress;
      r.print = inward_offset(mesh, off);
      for (const std::string& d : r.print->diagnostics) r.diagnostics.push_back("print: " + d);
    }
    r.timings.print_ms = ms_since(t);
    if (r.print && o.groove_depth_mm > 0) {
      t = std::chrono::steady_clock::now();
      if (!r.print->ok()) {
        r.diagnostics.push_back("print: no grooves, the offset surface failed its check");
      } else {
        // Along the patches' outlines (charts split by flattening included).
        std::vector<std::uint32_t> patch_of_face(mesh.faces.size(), 0);
        std::size_t covered = 0;
        for (const Patch& p : r.flattening.patches)
          for (std::uint32_t f : p.faces)
            if (f < patch_of_face.size()) patch_of_face[f] = static_cast<std::uint32_t>(p.id), ++covered;
        if (covered != mesh.faces.size()) patch_of_face = r.segmentation.chart_of_face;
        SeamTransferOptions so;
        so.offset_mm = r.print->thickness_mm;
        so.progress = o.progress;
        const SeamTransferResult seams = transfer_seams(mesh, chart_seams(mesh, patch_of_face), r.print->mesh, so);
        EtchOptions eo;
        eo.width_mm = o.groove_width_mm;
        eo.depth_mm = o.groove_depth_mm;
        eo.progress = o.progress;
        r.grooves = etch_grooves(r.print->mesh, seams.seams, eo);
        for (const std::string& d : r.grooves->diagnostics) r.diagnostics.push_back("print: " + d);
        if (!r.grooves->ok()) {
          r.diagnostics.push_back("print: the etched print failed its check, writing the print without grooves");
          r.grooves.reset();
        }
      }
      r.timings.groove_ms = ms_since(t);
    }
  }
  if (o.make_guide) {
    report_progress(o.progress, "guide", 0);
    t = std::chrono::steady_clock::now();
    r.guide = make_guide(mesh, r.flattening);
    r.timings.guide_ms = ms_since(t);
  }
  report_progress(o.progress, "done", 1);
  return r;
}

}  // namespace coverit
