// Patch adjacency, fold poses, assembly order, the coloured preview and the file bundle.
#include "core/guide/guide.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>

#include "core/export/assembly_sheet.hpp"
#include "core/export/drawing.hpp"
#include "core/export/gltf.hpp"
#include "core/mesh/mesh_io.hpp"

namespace coverit {

Adjacency patch_adjacency(const FlattenResult& r) {
  Adjacency adj(r.patches.size());
  for (const Seam& s : r.seams) {
    if (s.patch_a < 0 || s.patch_b < 0 || s.patch_a == s.patch_b) continue;
    const auto a = static_cast<std::size_t>(s.patch_a), b = static_cast<std::size_t>(s.patch_b);
    if (a >= adj.size() || b >= adj.size()) continue;
    if (std::find(adj[a].begin(), adj[a].end(), s.patch_b) == adj[a].end()) adj[a].push_back(s.patch_b);
    if (std::find(adj[b].begin(), adj[b].end(), s.patch_a) == adj[b].end()) adj[b].push_back(s.patch_a);
  }
  for (auto& n : adj) std::sort(n.begin(), n.end());
  return adj;
}

FoldPose fold_pose(const Mesh& m, const Patch& p, const FoldOptions& o) {
  FoldPose pose;
  pose.patch = p.id;
  const std::size_t nv = p.vertices.size();
  pose.folded.resize(nv);
  for (std::size_t i = 0; i < nv; ++i) pose.folded[i] = m.vertices[p.vertices[i]];

  // Per-face linear maps [e1 e2 n]·[a b z]⁻¹ (2D edges a, b lifted to z = 0), area-weighted.
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  Vec3 c3{}, n3{};
  Vec2 c2{};
  double wsum = 0;
  for (const Triangle& t : p.triangles) {
    const Vec3 p0 = pose.folded[t[0]], p1 = pose.folded[t[1]], p2 = pose.folded[t[2]];
    const Vec2 u0 = p.uv[t[0]], u1 = p.uv[t[1]], u2 = p.uv[t[2]];
    const Vec3 e1 = p1 - p0, e2 = p2 - p0;
    const Vec3 nn = cross(e1, e2);
    const double area = 0.5 * norm(nn);
    const Vec2 a = u1 - u0, b = u2 - u0;
    const double det2 = cross(a, b);
    if (area <= 0 || std::abs(det2) < 1e-300) continue;
    const Vec3 n = nn / (2 * area);
    Eigen::Matrix3d dst, src;
    dst << e1.x, e2.x, n.x, e1.y, e2.y, n.y, e1.z, e2.z, n.z;
    src << a.x, b.x, 0, a.y, b.y, 0, 0, 0, 1;
    sum += area * (dst * src.inverse());
    c3 += (p0 + p1 + p2) * (area / 3);
    c2 += (u0 + u1 + u2) * (area / 3);
    n3 += nn * 0.5;
    wsum += area;
  }
  if (wsum > 0) {
    c3 = c3 / wsum;
    c2 = c2 / wsum;
    pose.mean_normal = normalized(n3);
    if (norm(pose.mean_normal) == 0) pose.mean_normal = {0, 0, 1};
    // Polar decomposition: the orthogonal factor U·Vᵀ of the SVD is the nearest rotation
    // (a reflection when the 2D patch is mirrored; the placement is an isometry either way).
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix3d rot = svd.matrixU() * svd.matrixV().transpose();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) pose.placement.r[static_cast<std::size_t>(3 * i + j)] = rot(i, j);
  }
  RigidTransform rt = pose.placement;
  rt.t = {};
  pose.placement.t = c3 - rt.apply({c2.x, c2.y, 0});

  pose.flat.resize(nv);
  Vec2 lo{1e300, 1e300}, hi{-1e300, -1e300};
  double sq = 0;
  for (std::size_t i = 0; i < nv; ++i) {
    pose.flat[i] = pose.placement.apply({p.uv[i].x, p.uv[i].y, 0});
    sq += squared_norm(pose.flat[i] - pose.folded[i]);
    lo = {std::min(lo.x, p.uv[i].x), std::min(lo.y, p.uv[i].y)};
    hi = {std::max(hi.x, p.uv[i].x), std::max(hi.y, p.uv[i].y)};
  }
  pose.rms_distance_mm = nv ? std::sqrt(sq / static_cast<double>(nv)) : 0;
  const double diag = nv ? norm(hi - lo) : 0;
  pose.lift_mm = std::max(o.min_lift_mm, o.lift_fraction * diag);
  return pose;
}

