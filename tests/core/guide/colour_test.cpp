// CIEDE2000 against the published test data of Sharma, Wu, Dalal (2005), Table 1, and the
// palette colouring on small graphs.
#include <gtest/gtest.h>

#include "core/guide/colour.hpp"

using namespace coverit;

namespace {
// L1 a1 b1 L2 a2 b2 ΔE00
const double kSharma[34][7] = {
    {50.0000, 2.6772, -79.7751, 50.0000, 0.0000, -82.7485, 2.0425},
    {50.0000, 3.1571, -77.2803, 50.0000, 0.0000, -82.7485, 2.8615},
    {50.0000, 2.8361, -74.0200, 50.0000, 0.0000, -82.7485, 3.4412},
    {50.0000, -1.3802, -84.2814, 50.0000, 0.0000, -82.7485, 1.0000},
    {50.0000, -1.1848, -84.8006, 50.0000, 0.0000, -82.7485, 1.0000},
    {50.0000, -0.9009, -85.5211, 50.0000, 0.0000, -82.7485, 1.0000},
    {50.0000, 0.0000, 0.0000, 50.0000, -1.0000, 2.0000, 2.3669},
    {50.0000, -1.0000, 2.0000, 50.0000, 0.0000, 0.0000, 2.3669},
    {50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0009, 7.1792},
    {50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0010, 7.1792},
    {50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0011, 7.2195},
    {50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0012, 7.2195},
    {50.0000, -0.0010, 2.4900, 50.0000, 0.0009, -2.4900, 4.8045},
    {50.0000, -0.0010, 2.4900, 50.0000, 0.0010, -2.4900, 4.8045},
    {50.0000, -0.0010, 2.4900, 50.0000, 0.0011, -2.4900, 4.7461},
    {50.0000, 2.5000, 0.0000, 50.0000, 0.0000, -2.5000, 4.3065},
    {50.0000, 2.5000, 0.0000, 73.0000, 25.0000, -18.0000, 27.1492},
    {50.0000, 2.5000, 0.0000, 61.0000, -5.0000, 29.0000, 22.8977},
    {50.0000, 2.5000, 0.0000, 56.0000, -27.0000, -3.0000, 31.9030},
    {50.0000, 2.5000, 0.0000, 58.0000, 24.0000, 15.0000, 19.4535},
    {50.0000, 2.5000, 0.0000, 50.0000, 3.1736, 0.5854, 1.0000},
    {50.0000, 2.5000, 0.0000, 50.0000, 3.2972, 0.0000, 1.0000},
    {50.0000, 2.5000, 0.0000, 50.0000, 1.8634, 0.5757, 1.0000},
    {50.0000, 2.5000, 0.0000, 50.0000, 3.2592, 0.3350, 1.0000},
    {60.2574, -34.0099, 36.2677, 60.4626, -34.1751, 39.4387, 1.2644},
    {63.0109, -31.0961, -5.8663, 62.8187, -29.7946, -4.0864, 1.2630},
    {61.2901, 3.7196, -5.3901, 61.4292, 2.2480, -4.9620, 1.8731},
    {35.0831, -44.1164, 3.7933, 35.0232, -40.0716, 1.5901, 1.8645},
    {22.7233, 20.0904, -46.6940, 23.0331, 14.9730, -42.5619, 2.0373},
    {36.4612, 47.8580, 18.3852, 36.2715, 50.5065, 21.2231, 1.4146},
    {90.8027, -2.0831, 1.4410, 91.1528, -1.6435, 0.0447, 1.4441},
    {90.9257, -0.5406, -0.9208, 88.6381, -0.8985, -0.7239, 1.5381},
    {6.7747, -0.2908, -2.4247, 5.8714, -0.0985, -2.2286, 0.6377},
    {2.0776, 0.0795, -1.1350, 0.9033, -0.0636, -0.5514, 0.9082},
};
}  // namespace

TEST(Ciede2000, SharmaTestData) {
  for (int i = 0; i < 34; ++i) {
    const Lab x{kSharma[i][0], kSharma[i][1], kSharma[i][2]}, y{kSharma[i][3], kSharma[i][4], kSharma[i][5]};
    EXPECT_NEAR(ciede2000(x, y), kSharma[i][6], 1e-4) << "pair " << i + 1;
    EXPECT_NEAR(ciede2000(y, x), kSharma[i][6], 1e-4) << "pair " << i + 1 << " swapped";
  }
  EXPECT_EQ(ciede2000({50, 10, 10}, {50, 10, 10}), 0.0);
}

TEST(Ciede2000, SrgbToLabKnownValues) {
  const Lab w = srgb_to_lab({255, 255, 255});
  EXPECT_NEAR(w.L, 100, 1e-3);
  EXPECT_NEAR(w.a, 0, 1e-2);
  EXPECT_NEAR(w.b, 0, 1e-2);
  const Lab r = srgb_to_lab({255, 0, 0});  // CIELAB of sRGB red (D65): 53.24, 80.09, 67.20
  EXPECT_NEAR(r.L, 53.24, 0.05);
  EXPECT_NEAR(r.a, 80.09, 0.1);
  EXPECT_NEAR(r.b, 67.20, 0.1);
}

TEST(Colouring, WheelGraphNeighboursDiffer) {
  // A wheel: hub 0 joined to a ring of 9 (odd ring: needs 4 colours).
  Adjacency adj(10);
  auto edge = [&](int a, int b) {
    adj[static_cast<std::size_t>(a)].push_back(b);
    adj[static_cast<std::size_t>(b)].push_back(a);
  };
  for (int i = 1; i <= 9; ++i) {
    edge(0, i);
    edge(i, i % 9 + 1);
  }
  const Colouring c = colour_graph(adj);
  ASSERT_EQ(c.colour.size(), 10u);
  EXPECT_GE(c.min_adjacent_delta_e, 30.0);
  EXPECT_NEAR(c.min_adjacent_delta_e, min_adjacent_delta_e(adj, c.colour), 1e-12);
  for (const Rgb8& col : c.colour) {
    const Lab l = srgb_to_lab(col);
    EXPECT_LE(l.L, 85.0) << "near-white colour";
    EXPECT_GE(l.L, 25.0);
  }
}

TEST(Colouring, CompleteGraphOfSixStillContrasts) {
  Adjacency adj(6);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      if (i != j) adj[static_cast<std::size_t>(i)].push_back(j);
  const Colouring c = colour_graph(adj);
  EXPECT_GE(c.min_adjacent_delta_e, 25.0);
}

TEST(Colouring, NoEdges) {
  const Colouring c = colour_graph(Adjacency(3));
  EXPECT_EQ(c.colour.size(), 3u);
  EXPECT_EQ(c.min_adjacent_delta_e, 1e9);
  EXPECT_TRUE(colour_graph(Adjacency{}).colour.empty());
}
