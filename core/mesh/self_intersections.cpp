// Self-intersections: CGAL's box intersection over the faces' bounding boxes finds the
// candidate pairs, exact predicates decide. The one file of core/mesh/ using CGAL here.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/mesh/validate.hpp"

namespace coverit {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Segment = Kernel::Segment_3;
using Tri = Kernel::Triangle_3;

constexpr std::string_view kStage = "self-intersections";

/// A face's bounding box for CGAL's box intersection; its id is the face index.
struct FaceBox {
  using NT = double;
  using ID = std::size_t;
  double lo[3];
  double hi[3];
  std::size_t face;
  static int dimension() { return 3; }
  double min_coord(int d) const { return lo[d]; }
  double max_coord(int d) const { return hi[d]; }
  std::size_t id() const { return face; }
};

/// Thrown from the callback to stop the scan once max_pairs are found.
struct EnoughPairs {};

/// Whether two non-degenerate faces meet other than in the vertices they share.
bool faces_intersect(const std::vector<Point>& p, const Triangle& s, const Triangle& t) {
  int shared = 0;
  int si[2] = {0, 0}, ti[2] = {0, 0};  // positions of shared vertices in s and t
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (s[i] == t[j]) {
        if (shared < 2) {
          si[shared] = i;
          ti[shared] = j;
        }
        ++shared;
      }
  switch (shared) {
    case 0:
      return CGAL::do_intersect(Tri(p[s[0]], p[s[1]], p[s[2]]), Tri(p[t[0]], p[t[1]], p[t[2]]));
    case 1: {
      // Two triangles sharing one vertex meet elsewhere iff the edge of one opposite the
      // shared vertex meets the other triangle (that edge cannot contain the shared
      // vertex, the faces being non-degenerate), or the other way round.
      const int i = si[0], j = ti[0];
      const Segment s_opposite(p[s[(i + 1) % 3]], p[s[(i + 2) % 3]]);
      const Segment t_opposite(p[t[(j + 1) % 3]], p[t[(j + 2) % 3]]);
      return CGAL::do_intersect(s_opposite, Tri(p[t[0]], p[t[1]], p[t[2]])) ||
             CGAL::do_intersect(t_opposite, Tri(p[s[0]], p[s[1]], p[s[2]]));
    }
    case 2: {
      // Sharing an edge: they overlap iff they lie in one plane on the same side of it.
      const Point& a = p[s[si[0]]];
      const Point& b = p[s[si[1]]];
      const Point& c = p[s[3 - si[0] - si[1]]];
      const Point& d = p[t[3 - ti[0] - ti[1]]];
      return CGAL::coplanar(a, b, c, d) && CGAL::coplanar_orientation(a, b, c, d) == CGAL::POSITIVE;
    }
    default:
      return false;  // the same vertex set: a duplicate face, reported as such
  }
}

}  // namespace

std::vector<std::pair<std::size_t, std::size_t>> self_intersecting_pairs(
    const Mesh& m, std::size_t max_pairs, const ProgressFn& progress) {
  report_progress(progress, kStage, 0.0);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;

  std::vector<Point> points;
  points.reserve(m.vertices.size());
  for (const Vec3& v : m.vertices) points.emplace_back(v.x, v.y, v.z);

  std::vector<FaceBox> boxes;
  boxes.reserve(m.faces.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    if (is_degenerate_face(m, f)) continue;  // reported as degenerate faces
    FaceBox b{};
    b.face = f;
    const Triangle& t = m.faces[f];
    for (int d = 0; d < 3; ++d) {
      const double x = m.vertices[t[0]][d], y = m.vertices[t[1]][d], z = m.vertices[t[2]][d];
      b.lo[d] = std::min({x, y, z});
      b.hi[d] = std::max({x, y, z});
    }
    boxes.push_back(b);
  }

  // Progress is reported every so many candidate pairs. Their number is not known in
  // advance; it grows roughly like the number of faces, so the fraction n / (n + k·F)
  // rises steadily without ever claiming to be done.
  constexpr std::size_t kReportEvery = 1 << 15;
  const double expected = 16.0 * static_cast<double>(std::max<std::size_t>(boxes.size(), 1));
  std::size_t candidates = 0;
  auto callback = [&](const FaceBox& a, const FaceBox& b) {
    if (++candidates % kReportEvery == 0) {
      const double n = static_cast<double>(candidates);
      report_progress(progress, kStage, n / (n + expected));
    }
    if (!faces_intersect(points, m.faces[a.face], m.faces[b.face])) return;
    pairs.emplace_back(std::min(a.face, b.face), std::max(a.face, b.face));
    if (max_pairs != 0 && pairs.size() >= max_pairs) throw EnoughPairs{};
  };
  try {
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), callback);
  } catch (const EnoughPairs&) {
  }

  std::sort(pairs.begin(), pairs.end());
  report_progress(progress, kStage, 1.0);
  return pairs;
}

}  // namespace coverit