std::vector<AssemblyStep> assembly_order(const Mesh& m, const FlattenResult& r, const AssemblyOptions& o) {
  const std::size_t n = r.patches.size();
  // Per patch: seams (in id order) and 3D area / centroid.
  std::vector<std::vector<const Seam*>> seams(n);
  for (const Seam& s : r.seams) {
    if (s.patch_a < 0 || s.patch_b < 0 || s.patch_a == s.patch_b) continue;
    if (static_cast<std::size_t>(s.patch_a) >= n || static_cast<std::size_t>(s.patch_b) >= n) continue;
    seams[static_cast<std::size_t>(s.patch_a)].push_back(&s);
    seams[static_cast<std::size_t>(s.patch_b)].push_back(&s);
  }
  std::vector<double> area(n, 0);
  std::vector<Vec3> centroid(n);
  Vec3 model_c{};
  double model_a = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t f : r.patches[i].faces) {
      const double a = face_area(m, f);
      const Triangle& t = m.faces[f];
      const Vec3 c = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3;
      area[i] += a;
      centroid[i] += c * a;
      model_c += c * a;
      model_a += a;
    }
    if (area[i] > 0) centroid[i] = centroid[i] / area[i];
  }
  if (model_a > 0) model_c = model_c / model_a;

  std::vector<char> placed(n, 0);
  std::vector<double> placed_len(n, 0);  // seam length shared with placed patches
  std::vector<AssemblyStep> steps;
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t best = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (placed[i] || placed_len[i] <= 0) continue;
      if (best == n || placed_len[i] > placed_len[best] || (placed_len[i] == placed_len[best] && area[i] > area[best]))
        best = i;
    }
    if (best == n) {  // start (or a new piece of the model)
      for (std::size_t i = 0; i < n; ++i) {
        if (placed[i]) continue;
        if (best == n) { best = i; continue; }
        if (o.start == AssemblyStart::Largest ? area[i] > area[best]
                                              : squared_norm(centroid[i] - model_c) < squared_norm(centroid[best] - model_c))
          best = i;
      }
    }
    placed[best] = 1;
    AssemblyStep st;
    st.patch = static_cast<int>(best);
    for (const Seam* s : seams[best]) {
      const int other = s->patch_a == st.patch ? s->patch_b : s->patch_a;
      const SeamMeeting sm{s->id, other, s->length_3d};
      (placed[static_cast<std::size_t>(other)] ? st.meets_placed : st.meets_later).push_back(sm);
      placed_len[static_cast<std::size_t>(other)] += s->length_3d;
    }
    steps.push_back(std::move(st));
  }
  return steps;
}

Guide make_guide(const Mesh& m, const FlattenResult& r, const GuideOptions& o) {
  Guide g;
  const Colouring c = colour_graph(patch_adjacency(r), o.colours);
  g.colour = c.colour;
  g.min_adjacent_delta_e = c.min_adjacent_delta_e;
  g.poses.reserve(r.patches.size());
  for (const Patch& p : r.patches) g.poses.push_back(fold_pose(m, p, o.fold));
  g.steps = assembly_order(m, r, o.assembly);
  return g;
}

namespace {
void put_num(std::string& s, double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, res.ptr);
}
}  // namespace

std::string write_coloured_ply(const Mesh& m, const std::vector<int>& face_patch, const std::vector<Rgb8>& colour) {
  std::string s = "ply\nformat ascii 1.0\ncomment Cover-it patch colours\n";
  s += "element vertex " + std::to_string(m.num_vertices()) + "\nproperty float x\nproperty float y\nproperty float z\n";
  s += "element face " + std::to_string(m.num_faces()) +
       "\nproperty list uchar int vertex_indices\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  for (const Vec3& v : m.vertices) {
    put_num(s, v.x);
    s += ' ';
    put_num(s, v.y);
    s += ' ';
    put_num(s, v.z);
    s += '\n';
  }
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const int p = f < face_patch.size() ? face_patch[f] : -1;
    const Rgb8 c = p >= 0 && static_cast<std::size_t>(p) < colour.size() ? colour[static_cast<std::size_t>(p)] : Rgb8{200, 200, 200};
    s += "3 " + std::to_string(m.faces[f][0]) + ' ' + std::to_string(m.faces[f][1]) + ' ' + std::to_string(m.faces[f][2]) +
         ' ' + std::to_string(c[0]) + ' ' + std::to_string(c[1]) + ' ' + std::to_string(c[2]) + '\n';
  }
  return s;
}

GuideFiles write_guide_files(const Mesh& m, const FlattenResult& r, const Guide& g, const std::filesystem::path& dir,
                             const GuideFileOptions& o) {
  std::filesystem::create_directories(dir);
  GuideFiles f{dir / "guide.glb", dir / "assembly.pdf", dir / "guide_preview.ply"};
  GltfGuideOptions go;
  go.seconds_per_patch = o.seconds_per_patch;
  write_file_atomically(f.glb, write_guide_glb(m, r, g, go));
  AssemblySheetOptions ao;
  const PdfOptions page = pdf_page(o.page);
  ao.page_width_mm = page.page_width_mm;
  ao.page_height_mm = page.page_height_mm;
  ao.title = o.title;
  write_file_atomically(f.pdf, write_assembly_pdf(m, r, g, ao));
  write_file_atomically(f.ply, write_coloured_ply(m, r.face_patch, g.colour));
  return f;
}

}  // namespace coverit
