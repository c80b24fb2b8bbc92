#pragma once
// Patch colours: one per patch, neighbours as different as possible.
//
// Differences are CIEDE2000 (Sharma, Wu, Dalal 2005; kL = kC = kH = 1) between CIELAB
// colours (D65, from sRGB). The colouring maximises the smallest difference over
// adjacent pairs: a candidate palette of printable sRGB colours (no near-white, no
// near-black), a DSATUR greedy pass (most constrained patch first, the candidate farthest
// from its coloured neighbours), then a local search that recolours the ends of the
// worst pair while that raises the minimum.
#include <array>
#include <cstdint>
#include <vector>

namespace coverit {

struct Lab {
  double L = 0, a = 0, b = 0;
};
using Rgb8 = std::array<std::uint8_t, 3>;

/// sRGB (8 bit per channel, IEC 61966-2-1) → CIELAB, D65 white.
Lab srgb_to_lab(const Rgb8& c);
/// CIEDE2000 colour difference ΔE00 (kL = kC = kH = 1), symmetric.
double ciede2000(const Lab& x, const Lab& y);

/// Undirected adjacency: adjacency[i] lists the neighbours of node i (no duplicates).
using Adjacency = std::vector<std::vector<int>>;

struct ColourOptions {
  /// sRGB levels per channel of the candidate palette (n³ candidates before filtering).
  int levels = 8;
  /// Candidates lighter than this L* are dropped (near-white vanishes on paper), 0..100.
  double max_lightness = 85;
  /// Candidates darker than this L* are dropped (black labels must stay readable), 0..100.
  double min_lightness = 25;
  /// Rounds of local search at most (each recolours one end of a worst pair).
  int max_rounds = 2000;
};

struct Colouring {
  std::vector<Rgb8> colour;            ///< per node
  double min_adjacent_delta_e = 0;     ///< smallest ΔE00 over adjacent pairs (∞ when none: 1e9)
  std::size_t palette_size = 0;        ///< candidates after filtering
  int rounds = 0;                      ///< local-search improvements made
};

/// Colours the nodes of `adjacency`.
Colouring colour_graph(const Adjacency& adjacency, const ColourOptions& options = {});

/// Smallest ΔE00 over adjacent pairs of a colouring (1e9 when there is no edge).
double min_adjacent_delta_e(const Adjacency& adjacency, const std::vector<Rgb8>& colour);

/// 0xRRGGBB
inline std::uint32_t to_hex(const Rgb8& c) {
  return (std::uint32_t{c[0]} << 16) | (std::uint32_t{c[1]} << 8) | std::uint32_t{c[2]};
}
/// Linear-light sRGB channel (0..1) of an 8-bit value, for glTF base colours.
double srgb_to_linear(std::uint8_t v);

}  // namespace coverit
