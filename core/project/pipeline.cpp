#include "core/project/pipeline.hpp"

#include <chrono>
#include <cmath>

#include "core/common/error.hpp"
#include "core/flatten/charts.hpp"
#include "core/mesh/validate.hpp"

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
  for (const ChartSplit& s : r.flattening.splits)
    r.diagnostics.push_back("chart " + std::to_string(s.source_chart) + " split by flattening: " + s.reason);

  // Layout.
  report_progress(o.progress, "layout", 0);
  t = std::chrono::steady_clock::now();
  OutlineOptions oo;
  oo.seam_allowance_mm = o.allowance_mm;
  r.outlines = patch_outlines(r.flattening, oo);
  GridLayoutOptions go;
  go.sheet_width_mm = o.sheet_width_mm;
  r.layout = grid_layout(r.outlines, go);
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
