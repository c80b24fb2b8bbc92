// Sander et al. 2001 stretch of a flattening, and LSCM evaluation of a labelling.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/segment/chart_lscm.hpp"

namespace coverit {

ChartMesh extract_chart(const Mesh& m, const std::vector<std::uint32_t>& chart_of_face, std::uint32_t chart) {
  ChartMesh c;
  std::vector<std::uint32_t> remap(m.vertices.size(), std::numeric_limits<std::uint32_t>::max());
  for (std::uint32_t f = 0; f < chart_of_face.size(); ++f) {
    if (chart_of_face[f] != chart) continue;
    Triangle t;
    for (int k = 0; k < 3; ++k) {
      const VertexIndex v = m.faces[f][k];
      if (remap[v] == std::numeric_limits<std::uint32_t>::max()) {
        remap[v] = static_cast<std::uint32_t>(c.mesh.vertices.size());
        c.mesh.vertices.push_back(m.vertices[v]);
      }
      t[k] = remap[v];
    }
    c.mesh.faces.push_back(t);
    c.faces.push_back(f);
  }
  return c;
}

StretchStats stretch(const Mesh& chart, const std::vector<Uv>& uv) {
  StretchStats s;
  double signed2 = 0;
  for (const Triangle& t : chart.faces) {
    const Uv &p1 = uv[t[0]], &p2 = uv[t[1]], &p3 = uv[t[2]];
    signed2 += (p2[0] - p1[0]) * (p3[1] - p1[1]) - (p3[0] - p1[0]) * (p2[1] - p1[1]);
  }
  const double orient = signed2 < 0 ? -1.0 : 1.0;
  double sum_l2 = 0, max_g = 0;
  for (const Triangle& t : chart.faces) {
    const Vec3 &q1 = chart.vertices[t[0]], &q2 = chart.vertices[t[1]], &q3 = chart.vertices[t[2]];
    const double s1 = uv[t[0]][0], t1 = uv[t[0]][1], s2 = uv[t[1]][0], t2 = uv[t[1]][1];
    const double s3 = uv[t[2]][0], t3 = uv[t[2]][1];
    const double a2 = orient * ((s2 - s1) * (t3 - t1) - (s3 - s1) * (t2 - t1)) / 2;
    const double a3 = 0.5 * norm(cross(q2 - q1, q3 - q1));
    s.area_3d_mm2 += a3;
    s.area_2d += std::abs(a2);
    if (!(a2 > 0)) ++s.flipped;
    if (a2 == 0 || a3 == 0) continue;
    const double A = ((s2 - s1) * (t3 - t1) - (s3 - s1) * (t2 - t1)) / 2;  // raw signed area
    const Vec3 Ss = (q1 * (t2 - t3) + q2 * (t3 - t1) + q3 * (t1 - t2)) / (2 * A);
    const Vec3 St = (q1 * (s3 - s2) + q2 * (s1 - s3) + q3 * (s2 - s1)) / (2 * A);
    const double a = dot(Ss, Ss), b = dot(Ss, St), c = dot(St, St);
    const double root = std::sqrt(std::max(0.0, (a - c) * (a - c) + 4 * b * b));
    max_g = std::max(max_g, std::sqrt(std::max(0.0, (a + c + root) / 2)));
    sum_l2 += a3 * (a + c) / 2;
  }
  if (s.area_3d_mm2 > 0 && s.area_2d > 0) {
    const double k = std::sqrt(s.area_2d / s.area_3d_mm2);
    s.l2 = std::sqrt(sum_l2 / s.area_3d_mm2) * k;
    s.linf = max_g * k;
  }
  return s;
}

LscmEvaluation evaluate_lscm(const Mesh& m, const std::vector<std::uint32_t>& chart_of_face, std::size_t num_charts,
                             const ProgressFn& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  LscmEvaluation e;
  double sa = 0, sl = 0;
  for (std::uint32_t c = 0; c < num_charts; ++c) {
    report_progress(progress, "lscm", static_cast<double>(c) / std::max<std::size_t>(1, num_charts));
    ChartFlattening cf;
    cf.chart = c;
    const ChartMesh cm = extract_chart(m, chart_of_face, c);
    std::vector<Uv> uv;
    if (!cm.mesh.faces.empty() && lscm_flatten(cm.mesh, uv, cf.error)) {
      cf.ok = true;
      cf.stats = stretch(cm.mesh, uv);
      sa += cf.stats.area_3d_mm2;
      sl += cf.stats.area_3d_mm2 * cf.stats.l2 * cf.stats.l2;
      e.linf = std::max(e.linf, cf.stats.linf);
      e.flipped += cf.stats.flipped;
      e.charts_with_flips += cf.stats.flipped > 0;
    } else {
      ++e.failed;
    }
    e.charts.push_back(cf);
  }
  e.l2 = sa > 0 ? std::sqrt(sl / sa) : 1.0;
  e.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

}  // namespace coverit
