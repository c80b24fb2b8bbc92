// No-fit polygons from convex pieces (core/nest/engine.hpp): the pieces tile the polygon,
// each is convex, and the union of their Minkowski sums is exactly where two shapes
// overlap (checked against Clipper's intersection at random offsets).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/nest/engine.hpp"

using namespace coverit::nest::detail;

namespace {

// A zigzag star: like a patch outline cut along mesh edges (many reflex corners).
Path zigzag_star(std::mt19937& rng, int n, double r0, double amp) {
  std::uniform_real_distribution<double> u(0, 1);
  Path p;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    const double r = r0 * (0.6 + 0.4 * u(rng)) + ((i % 2) ? amp : 0);
    p.push_back({static_cast<cInt>(std::llround(r * std::cos(t))), static_cast<cInt>(std::llround(r * std::sin(t)))});
  }
  return p;
}

double area(const Paths& ps) {
  double a = 0;
  for (const Path& p : ps) a += ClipperLib::Area(p);
  return a;
}

bool convex(const Path& p) {
  for (std::size_t i = 0, n = p.size(); i < n; ++i) {
    const IntPoint &a = p[(i + n - 1) % n], &b = p[i], &c = p[(i + 1) % n];
    const double cr = static_cast<double>(b.X - a.X) * (c.Y - a.Y) - static_cast<double>(b.Y - a.Y) * (c.X - a.X);
    if (cr < 0) return false;
  }
  return true;
}

}  // namespace

TEST(NestNfp, ConvexPiecesTileThePolygon) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const Path p = zigzag_star(rng, 20 + trial * 7, 100000, 30000);
    const Paths pieces = convex_pieces(p);
    ASSERT_FALSE(pieces.empty()) << "trial " << trial;
    for (const Path& q : pieces) EXPECT_TRUE(convex(q)) << "trial " << trial;
    EXPECT_NEAR(area(pieces), std::abs(ClipperLib::Area(p)), 1.0) << "trial " << trial;
    ClipperLib::Clipper c;
    c.AddPaths(pieces, ClipperLib::ptSubject, true);
    Paths u;
    c.Execute(ClipperLib::ctUnion, u, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
    EXPECT_NEAR(area(u), std::abs(ClipperLib::Area(p)), 1e-6 * std::abs(ClipperLib::Area(p)))
        << "no two pieces overlap (the union rounds its crossings), trial " << trial;
    EXPECT_LT(pieces.size(), p.size() - 2) << "Hertel–Mehlhorn merges triangles, trial " << trial;
  }
  // Clockwise input, a collinear run and a too-small ring.
  Path cw = {{0, 0}, {0, 10}, {0, 20}, {10, 20}, {10, 10}, {20, 10}, {20, 0}, {10, 0}};
  std::reverse(cw.begin(), cw.end());
  const Paths l = convex_pieces(cw);
  EXPECT_LE(l.size(), 3u);
  EXPECT_NEAR(area(l), 300.0, 1e-9);
  EXPECT_TRUE(convex_pieces(Path{{0, 0}, {1, 1}}).empty());
}

TEST(NestNfp, ConvexSumIsTheHullOfVertexSums) {
  const Path sq = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  const Path tri = {{0, 0}, {4, 0}, {0, 4}};
  const Path s = convex_sum(sq, tri);
  EXPECT_TRUE(convex(s));
  EXPECT_EQ(s.size(), 5u);  // a square with one corner cut
  EXPECT_NEAR(ClipperLib::Area(s), 100 + 4 * 10 * 2 + 8, 1e-9);  // A + B + mixed area (perimeter terms)
}

