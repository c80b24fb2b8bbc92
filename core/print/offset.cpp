// Inward offset: narrow-band signed distance + marching cubes + projection + checks.
#include "core/print/offset.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>
#include <utility>

#include "core/common/error.hpp"
#include "core/mesh/repair.hpp"
#include "core/print/detail/marching_cubes.hpp"
#include "core/print/detail/surface_distance.hpp"
#include "core/print/hausdorff.hpp"

namespace coverit {

namespace {

struct UnionFind {
  std::vector<std::size_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), std::size_t{0}); }
  std::size_t find(std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

/// f(x) + t: zero on the inward offset, negative deeper inside.
class OffsetField final : public detail::ScalarField {
public:
  OffsetField(const detail::SurfaceDistance& d, double t) : d_(d), t_(t) {}
  double value(const Vec3& p) override { return d_.signed_distance(p, &hint_) + t_; }

private:
  const detail::SurfaceDistance& d_;
  double t_;
  detail::SurfaceDistance::Hint hint_;
};

std::string fmt(double v, int digits = 3) {
  std::ostringstream s;
  s.precision(digits);
  s << std::fixed << v;
  return s.str();
}

std::string where(const BoundingBox& b) {
  const Vec3 c = (b.min + b.max) * 0.5;
  return "around (" + fmt(c.x, 1) + ", " + fmt(c.y, 1) + ", " + fmt(c.z, 1) + ") mm, " + fmt(b.size().x, 1) + " x " +
         fmt(b.size().y, 1) + " x " + fmt(b.size().z, 1) + " mm";
}

void extend(BoundingBox& b, const Vec3& p) {
  if (b.empty) {
    b.min = b.max = p;
    b.empty = false;
    return;
  }
  for (int i = 0; i < 3; ++i) {
    b.min[i] = std::min(b.min[i], p[i]);
    b.max[i] = std::max(b.max[i], p[i]);
  }
}

void check_options(const OffsetOptions& o) {
  if (!(o.thickness_mm > 0) || !std::isfinite(o.thickness_mm))
    throw UserError("OffsetOptions.thickness_mm", 0, "must be a positive number of millimetres (got " + fmt(o.thickness_mm) + ")");
  if (!(o.voxel_mm >= 0) || !std::isfinite(o.voxel_mm))
    throw UserError("OffsetOptions.voxel_mm", 0, "must be 0 (automatic) or a positive number of millimetres");
  if (o.max_cells_per_axis < 8) throw UserError("OffsetOptions.max_cells_per_axis", 0, "must be at least 8");
  if (!(o.thin_gap_factor > 1) || !std::isfinite(o.thin_gap_factor))
    throw UserError("OffsetOptions.thin_gap_factor", 0, "must be a number greater than 1");
}

/// Moves vertices onto distance t from the model; returns how many moved.
std::size_t project_onto_offset(Mesh& out, const detail::SurfaceDistance& d, double t, double max_move) {
  detail::SurfaceDistance::Hint hint;
  std::size_t moved = 0;
  const std::vector<Vec3> before = out.vertices;
  for (Vec3& p : out.vertices) {
    const auto hit = d.closest(p, &hint);
    if (hit.distance <= 0 || d.side(p, hit) >= 0) continue;
    const Vec3 q = hit.point + (p - hit.point) * (t / hit.distance);
    if (norm(q - p) > max_move) continue;
    p = q;
    ++moved;
  }
  // Undo the move around any face whose normal turned by more than 60°.
  for (int pass = 0; pass < 3; ++pass) {
    bool undone = false;
    for (const Triangle& f : out.faces) {
      const Vec3 n0 = cross(before[f[1]] - before[f[0]], before[f[2]] - before[f[0]]);
      const Vec3 n1 = cross(out.vertices[f[1]] - out.vertices[f[0]], out.vertices[f[2]] - out.vertices[f[0]]);
      if (dot(n0, n1) >= 0.5 * norm(n0) * norm(n1) && squared_norm(n1) > 0) continue;
      for (VertexIndex v : f)
        if (!(out.vertices[v] == before[v])) {
          out.vertices[v] = before[v];
          --moved;
          undone = true;
        }
    }
    if (!undone) break;
  }
  return moved;
}

}  // namespace

