#include "core/print/hausdorff.hpp"

#include <algorithm>
#include <limits>
#include <random>

#include "core/print/detail/surface_distance.hpp"

namespace coverit {

void sample_surface(const Mesh& m, std::size_t n, std::uint64_t seed, std::vector<Vec3>& out) {
  out.insert(out.end(), m.vertices.begin(), m.vertices.end());
  if (n == 0 || m.faces.empty()) return;
  std::vector<double> cum(m.faces.size());
  double acc = 0;
  for (std::size_t f = 0; f < m.faces.size(); ++f) cum[f] = acc += face_area(m, f);
  if (!(acc > 0)) return;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  out.reserve(out.size() + n);
  for (std::size_t s = 0; s < n; ++s) {
    const double x = u01(rng) * acc;
    const std::size_t f = std::min<std::size_t>(
        static_cast<std::size_t>(std::lower_bound(cum.begin(), cum.end(), x) - cum.begin()), cum.size() - 1);
    double a = u01(rng), b = u01(rng);
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    const Triangle& t = m.faces[f];
    const Vec3 p0 = m.vertices[t[0]];
    out.push_back(p0 + (m.vertices[t[1]] - p0) * a + (m.vertices[t[2]] - p0) * b);
  }
}

namespace {
void one_way(const Mesh& from, const detail::SurfaceDistance& to, const HausdorffOptions& o, std::uint64_t seed,
             double& max_d, double& mean_d, std::size_t& count) {
  std::vector<Vec3> pts;
  sample_surface(from, o.samples, seed, pts);
  detail::SurfaceDistance::Hint hint;
  double sum = 0;
  max_d = 0;
  for (const Vec3& p : pts) {
    const double d = to.closest(p, &hint).distance;
    sum += d;
    max_d = std::max(max_d, d);
  }
  mean_d = pts.empty() ? 0 : sum / double(pts.size());
  count += pts.size();
}
}  // namespace

HausdorffResult hausdorff_distance(const Mesh& a, const Mesh& b, const HausdorffOptions& o) {
  HausdorffResult r;
  const detail::SurfaceDistance da(a), db(b);
  if (da.empty() || db.empty()) {
    r.a_to_b_mm = r.b_to_a_mm = std::numeric_limits<double>::infinity();
    return r;
  }
  one_way(a, db, o, o.seed, r.a_to_b_mm, r.mean_a_to_b_mm, r.samples);
  one_way(b, da, o, o.seed + 1, r.b_to_a_mm, r.mean_b_to_a_mm, r.samples);
  return r;
}

}  // namespace coverit