TEST(NestNfp, UnionOfPieceSumsIsExactlyWhereShapesOverlap) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 6; ++trial) {
    const Path a = zigzag_star(rng, 30 + 10 * trial, 50000, 15000);
    const Path b = zigzag_star(rng, 24 + 8 * trial, 40000, 12000);
    Paths sums;
    for (const Path& pb : convex_pieces(b)) {
      Path neg(pb.size());
      for (std::size_t i = 0; i < pb.size(); ++i) neg[pb.size() - 1 - i] = {-pb[i].X, -pb[i].Y};
      for (const Path& pa : convex_pieces(a)) sums.push_back(convex_sum(pa, neg));
    }
    ClipperLib::Clipper c;
    c.AddPaths(sums, ClipperLib::ptSubject, true);
    Paths nfp;
    c.Execute(ClipperLib::ctUnion, nfp, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
    int inside = 0, outside = 0;
    for (int k = 0; k < 300; ++k) {
      const IntPoint d{static_cast<cInt>(u(rng) * 110000), static_cast<cInt>(u(rng) * 110000)};
      int in = 0;  // winding over the union's rings (holes are CW)
      for (const Path& r : nfp) {
        const int pip = ClipperLib::PointInPolygon(d, r);
        if (pip == -1) { in = -1; break; }
        if (pip == 1) in += ClipperLib::Orientation(r) ? 1 : -1;
      }
      if (in == -1) continue;  // on the boundary: touching
      Path moved(b.size());
      for (std::size_t i = 0; i < b.size(); ++i) moved[i] = {b[i].X + d.X, b[i].Y + d.Y};
      ClipperLib::Clipper ci;
      ci.AddPath(a, ClipperLib::ptSubject, true);
      ci.AddPath(moved, ClipperLib::ptClip, true);
      Paths inter;
      ci.Execute(ClipperLib::ctIntersection, inter, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
      const bool overlap = std::abs(area(inter)) > 0;  // sharp tips overlap by tiny areas
      EXPECT_EQ(in > 0, overlap) << "trial " << trial << " offset " << d.X << "," << d.Y << " overlap area " << area(inter) << " rings " << nfp.size();
      (in > 0 ? inside : outside) += 1;
    }
    EXPECT_GT(inside, 20);
    EXPECT_GT(outside, 20);
  }
}

TEST(NestNfp, GridPenetrationEqualsTheEdgeByEdgeReference) {
  // Outlines with many reflex corners, some with a hole, some long and thin: the grid's
  // inside test and its nearest-edge search must give exactly what looking at every
  // edge gives, at random points, on vertices and on edge midpoints.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 30; ++trial) {
    Nfp f;
    Path outer = zigzag_star(rng, 12 + trial * 9, 100000, 40000);
    if (trial % 3 == 2)
      for (IntPoint& q : outer) q.X *= 7;  // long and thin: cells far from square
    f.paths.push_back(outer);
    if (trial % 2 == 1) {
      Path hole = zigzag_star(rng, 10, 25000, 5000);
      std::reverse(hole.begin(), hole.end());
      f.paths.push_back(hole);
    }
    finish_nfp(f);
    ASSERT_GT(f.grid, 0) << "trial " << trial;
    std::vector<IntPoint> probes;
    for (int i = 0; i < 3000; ++i)
      probes.push_back({f.minx + static_cast<cInt>(u(rng) * static_cast<double>(f.maxx - f.minx)),
                        f.miny + static_cast<cInt>(u(rng) * static_cast<double>(f.maxy - f.miny))});
    for (const Path& r : f.paths)
      for (std::size_t i = 0; i < r.size(); ++i) {
        const IntPoint a = r[i], b = r[(i + 1) % r.size()];
        probes.push_back(a);
        probes.push_back({(a.X + b.X) / 2, (a.Y + b.Y) / 2});
        probes.push_back({a.X + 1, a.Y});
        probes.push_back({a.X, a.Y - 1});
      }
    int inside = 0;
    for (const IntPoint& p : probes) {
      const double want = penetration_reference(f, p.X, p.Y);
      ASSERT_DOUBLE_EQ(penetration(f, p.X, p.Y), want) << "trial " << trial << " at " << p.X << "," << p.Y;
      inside += want > 0;
    }
    EXPECT_GT(inside, 100) << "the probes reach the inside, trial " << trial;
  }
}