std::vector<std::size_t> face_components(const Mesh& m, std::size_t* count) {
  const std::size_t nf = m.faces.size();
  std::vector<std::pair<std::uint64_t, std::size_t>> edges;
  edges.reserve(nf * 3);
  for (std::size_t f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i) {
      VertexIndex a = m.faces[f][i], b = m.faces[f][(i + 1) % 3];
      if (a > b) std::swap(a, b);
      edges.emplace_back((std::uint64_t(a) << 32) | b, f);
    }
  std::sort(edges.begin(), edges.end());
  UnionFind uf(nf);
  for (std::size_t i = 1; i < edges.size(); ++i)
    if (edges[i].first == edges[i - 1].first) uf.unite(edges[i].second, edges[i - 1].second);
  std::vector<std::size_t> id(nf), remap(nf, static_cast<std::size_t>(-1));
  std::size_t n = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const std::size_t r = uf.find(f);
    if (remap[r] == static_cast<std::size_t>(-1)) remap[r] = n++;
    id[f] = remap[r];
  }
  if (count) *count = n;
  return id;
}

OffsetResult inward_offset(const Mesh& input, const OffsetOptions& o) {
  check_options(o);
  const auto t0 = std::chrono::steady_clock::now();
  OffsetResult r;
  r.thickness_mm = o.thickness_mm;
  const double t = o.thickness_mm;
  report_progress(o.progress, "offset: checking input", 0.0);

  // The input must bound a volume.
  ValidateOptions vo;
  vo.self_intersections = false;
  MeshReport in = validate(input, vo);
  if (in.faces == 0 || in.degenerate_faces == in.faces) throw UserError("the mesh has no faces to offset");
  if (!in.closed)
    throw UserError("the mesh is open (" + std::to_string(in.boundary_loops) + " boundary loops, " +
                    std::to_string(in.boundary_edges) +
                    " boundary edges): an inward offset needs a closed surface with an inside; close the holes "
                    "first (or print without offset)");
  if (!in.manifold)
    throw UserError("the mesh is not manifold (" + std::to_string(in.non_manifold_edges) + " edges, " +
                    std::to_string(in.non_manifold_vertices) +
                    " vertices): its inside is ambiguous, repair it before offsetting");
  Mesh m = input;
  if (!in.consistently_oriented || !in.volume_mm3 || *in.volume_mm3 < 0) {
    RepairOptions ro;
    ro.weld = false;
    ro.drop_degenerate = false;
    ro.drop_duplicates = false;
    RepairResult rep = repair(input, ro);
    if (rep.unorientable_components > 0) throw UserError("the mesh is not orientable: it has no inside to offset into");
    m = std::move(rep.mesh);
    r.diagnostics.push_back("input re-oriented outward (" + std::to_string(rep.flipped_faces) + " faces flipped)");
  }
  std::vector<std::size_t> in_comp = face_components(m, &r.input_components);

  // Grid.
  const BoundingBox box = bounding_box(m);
  const Vec3 size = box.size();
  const double L = std::max({size.x, size.y, size.z});
  double h = o.voxel_mm > 0 ? o.voxel_mm : std::clamp(t / 2.0, L / 400.0, L / 40.0);
  if (L / h > o.max_cells_per_axis - 4) {
    const double h2 = L / (o.max_cells_per_axis - 4);
    r.diagnostics.push_back("grid spacing raised from " + fmt(h) + " to " + fmt(h2) + " mm (max_cells_per_axis " +
                            std::to_string(o.max_cells_per_axis) + ")");
    h = h2;
  }
  r.voxel_mm = h;
  detail::NarrowBandGrid g;
  g.spacing = h;
  g.origin = box.min - Vec3{h, h, h} * 1.5;
  for (int i = 0; i < 3; ++i) r.grid_cells[static_cast<std::size_t>(i)] = g.cells[static_cast<std::size_t>(i)] = static_cast<int>(std::ceil(size[i] / h)) + 3;
  g.lipschitz = 1.0;
  g.progress = [&](std::string_view stage, double f) { return !o.progress || o.progress(stage, 0.05 + 0.6 * f); };

  detail::SurfaceDistance model(m);
  if (o.check_input_self_intersections) {
    report_progress(o.progress, "offset: checking input", 0.02);
    const auto pairs = self_intersecting_pairs(m);
    if (!pairs.empty()) {
      // Distrust the intersecting faces and every face sharing a vertex with them.
      std::vector<std::uint8_t> bad_vertex(m.vertices.size(), 0);
      for (const auto& [a, b] : pairs)
        for (std::size_t f : {a, b})
          for (VertexIndex v : m.faces[f]) bad_vertex[v] = 1;
      std::vector<std::size_t> faces;
      for (std::size_t f = 0; f < m.faces.size(); ++f)
        if (bad_vertex[m.faces[f][0]] || bad_vertex[m.faces[f][1]] || bad_vertex[m.faces[f][2]]) faces.push_back(f);
      model.distrust_faces(faces);
      r.diagnostics.push_back("the input has " + std::to_string(pairs.size()) +
                              " self-intersecting face pairs: inside and outside are decided by ray parity near them");
    }
  }
  OffsetField field(model, t);
  detail::ContourResult c = detail::contour_narrow_band(field, g);
  r.field_evaluations = c.evaluations;
  r.mesh = std::move(c.mesh);

  if (r.mesh.faces.empty()) {
    r.diagnostics.push_back("the whole model is thinner than 2 x " + fmt(t) + " mm: nothing is left after the offset");
    r.vanished_or_split.reserve(r.input_components);
    for (std::size_t k = 0; k < r.input_components; ++k) {
      ComponentChange ch;
      ch.component = k;
      for (std::size_t f = 0; f < m.faces.size(); ++f)
        if (in_comp[f] == k) {
          ++ch.faces;
          for (VertexIndex v : m.faces[f]) extend(ch.bbox, m.vertices[v]);
        }
      r.vanished_or_split.push_back(ch);
    }
    r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }

  // Onto the exact distance.
  const std::vector<Vec3> grid_positions = r.mesh.vertices;
  if (o.project_vertices) {
    report_progress(o.progress, "offset: projecting", 0.7);
    const std::size_t moved = project_onto_offset(r.mesh, model, t, 0.5 * h);
    r.projected = moved > 0;
  }

  // Check.
  report_progress(o.progress, "offset: validating", 0.75);
  ValidateOptions check;
  check.self_intersections = o.check_self_intersections;
  r.report = validate(r.mesh, check);
  if (r.projected && r.report.self_intersections.value_or(0) > 0) {
    // Undo the projection only around the intersecting faces (two rings), a few times;
    // everywhere else the vertices stay on the exact distance.
    const std::size_t first = *r.report.self_intersections;
    std::vector<std::vector<std::uint32_t>> faces_of(r.mesh.vertices.size());
    for (std::size_t f = 0; f < r.mesh.faces.size(); ++f)
      for (VertexIndex v : r.mesh.faces[f]) faces_of[v].push_back(static_cast<std::uint32_t>(f));
    std::size_t reverted = 0;
    bool clean = false;
    for (int pass = 0; pass <= 4; ++pass) {
      const auto pairs = self_intersecting_pairs(r.mesh);
      if (pairs.empty()) {
        clean = true;
        break;
      }
      if (pass == 4) break;
      std::vector<VertexIndex> ring;
      for (const auto& [a, b] : pairs)
        for (std::size_t f : {a, b})
          for (VertexIndex v : r.mesh.faces[f]) ring.push_back(v);
      for (int k = 0; k < 2 + pass; ++k) {
        const std::size_t n = ring.size();
        for (std::size_t i = 0; i < n; ++i)
          for (std::uint32_t f : faces_of[ring[i]])
            for (VertexIndex u : r.mesh.faces[f]) ring.push_back(u);
      }
      for (VertexIndex v : ring)
        if (!(r.mesh.vertices[v] == grid_positions[v])) {
          r.mesh.vertices[v] = grid_positions[v];
          ++reverted;
        }
    }
    if (clean) {
      r.diagnostics.push_back("projection onto the exact distance created " + std::to_string(first) +
                              " self-intersections: kept the grid positions at " + std::to_string(reverted) +
                              " vertices around them");
    } else {
      r.diagnostics.push_back("projection onto the exact distance created " + std::to_string(first) +
                              " self-intersections: kept the grid positions instead");
      r.mesh.vertices = grid_positions;
      r.projected = false;
    }
    r.report = validate(r.mesh, check);
  }

  // Deviation from distance t.
  report_progress(o.progress, "offset: measuring", 0.85);
  {
    std::vector<Vec3> pts;
    sample_surface(r.mesh, o.deviation_samples, 12345, pts);
    std::vector<double> dev;
    dev.reserve(pts.size());
    detail::SurfaceDistance::Hint hint;
    for (const Vec3& p : pts) dev.push_back(std::abs(model.closest(p, &hint).distance - t));
    OffsetDeviation& d = r.deviation;
    d.samples = dev.size();
    std::size_t within = 0;
    double sum = 0;
    for (double x : dev) {
      sum += x;
      d.max_abs_mm = std::max(d.max_abs_mm, x);
      if (x <= 0.05 * t) ++within;
    }
    d.mean_abs_mm = sum / double(dev.size());
    d.fraction_within_5pct = double(within) / double(dev.size());
    const std::size_t k = std::min(dev.size() - 1, static_cast<std::size_t>(0.99 * double(dev.size())));
    std::nth_element(dev.begin(), dev.begin() + static_cast<std::ptrdiff_t>(k), dev.end());
    d.p99_abs_mm = dev[k];
  }

  // What vanished or split: map each print component to the model component it lies in.
  report_progress(o.progress, "offset: thin parts", 0.92);
  std::vector<std::size_t> out_comp = face_components(r.mesh, &r.output_components);
  {
    std::vector<std::size_t> pieces(r.input_components, 0);
    std::vector<bool> seen(r.output_components, false);
    detail::SurfaceDistance::Hint hint;
    for (std::size_t f = 0; f < r.mesh.faces.size(); ++f) {
      if (seen[out_comp[f]]) continue;
      seen[out_comp[f]] = true;
      const auto hit = model.closest(r.mesh.vertices[r.mesh.faces[f][0]], &hint);
      ++pieces[in_comp[hit.face]];
    }
    for (std::size_t k = 0; k < r.input_components; ++k) {
      if (pieces[k] == 1) continue;
      ComponentChange ch;
      ch.component = k;
      ch.pieces = pieces[k];
      for (std::size_t f = 0; f < m.faces.size(); ++f)
        if (in_comp[f] == k) {
          ++ch.faces;
          for (VertexIndex v : m.faces[f]) extend(ch.bbox, m.vertices[v]);
        }
      r.diagnostics.push_back(ch.pieces == 0 ? "component " + std::to_string(k) + " (" + std::to_string(ch.faces) +
                                                   " faces) vanished: thinner than 2 x " + fmt(t) + " mm, " + where(ch.bbox)
                                             : "component " + std::to_string(k) + " was pinched into " +
                                                   std::to_string(ch.pieces) + " pieces, " + where(ch.bbox));
      r.vanished_or_split.push_back(ch);
    }
  }

  // Thin regions: model vertices with no print within thin_gap_factor·t.
  {
    detail::SurfaceDistance print(r.mesh);
    detail::SurfaceDistance::Hint hint;
    const double limit = o.thin_gap_factor * t;
    std::vector<double> gap(m.vertices.size(), 0);
    std::vector<bool> thin(m.vertices.size(), false);
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      gap[v] = print.closest(m.vertices[v], &hint).distance;
      thin[v] = gap[v] > limit;
    }
    UnionFind uf(m.vertices.size());
    std::vector<double> vertex_area(m.vertices.size(), 0);
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
      const Triangle& tr = m.faces[f];
      const double a = face_area(m, f) / 3;
      for (int i = 0; i < 3; ++i) {
        vertex_area[tr[i]] += a;
        if (thin[tr[i]] && thin[tr[(i + 1) % 3]]) uf.unite(tr[i], tr[(i + 1) % 3]);
      }
    }
    std::vector<std::size_t> region_of(m.vertices.size(), static_cast<std::size_t>(-1));
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      if (!thin[v]) continue;
      const std::size_t root = uf.find(v);
      if (region_of[root] == static_cast<std::size_t>(-1)) {
        region_of[root] = r.thin_regions.size();
        r.thin_regions.emplace_back();
      }
      ThinRegion& reg = r.thin_regions[region_of[root]];
      ++reg.vertices;
      reg.area_mm2 += vertex_area[v];
      reg.centroid += m.vertices[v] * vertex_area[v];
      reg.max_gap_mm = std::max(reg.max_gap_mm, gap[v]);
      extend(reg.bbox, m.vertices[v]);
    }
    for (ThinRegion& reg : r.thin_regions)
      reg.centroid = reg.area_mm2 > 0 ? reg.centroid / reg.area_mm2 : (reg.bbox.min + reg.bbox.max) * 0.5;
    std::sort(r.thin_regions.begin(), r.thin_regions.end(),
              [](const ThinRegion& a, const ThinRegion& b) { return a.area_mm2 > b.area_mm2; });
    if (!r.thin_regions.empty()) {
      double area = 0;
      for (const ThinRegion& reg : r.thin_regions) area += reg.area_mm2;
      r.diagnostics.push_back(std::to_string(r.thin_regions.size()) + " thin regions (" + fmt(area, 1) +
                              " mm2 of the model) have no print within " + fmt(limit, 2) + " mm; largest " +
                              where(r.thin_regions.front().bbox));
    }
  }
  if (!r.ok())
    r.diagnostics.push_back("the offset surface failed its check: closed " + std::string(r.report.closed ? "yes" : "no") +
                            ", manifold " + (r.report.manifold ? "yes" : "no") + ", self-intersections " +
                            std::to_string(r.report.self_intersections.value_or(0)));
  report_progress(o.progress, "offset: done", 1.0);
  r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace coverit
