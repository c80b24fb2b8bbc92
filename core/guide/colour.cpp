// CIELAB conversion, CIEDE2000 from the published formula, and the palette colouring.
#include "core/guide/colour.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace coverit {
namespace {

constexpr double kPi = std::numbers::pi;
double deg(double r) { return r * 180.0 / kPi; }
double rad(double d) { return d * kPi / 180.0; }

double lab_f(double t) {
  constexpr double e = 216.0 / 24389.0, k = 24389.0 / 27.0;
  return t > e ? std::cbrt(t) : (k * t + 16.0) / 116.0;
}

// Hue angle in degrees, [0, 360); 0 for a neutral colour.
double hue_deg(double b, double a) {
  if (a == 0 && b == 0) return 0;
  double h = deg(std::atan2(b, a));
  if (h < 0) h += 360;
  return h;
}

}  // namespace

double srgb_to_linear(std::uint8_t v) {
  const double c = v / 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

Lab srgb_to_lab(const Rgb8& c) {
  const double r = srgb_to_linear(c[0]), g = srgb_to_linear(c[1]), b = srgb_to_linear(c[2]);
  // sRGB primaries to XYZ (D65), then normalised by the D65 white.
  const double x = (0.4124564 * r + 0.3575761 * g + 0.1804375 * b) / 0.95047;
  const double y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
  const double z = (0.0193339 * r + 0.1191920 * g + 0.9503041 * b) / 1.08883;
  const double fx = lab_f(x), fy = lab_f(y), fz = lab_f(z);
  return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

double ciede2000(const Lab& x, const Lab& y) {
  // Sharma, Wu, Dalal (2005), equations (1)-(22).
  const double c1 = std::hypot(x.a, x.b), c2 = std::hypot(y.a, y.b);
  const double cm = (c1 + c2) / 2;
  const double cm7 = std::pow(cm, 7);
  const double g = 0.5 * (1 - std::sqrt(cm7 / (cm7 + std::pow(25.0, 7))));
  const double a1 = (1 + g) * x.a, a2 = (1 + g) * y.a;
  const double cp1 = std::hypot(a1, x.b), cp2 = std::hypot(a2, y.b);
  const double h1 = hue_deg(x.b, a1), h2 = hue_deg(y.b, a2);

  const double dl = y.L - x.L;
  const double dc = cp2 - cp1;
  double dh = 0;
  if (cp1 * cp2 != 0) {
    dh = h2 - h1;
    if (dh > 180) dh -= 360;
    else if (dh < -180) dh += 360;
  }
  const double dH = 2 * std::sqrt(cp1 * cp2) * std::sin(rad(dh / 2));

  const double lm = (x.L + y.L) / 2;
  const double cpm = (cp1 + cp2) / 2;
  double hm = h1 + h2;
  if (cp1 * cp2 != 0) {
    if (std::abs(h1 - h2) <= 180) hm = (h1 + h2) / 2;
    else if (h1 + h2 < 360) hm = (h1 + h2 + 360) / 2;
    else hm = (h1 + h2 - 360) / 2;
  }
  const double t = 1 - 0.17 * std::cos(rad(hm - 30)) + 0.24 * std::cos(rad(2 * hm)) +
                   0.32 * std::cos(rad(3 * hm + 6)) - 0.20 * std::cos(rad(4 * hm - 63));
  const double dtheta = 30 * std::exp(-((hm - 275) / 25) * ((hm - 275) / 25));
  const double cpm7 = std::pow(cpm, 7);
  const double rc = 2 * std::sqrt(cpm7 / (cpm7 + std::pow(25.0, 7)));
  const double l50 = (lm - 50) * (lm - 50);
  const double sl = 1 + 0.015 * l50 / std::sqrt(20 + l50);
  const double sc = 1 + 0.045 * cpm;
  const double sh = 1 + 0.015 * cpm * t;
  const double rt = -std::sin(rad(2 * dtheta)) * rc;
  const double tl = dl / sl, tc = dc / sc, th = dH / sh;
  return std::sqrt(tl * tl + tc * tc + th * th + rt * tc * th);
}

double min_adjacent_delta_e(const Adjacency& adj, const std::vector<Rgb8>& colour) {
  double m = 1e9;
  for (std::size_t i = 0; i < adj.size(); ++i)
    for (int j : adj[i])
      if (static_cast<std::size_t>(j) > i)
        m = std::min(m, ciede2000(srgb_to_lab(colour[i]), srgb_to_lab(colour[static_cast<std::size_t>(j)])));
  return m;
}

Colouring colour_graph(const Adjacency& adj, const ColourOptions& o) {
  // Candidate palette.
  std::vector<Rgb8> pal;
  std::vector<Lab> lab;
  const int n = std::max(2, o.levels);
  for (int r = 0; r < n; ++r)
    for (int g = 0; g < n; ++g)
      for (int b = 0; b < n; ++b) {
        const Rgb8 c{static_cast<std::uint8_t>(r * 255 / (n - 1)), static_cast<std::uint8_t>(g * 255 / (n - 1)),
                     static_cast<std::uint8_t>(b * 255 / (n - 1))};
        const Lab l = srgb_to_lab(c);
        if (l.L > o.max_lightness || l.L < o.min_lightness) continue;
        pal.push_back(c);
        lab.push_back(l);
      }
  const std::size_t k = pal.size();
  std::vector<double> d(k * k);
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t j = 0; j < k; ++j) d[i * k + j] = i == j ? 0 : ciede2000(lab[i], lab[j]);

  const std::size_t nodes = adj.size();
  std::vector<int> pick(nodes, -1);
  // Smallest difference of candidate c against the coloured neighbours of v (and, as a
  // weaker tie-break, against every colour used so far).
  auto score = [&](std::size_t v, std::size_t c) {
    double m = 1e9;
    for (int u : adj[v])
      if (pick[static_cast<std::size_t>(u)] >= 0) m = std::min(m, d[c * k + static_cast<std::size_t>(pick[static_cast<std::size_t>(u)])]);
    return m;
  };
  auto global_min = [&](std::size_t v, std::size_t c) {
    double m = 1e9;
    for (std::size_t u = 0; u < nodes; ++u)
      if (u != v && pick[u] >= 0) m = std::min(m, d[c * k + static_cast<std::size_t>(pick[u])]);
    return m;
  };

  // DSATUR: the node with the most coloured neighbours first (ties: highest degree).
  for (std::size_t step = 0; step < nodes && k > 0; ++step) {
    std::size_t best = nodes;
    std::pair<std::size_t, std::size_t> key{0, 0};
    for (std::size_t v = 0; v < nodes; ++v) {
      if (pick[v] >= 0) continue;
      std::size_t sat = 0;
      for (int u : adj[v]) sat += pick[static_cast<std::size_t>(u)] >= 0;
      const std::pair<std::size_t, std::size_t> kv{sat, adj[v].size()};
      if (best == nodes || kv > key) { best = v; key = kv; }
    }
    std::size_t bc = 0;
    std::pair<double, double> bs{-1, -1};
    for (std::size_t c = 0; c < k; ++c) {
      const std::pair<double, double> s{score(best, c), global_min(best, c)};
      if (s > bs) { bs = s; bc = c; }
    }
    pick[best] = static_cast<int>(bc);
  }

  // Local search: the ends of the worst adjacent pair try every candidate; accept a change
  // that raises the node's own minimum above the current global minimum.
  Colouring out;
  out.palette_size = k;
  auto pair_d = [&](std::size_t a, std::size_t b) {
    return d[static_cast<std::size_t>(pick[a]) * k + static_cast<std::size_t>(pick[b])];
  };
  for (int round = 0; round < o.max_rounds && k > 0; ++round) {
    double worst = 1e9;
    std::size_t wa = 0, wb = 0;
    for (std::size_t v = 0; v < nodes; ++v)
      for (int u : adj[v])
        if (static_cast<std::size_t>(u) > v && pair_d(v, static_cast<std::size_t>(u)) < worst) {
          worst = pair_d(v, static_cast<std::size_t>(u));
          wa = v;
          wb = static_cast<std::size_t>(u);
        }
    if (worst >= 1e9) break;
    bool improved = false;
    for (std::size_t v : {wa, wb}) {
      const int old = pick[v];
      std::size_t bc = static_cast<std::size_t>(old);
      std::pair<double, double> bs{score(v, static_cast<std::size_t>(old)), global_min(v, static_cast<std::size_t>(old))};
      for (std::size_t c = 0; c < k; ++c) {
        const std::pair<double, double> s{score(v, c), global_min(v, c)};
        if (s > bs) { bs = s; bc = c; }
      }
      if (bs.first > worst + 1e-9 && static_cast<int>(bc) != old) {
        pick[v] = static_cast<int>(bc);
        improved = true;
        ++out.rounds;
        break;
      }
    }
    if (!improved) break;  // neither end of the worst pair can move without a worse pair
  }
  out.colour.reserve(nodes);
  for (std::size_t v = 0; v < nodes; ++v) out.colour.push_back(k ? pal[static_cast<std::size_t>(pick[v])] : Rgb8{128, 128, 128});
  out.min_adjacent_delta_e = min_adjacent_delta_e(adj, out.colour);
  return out;
}

}  // namespace coverit
